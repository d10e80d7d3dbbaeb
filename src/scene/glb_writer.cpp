#include "src/scene/glb_writer.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <unordered_map>

namespace bn {
namespace {

constexpr uint32_t kGlbMagic = 0x46546C67;   // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;   // "BIN\0"
constexpr int kFloat = 5126, kUnsignedByte = 5121, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

void AppendU32(std::string& out, uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);  // glb is little-endian, as is every platform we build for
  out.append(b, 4);
}

template <class T>
void AppendRaw(std::string& out, const T* data, size_t count) {
  out.append(reinterpret_cast<const char*>(data), count * sizeof(T));
}

Vec3f ToFile(const Vec3f& p, bool z_up) { return z_up ? Vec3f{p.x, -p.z, p.y} : p; }

float SrgbByteToLinear(uint8_t b) {
  const double c = b / 255.0;
  return static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

}  // namespace

Result<std::string> EncodeGlb(const SceneMesh& mesh, const std::vector<std::array<uint8_t, 3>>& triangle_colors,
                              const GlbWriteOptions& options) {
  const size_t triangles = mesh.NumTriangles();
  if (triangles == 0 || mesh.vertices.empty()) return InvalidArgument("glb writer: empty mesh");
  if (triangle_colors.size() != triangles) {
    return InvalidArgument("glb writer: " + std::to_string(triangle_colors.size()) + " triangle colours for " +
                           std::to_string(triangles) + " triangles");
  }
  for (uint32_t i : mesh.indices) {
    if (i >= mesh.vertices.size()) return InvalidArgument("glb writer: vertex index out of range");
  }
  // Give every vertex the colour of its first triangle; split vertices shared by other colours.
  const size_t v0 = mesh.vertices.size();
  std::vector<uint32_t> vertex_source(v0);
  std::vector<std::array<uint8_t, 3>> vertex_color(v0);
  std::vector<int32_t> vertex_tri(v0, -1);
  std::vector<uint32_t> indices(mesh.indices.size());
  std::unordered_map<uint64_t, uint32_t> split;  // (vertex << 24 | colour) -> new index
  for (size_t v = 0; v < v0; ++v) vertex_source[v] = static_cast<uint32_t>(v);
  for (size_t t = 0; t < triangles; ++t) {
    const auto& c = triangle_colors[t];
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.indices[3 * t + k];
      if (vertex_tri[v] < 0) {
        vertex_tri[v] = static_cast<int32_t>(t);
        vertex_color[v] = c;
        indices[3 * t + k] = v;
      } else if (vertex_color[v] == c) {
        indices[3 * t + k] = v;
      } else {
        const uint64_t key = (static_cast<uint64_t>(v) << 24) | (uint64_t{c[0]} << 16) | (uint64_t{c[1]} << 8) | c[2];
        auto it = split.find(key);
        if (it == split.end()) {
          const uint32_t n = static_cast<uint32_t>(vertex_source.size());
          vertex_source.push_back(v);
          vertex_color.push_back(c);
          vertex_tri.push_back(static_cast<int32_t>(t));
          it = split.emplace(key, n).first;
        }
        indices[3 * t + k] = it->second;
      }
    }
  }
  const size_t vn = vertex_source.size();
  std::vector<float> positions(3 * vn), normals;
  std::vector<uint8_t> colors(4 * vn);
  float mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t v = 0; v < vn; ++v) {
    const Vec3f p = ToFile(mesh.vertices[vertex_source[v]], options.z_up_file_frame);
    const float xyz[3] = {p.x, p.y, p.z};
    for (int k = 0; k < 3; ++k) {
      positions[3 * v + k] = xyz[k];
      mn[k] = std::fmin(mn[k], xyz[k]);
      mx[k] = std::fmax(mx[k], xyz[k]);
    }
    colors[4 * v] = vertex_color[v][0];
    colors[4 * v + 1] = vertex_color[v][1];
    colors[4 * v + 2] = vertex_color[v][2];
    colors[4 * v + 3] = 255;
  }
  if (options.write_normals) {
    normals.assign(3 * vn, 0.0f);
    for (size_t v = 0; v < vn; ++v) {
      const int32_t t = vertex_tri[v];
      Vec3f n{0, 1, 0};
      if (t >= 0) {
        const Vec3f& a = mesh.vertices[mesh.indices[3 * t]];
        const Vec3f& b = mesh.vertices[mesh.indices[3 * t + 1]];
        const Vec3f& c = mesh.vertices[mesh.indices[3 * t + 2]];
        const Vec3f cr = (b - a).Cross(c - a);
        const float len = cr.Norm();
        if (len > 0) n = cr * (1.0f / len);
      }
      n = ToFile(n, options.z_up_file_frame);
      normals[3 * v] = n.x;
      normals[3 * v + 1] = n.y;
      normals[3 * v + 2] = n.z;
    }
  }
  // Binary chunk: positions | normals | colours | indices; every view starts 4-byte aligned.
  std::string bin;
  nlohmann::ordered_json views = nlohmann::ordered_json::array();
  nlohmann::ordered_json accessors = nlohmann::ordered_json::array();
  auto add_view = [&](const void* data, size_t bytes, int target) {
    const size_t offset = bin.size();
    bin.append(static_cast<const char*>(data), bytes);
    while (bin.size() % 4) bin.push_back('\0');
    views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}, {"target", target}});
    return static_cast<int>(views.size()) - 1;
  };
  nlohmann::ordered_json attributes;
  {
    const int view = add_view(positions.data(), positions.size() * sizeof(float), kArrayBuffer);
    accessors.push_back({{"bufferView", view},
                         {"componentType", kFloat},
                         {"count", vn},
                         {"type", "VEC3"},
                         {"min", {mn[0], mn[1], mn[2]}},
                         {"max", {mx[0], mx[1], mx[2]}}});
    attributes["POSITION"] = accessors.size() - 1;
  }
  if (options.write_normals) {
    const int view = add_view(normals.data(), normals.size() * sizeof(float), kArrayBuffer);
    accessors.push_back({{"bufferView", view}, {"componentType", kFloat}, {"count", vn}, {"type", "VEC3"}});
    attributes["NORMAL"] = accessors.size() - 1;
  }
  if (options.color_encoding == GlbWriteOptions::ColorEncoding::kRawBytes) {
    const int view = add_view(colors.data(), colors.size(), kArrayBuffer);
    accessors.push_back({{"bufferView", view},
                         {"componentType", kUnsignedByte},
                         {"normalized", true},
                         {"count", vn},
                         {"type", "VEC4"}});
    attributes["COLOR_0"] = accessors.size() - 1;
  } else {
    float lut[256];
    for (int i = 0; i < 256; ++i) lut[i] = SrgbByteToLinear(static_cast<uint8_t>(i));
    std::vector<float> linear(colors.size());
    for (size_t i = 0; i < colors.size(); ++i) linear[i] = (i % 4 == 3) ? 1.0f : lut[colors[i]];
    const int view = add_view(linear.data(), linear.size() * sizeof(float), kArrayBuffer);
    accessors.push_back({{"bufferView", view}, {"componentType", kFloat}, {"count", vn}, {"type", "VEC4"}});
    attributes["COLOR_0"] = accessors.size() - 1;
  }
  // Node groups: (name, first triangle index in `indices` / 3, triangle count).
  struct Group {
    std::string name;
    size_t first = 0, count = 0;
  };
  std::vector<Group> groups;
  if (options.object_node_names.empty() || mesh.triangle_object.size() != triangles) {
    groups.push_back({options.node_name, 0, triangles});
  } else {
    std::vector<int32_t> order;  // object ids by first triangle
    std::unordered_map<int32_t, std::vector<size_t>> of;
    for (size_t t = 0; t < triangles; ++t) {
      const int32_t id = mesh.triangle_object[t];
      auto [it, fresh] = of.try_emplace(id);
      if (fresh) order.push_back(id);
      it->second.push_back(t);
    }
    std::vector<uint32_t> grouped;
    grouped.reserve(indices.size());
    for (int32_t id : order) {
      auto name = options.object_node_names.find(id);
      Group g;
      g.name = name != options.object_node_names.end() ? name->second
               : id < 0                                ? std::string("unlabeled")
                                                       : "object_" + std::to_string(id);
      g.first = grouped.size() / 3;
      g.count = of[id].size();
      for (size_t t : of[id]) grouped.insert(grouped.end(), indices.begin() + 3 * t, indices.begin() + 3 * t + 3);
      groups.push_back(g);
    }
    indices = std::move(grouped);
  }
  const int index_view = add_view(indices.data(), indices.size() * sizeof(uint32_t), kElementArrayBuffer);
  nlohmann::ordered_json scene_nodes = nlohmann::ordered_json::array();
  nlohmann::ordered_json nodes = nlohmann::ordered_json::array();
  nlohmann::ordered_json meshes = nlohmann::ordered_json::array();
  for (size_t g = 0; g < groups.size(); ++g) {
    nlohmann::ordered_json accessor = {{"bufferView", index_view}};
    if (groups[g].first > 0) accessor["byteOffset"] = groups[g].first * 3 * sizeof(uint32_t);
    accessor["componentType"] = kUnsignedInt;
    accessor["count"] = groups[g].count * 3;
    accessor["type"] = "SCALAR";
    accessors.push_back(accessor);
    nlohmann::ordered_json primitive = {
        {"attributes", attributes}, {"indices", accessors.size() - 1}, {"material", 0}, {"mode", 4}};
    scene_nodes.push_back(g);
    nodes.push_back({{"name", groups[g].name}, {"mesh", g}});
    meshes.push_back({{"name", groups[g].name}, {"primitives", {primitive}}});
  }

  nlohmann::ordered_json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", options.generator}};
  doc["scene"] = 0;
  doc["scenes"] = nlohmann::ordered_json::array({{{"nodes", scene_nodes}}});
  doc["nodes"] = nodes;
  doc["meshes"] = meshes;
  doc["materials"] = nlohmann::ordered_json::array(
      {{{"name", "vertex_color"},
        {"pbrMetallicRoughness",
         {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}}});
  doc["buffers"] = nlohmann::ordered_json::array({{{"byteLength", bin.size()}}});
  doc["bufferViews"] = views;
  doc["accessors"] = accessors;
  std::string json = doc.dump();
  while (json.size() % 4) json.push_back(' ');

  std::string out;
  const size_t total = 12 + 8 + json.size() + 8 + bin.size();
  out.reserve(total);
  AppendU32(out, kGlbMagic);
  AppendU32(out, 2);
  AppendU32(out, static_cast<uint32_t>(total));
  AppendU32(out, static_cast<uint32_t>(json.size()));
  AppendU32(out, kChunkJson);
  out += json;
  AppendU32(out, static_cast<uint32_t>(bin.size()));
  AppendU32(out, kChunkBin);
  out += bin;
  return out;
}

Status WriteBytesFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return IoError(path + ": cannot open for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return IoError(path + ": write failed");
  return Status::Ok();
}

Status WriteGlbFile(const std::string& path, const SceneMesh& mesh,
                    const std::vector<std::array<uint8_t, 3>>& triangle_colors, const GlbWriteOptions& options) {
  Result<std::string> bytes = EncodeGlb(mesh, triangle_colors, options);
  if (!bytes.ok()) return bytes.status().With(path);
  return WriteBytesFile(path, *bytes);
}

}  // namespace bn
