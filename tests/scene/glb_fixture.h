#pragma once
// Test-only minimal glTF 2.0 binary (.glb) writer for hand-made fixtures: meshes with positions, indices,
// optional COLOR_0 (normalised uint8 or float) and TEXCOORD_0, materials with a base colour factor and an
// optional embedded PNG, and a node tree with TRS transforms.
#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace bn::testing {

struct GlbPrimitive {
  std::vector<float> positions;  // xyz per vertex
  std::vector<uint32_t> indices;
  std::vector<uint8_t> colors;  // rgb per vertex, empty: no COLOR_0
  std::vector<float> uvs;       // uv per vertex (glTF convention, v = 0 at the image top), empty: none
  int material = -1;
};

struct GlbNode {
  GlbNode(std::string node_name, int mesh_index = -1, std::vector<int> child_nodes = {})
      : name(std::move(node_name)), mesh(mesh_index), children(std::move(child_nodes)) {}
  std::string name;
  int mesh = -1;
  std::array<float, 3> translation{0, 0, 0};
  std::array<float, 4> rotation{0, 0, 0, 1};  // x, y, z, w
  std::array<float, 3> scale{1, 1, 1};
  std::vector<int> children;
};

struct GlbMaterial {
  std::array<float, 4> base_color{1, 1, 1, 1};
  int image = -1;  // index into GlbScene::png_images
};

struct GlbScene {
  std::vector<std::vector<GlbPrimitive>> meshes;  // mesh -> primitives
  std::vector<GlbNode> nodes;
  std::vector<int> roots;
  std::vector<GlbMaterial> materials;
  std::vector<std::vector<uint8_t>> png_images;
  bool colors_as_float = false;  // COLOR_0 as FLOAT VEC3 instead of normalised UNSIGNED_BYTE VEC4
};

inline void WriteGlb(const std::string& path, const GlbScene& s) {
  using nlohmann::json;
  std::vector<uint8_t> bin;
  json views = json::array(), accessors = json::array();
  auto add_view = [&](const void* data, size_t bytes, int target) {
    while (bin.size() % 4) bin.push_back(0);
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}};
    if (target) v["target"] = target;
    const auto* p = static_cast<const uint8_t*>(data);
    bin.insert(bin.end(), p, p + bytes);
    views.push_back(v);
    return static_cast<int>(views.size()) - 1;
  };
  auto add_accessor = [&](int view, int component, size_t count, const char* type, bool normalized) {
    json a = {{"bufferView", view}, {"componentType", component}, {"count", count}, {"type", type}};
    if (normalized) a["normalized"] = true;
    accessors.push_back(a);
    return static_cast<int>(accessors.size()) - 1;
  };
  json meshes = json::array();
  for (const auto& prims : s.meshes) {
    json jp = json::array();
    for (const auto& p : prims) {
      const size_t nv = p.positions.size() / 3;
      json attrs;
      int pos = add_accessor(add_view(p.positions.data(), p.positions.size() * 4, 34962), 5126, nv, "VEC3", false);
      std::array<float, 3> lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
      for (size_t i = 0; i < nv; ++i) {
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::min(lo[k], p.positions[3 * i + k]);
          hi[k] = std::max(hi[k], p.positions[3 * i + k]);
        }
      }
      accessors[pos]["min"] = lo;
      accessors[pos]["max"] = hi;
      attrs["POSITION"] = pos;
      if (!p.colors.empty()) {
        if (s.colors_as_float) {
          std::vector<float> c(p.colors.begin(), p.colors.end());
          for (float& x : c) x /= 255.f;
          attrs["COLOR_0"] = add_accessor(add_view(c.data(), c.size() * 4, 34962), 5126, nv, "VEC3", false);
        } else {
          std::vector<uint8_t> c;
          for (size_t i = 0; i < nv; ++i)
            c.insert(c.end(), {p.colors[3 * i], p.colors[3 * i + 1], p.colors[3 * i + 2], 255});
          attrs["COLOR_0"] = add_accessor(add_view(c.data(), c.size(), 34962), 5121, nv, "VEC4", true);
        }
      }
      if (!p.uvs.empty()) {
        attrs["TEXCOORD_0"] = add_accessor(add_view(p.uvs.data(), p.uvs.size() * 4, 34962), 5126, nv, "VEC2", false);
      }
      json prim = {{"attributes", attrs}, {"mode", 4}};
      prim["indices"] = add_accessor(add_view(p.indices.data(), p.indices.size() * 4, 34963), 5125, p.indices.size(),
                                     "SCALAR", false);
      if (p.material >= 0) prim["material"] = p.material;
      jp.push_back(prim);
    }
    meshes.push_back({{"primitives", jp}});
  }
  json images = json::array(), textures = json::array();
  for (const auto& png : s.png_images) {
    images.push_back({{"bufferView", add_view(png.data(), png.size(), 0)}, {"mimeType", "image/png"}});
    textures.push_back({{"source", static_cast<int>(textures.size())}, {"sampler", 0}});
  }
  json materials = json::array();
  for (const auto& m : s.materials) {
    json pbr = {{"baseColorFactor", m.base_color}, {"metallicFactor", 0.0}};
    if (m.image >= 0) pbr["baseColorTexture"] = {{"index", m.image}};
    materials.push_back({{"pbrMetallicRoughness", pbr}});
  }
  json nodes = json::array();
  for (const auto& n : s.nodes) {
    json jn = {{"name", n.name}, {"translation", n.translation}, {"rotation", n.rotation}, {"scale", n.scale}};
    if (n.mesh >= 0) jn["mesh"] = n.mesh;
    if (!n.children.empty()) jn["children"] = n.children;
    nodes.push_back(jn);
  }
  while (bin.size() % 4) bin.push_back(0);
  json doc = {{"asset", {{"version", "2.0"}, {"generator", "batchnav tests"}}},
              {"scene", 0},
              {"scenes", {{{"nodes", s.roots}}}},
              {"nodes", nodes},
              {"meshes", meshes},
              {"accessors", accessors},
              {"bufferViews", views},
              {"buffers", {{{"byteLength", bin.size()}}}}};
  if (!materials.empty()) doc["materials"] = materials;
  if (!images.empty()) {
    doc["images"] = images;
    doc["textures"] = textures;
    doc["samplers"] = {{{"magFilter", 9728}, {"minFilter", 9728}}};
  }
  std::string text = doc.dump();
  while (text.size() % 4) text.push_back(' ');
  auto put32 = [](std::ofstream& o, uint32_t v) { o.write(reinterpret_cast<const char*>(&v), 4); };
  std::ofstream out(path, std::ios::binary);
  put32(out, 0x46546C67);  // "glTF"
  put32(out, 2);
  put32(out, static_cast<uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
  put32(out, static_cast<uint32_t>(text.size()));
  put32(out, 0x4E4F534A);  // "JSON"
  out.write(text.data(), text.size());
  put32(out, static_cast<uint32_t>(bin.size()));
  put32(out, 0x004E4942);  // "BIN\0"
  out.write(reinterpret_cast<const char*>(bin.data()), bin.size());
}

// An axis-aligned box [lo, hi] as 12 outward-facing triangles (8 shared vertices), optionally flat-coloured.
inline GlbPrimitive Box(std::array<float, 3> lo, std::array<float, 3> hi, std::array<uint8_t, 3> color = {0, 0, 0},
                        bool with_color = false, int material = -1) {
  GlbPrimitive p;
  for (int i = 0; i < 8; ++i) {
    p.positions.push_back(i & 1 ? hi[0] : lo[0]);
    p.positions.push_back(i & 2 ? hi[1] : lo[1]);
    p.positions.push_back(i & 4 ? hi[2] : lo[2]);
    if (with_color) p.colors.insert(p.colors.end(), color.begin(), color.end());
  }
  p.indices = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
               2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  p.material = material;
  return p;
}

}  // namespace bn::testing
