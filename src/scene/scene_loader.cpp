#include "src/scene/scene_loader.h"

#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unordered_map>

#include "src/core/json_depth.h"
#include "src/core/log.h"
#include "src/core/text.h"
#include "src/scene/ply_reader.h"
#include "src/scene/scene_edits.h"
#include "src/scene/semantic_formats.h"
#include "src/scene/texture_decode.h"

namespace bn {

namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------------------------------------
// Paths

bool IsFile(const std::string& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string Join(const std::string& dir, const std::string& name) { return (fs::path(dir) / name).string(); }

struct SceneName {
  std::string dir;   // directory of the scene file
  std::string id;    // dataset id: name without .basis.glb / .semantic.glb / _semantic.ply / the extension
  std::string stem;  // name without its last extension
};

SceneName SplitSceneName(const std::string& path) {
  fs::path p(path);
  SceneName n;
  n.dir = p.parent_path().string();
  const std::string name = p.filename().string();
  const std::string lower = AsciiLower(name);
  n.stem = p.stem().string();
  n.id = n.stem;
  for (const char* suffix : {".basis.glb", ".semantic.glb", "_semantic.ply"}) {
    if (EndsWith(lower, suffix)) n.id = name.substr(0, name.size() - std::strlen(suffix));
  }
  return n;
}

// ---------------------------------------------------------------------------------------------------------
// File frame -> Habitat world frame (y up, -z forward)

struct Frame {
  float m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // world = m * file (rotation, then per-axis scale)
};

// Rotation taking the file's up to +y and its front to -z: rows are (front x up, up, -front).
Frame FrameFromUpFront(const Vec3f& up, const Vec3f& front, const Vec3f& scale) {
  const Vec3f right = front.Cross(up);
  const Vec3f rows[3] = {right, up, front * -1.f};
  const float s[3] = {scale.x, scale.y, scale.z};
  Frame f;
  for (int r = 0; r < 3; ++r) {
    f.m[r][0] = rows[r].x * s[r];
    f.m[r][1] = rows[r].y * s[r];
    f.m[r][2] = rows[r].z * s[r];
  }
  return f;
}

bool DefaultsToZUp(const std::string& path) {
  const std::string lower = AsciiLower(path);
  return EndsWith(lower, ".glb") || EndsWith(lower, ".gltf") || EndsWith(lower, "_semantic.ply");
}

Result<Vec3f> ReadVec3(const nlohmann::json& j, const char* key, const std::string& config) {
  const auto& v = j.at(key);
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
    return ParseError(config + ": field '" + key + "' must be an array of 3 numbers");
  }
  return Vec3f{v[0].get<float>(), v[1].get<float>(), v[2].get<float>()};
}

// The file's orientation and unit scale, with where each came from.
struct FrameSpec {
  Vec3f up{0, 1, 0}, front{0, 0, -1}, scale{1, 1, 1};  // in the file's own axes
  std::string up_source, scale_source;
  Frame frame;
};

Vec3f DefaultFront(const Vec3f& up) { return std::fabs(up.z) > 0.5f ? Vec3f{0, 1, 0} : Vec3f{0, 0, -1}; }

std::string StageConfigFor(const std::string& path) {
  const SceneName n = SplitSceneName(path);
  for (const std::string& base : {n.stem, n.id}) {
    std::string candidate = Join(n.dir, base + ".stage_config.json");
    if (IsFile(candidate)) return candidate;
  }
  return "";
}

// Habitat's rule: a stage config beside the file sets up/front (and scale); without one, .glb is z-up.
// `up_axis` and `scale` > 0 override the config and the default.
Result<FrameSpec> ResolveFrame(const std::string& path, UpAxis up_axis, float scale) {
  FrameSpec f;
  const bool z_default = DefaultsToZUp(path);
  const std::string config = StageConfigFor(path);
  if (z_default) f.up = {0, 0, 1};
  f.up_source = z_default ? "Habitat's default for this format (no stage config)" : "as stored (not glTF)";
  f.scale_source = "default";
  if (!config.empty()) {
    std::ifstream in(config, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    BN_RETURN_IF_ERROR(CheckJsonNesting(text, config));
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      return ParseError(config + ": " + e.what());
    }
    if (!j.is_object()) return ParseError(config + ": expected a JSON object");
    if (j.contains("up")) {
      BN_ASSIGN_OR_RETURN(f.up, ReadVec3(j, "up", config));
      f.up_source = config;
    }
    f.front = DefaultFront(f.up);
    if (j.contains("front")) {
      BN_ASSIGN_OR_RETURN(f.front, ReadVec3(j, "front", config));
      f.up_source = config;
    }
    if (j.contains("scale")) {
      BN_ASSIGN_OR_RETURN(f.scale, ReadVec3(j, "scale", config));
      f.scale_source = config;
    }
  } else {
    f.front = DefaultFront(f.up);
  }
  if (up_axis != UpAxis::kAuto) {
    f.up = up_axis == UpAxis::kZ ? Vec3f{0, 0, 1} : Vec3f{0, 1, 0};
    f.front = DefaultFront(f.up);
    f.up_source = "override (--up / scene.up)";
  }
  if (scale > 0) {
    f.scale = {scale, scale, scale};
    f.scale_source = "override (--scale / scene.scale)";
  }
  const std::string where = config.empty() ? path : config;
  const float nu = f.up.Norm(), nf = f.front.Norm();
  if (nu < 1e-6f || nf < 1e-6f) return ParseError(where + ": 'up' and 'front' must be non-zero");
  f.up = f.up * (1.f / nu);
  f.front = f.front * (1.f / nf);
  if (std::fabs(f.up.Dot(f.front)) > 1e-3f) return ParseError(where + ": 'up' and 'front' must be perpendicular");
  if (!(f.scale.x > 0 && f.scale.y > 0 && f.scale.z > 0)) return ParseError(where + ": 'scale' must be positive");
  f.frame = FrameFromUpFront(f.up, f.front, f.scale);
  return f;
}

// ---------------------------------------------------------------------------------------------------------
// Geometry import

// A loaded mesh plus what semantics need and SceneMesh does not keep.
struct RawScene {
  SceneMesh mesh;
  bool has_vertex_colors = false;
  std::vector<std::array<uint8_t, 3>> vertex_colors;  // [V] raw 8-bit COLOR_0 (black where a mesh has none)
  std::vector<int32_t> triangle_node;                 // [T] node index, when node info was requested
  std::vector<std::string> node_names;                // preorder (parents before children)
  std::vector<int32_t> node_parent;
};

uint8_t ToByte(float c) { return static_cast<uint8_t>(std::lround(std::clamp(c, 0.f, 1.f) * 255.f)); }

// Linear [0,1] -> sRGB byte through a 4096-entry table (pow per triangle channel was a visible cost).
uint8_t LinearToSrgbByte(float c) {
  static const std::array<uint8_t, 4097> kTable = [] {
    std::array<uint8_t, 4097> t{};
    for (int i = 0; i <= 4096; ++i) {
      const float x = i / 4096.f;
      t[i] = ToByte(x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.f / 2.4f) - 0.055f);
    }
    return t;
  }();
  return kTable[static_cast<int>(std::clamp(c, 0.f, 1.f) * 4096.f + 0.5f)];
}

// Decodes an embedded (compressed PNG/JPEG, or raw texel) or external texture. Failure is not fatal:
// e.g. HM3D's Basis-compressed textures cannot be decoded here and fall back to the material colour.
bool DecodeTexture(const aiScene* scene, const std::string& scene_path, const std::string& ref, Texture* out) {
  if (const aiTexture* t = scene->GetEmbeddedTexture(ref.c_str())) {
    if (t->mHeight == 0) {
      return DecodeTextureBytes(std::string_view(reinterpret_cast<const char*>(t->pcData), t->mWidth), out);
    }
    if (int64_t{t->mWidth} * t->mHeight > kMaxTexturePixels) return false;
    out->width = static_cast<int>(t->mWidth);
    out->height = static_cast<int>(t->mHeight);
    out->rgb.resize(static_cast<size_t>(t->mWidth) * t->mHeight * 3);
    for (size_t i = 0; i < static_cast<size_t>(t->mWidth) * t->mHeight; ++i) {
      out->rgb[3 * i + 0] = t->pcData[i].r;
      out->rgb[3 * i + 1] = t->pcData[i].g;
      out->rgb[3 * i + 2] = t->pcData[i].b;
    }
    return true;
  }
  const std::string file = Join(fs::path(scene_path).parent_path().string(), ref);
  if (!IsFile(file)) return false;
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return DecodeTextureBytes(bytes, out);
}

struct MaterialInfo {
  float color[3] = {1, 1, 1};  // base colour factor (linear for glTF)
  int32_t texture = -1;        // index into SceneMesh::textures
};

uint32_t ReadU32(std::string_view bytes, size_t at) {
  uint32_t v = 0;
  std::memcpy(&v, bytes.data() + at, sizeof(v));
  return v;
}

constexpr uint32_t kGlbMagic = 0x46546C67u;      // "glTF"
constexpr uint32_t kGlbJsonChunk = 0x4E4F534Au;  // "JSON"

// Reads what CheckGltfBytes needs: a .gltf whole, a binary glTF's header and JSON chunk.
Status CheckGltfFile(const std::string& path) {
  const std::string lower = AsciiLower(path);
  const bool text = EndsWith(lower, ".gltf");
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) return Status::Ok();  // assimp reports the missing or unreadable file
  std::ifstream in(path, std::ios::binary);
  std::string bytes(text ? static_cast<size_t>(size) : std::min<size_t>(20, static_cast<size_t>(size)), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<size_t>(in.gcount()));
  if (!text && bytes.size() == 20 && ReadU32(bytes, 0) == kGlbMagic && ReadU32(bytes, 16) == kGlbJsonChunk) {
    const size_t chunk = std::min<size_t>(ReadU32(bytes, 12), static_cast<size_t>(size) - 20);
    bytes.resize(20 + chunk);
    in.read(bytes.data() + 20, static_cast<std::streamsize>(chunk));
    bytes.resize(20 + static_cast<size_t>(in.gcount()));
  }
  return CheckGltfBytes(bytes, size, text, path);
}

// assimp's messages repeat the file name ('... of file "/x/y.glb".'); ours already start with it.
std::string WithoutPath(std::string message, const std::string& path) {
  for (const std::string& quoted : {" \"" + path + "\"", "\"" + path + "\"", " " + path, path}) {
    for (size_t at = message.find(quoted); at != std::string::npos; at = message.find(quoted, at))
      message.erase(at, quoted.size());
  }
  return message;
}

Result<RawScene> ImportWithAssimp(const std::string& path, const Frame& frame, bool load_textures, bool want_nodes) {
  BN_RETURN_IF_ERROR(CheckGltfFile(path));
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
  // Triangulate only: other post-steps (FindInstances, JoinVertices, OptimizeMeshes) would reorder or merge
  // triangles, and HM3D id transfer relies on the file's triangle order.
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate);
  if (scene == nullptr)
    return ParseError(path + ": cannot import mesh: " + WithoutPath(importer.GetErrorString(), path));
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || scene->mRootNode == nullptr) {
    return ParseError(path + ": mesh file is incomplete (no scene graph)");
  }
  const std::string lower = AsciiLower(path);
  const bool linear_colors = EndsWith(lower, ".glb") || EndsWith(lower, ".gltf");  // glTF factors are linear

  RawScene raw;
  SceneMesh& mesh = raw.mesh;
  std::vector<MaterialInfo> materials(scene->mNumMaterials);
  std::unordered_map<std::string, int32_t> texture_of_ref;
  for (unsigned i = 0; i < scene->mNumMaterials; ++i) {
    const aiMaterial* mat = scene->mMaterials[i];
    aiColor4D c;
    if (aiGetMaterialColor(mat, AI_MATKEY_BASE_COLOR, &c) == AI_SUCCESS ||
        aiGetMaterialColor(mat, AI_MATKEY_COLOR_DIFFUSE, &c) == AI_SUCCESS) {
      materials[i].color[0] = c.r;
      materials[i].color[1] = c.g;
      materials[i].color[2] = c.b;
    }
    if (!load_textures) continue;
    aiString ref;
    if (mat->GetTexture(aiTextureType_BASE_COLOR, 0, &ref) != AI_SUCCESS &&
        mat->GetTexture(aiTextureType_DIFFUSE, 0, &ref) != AI_SUCCESS) {
      continue;
    }
    auto [it, fresh] = texture_of_ref.emplace(ref.C_Str(), -1);
    if (fresh) {
      Texture tex;
      if (DecodeTexture(scene, path, ref.C_Str(), &tex)) {
        it->second = static_cast<int32_t>(mesh.textures.size());
        mesh.textures.push_back(std::move(tex));
      } else {
        LogWarning(path + ": texture '" + ref.C_Str() + "' could not be decoded; using the material colour");
      }
    }
    materials[i].texture = it->second;
  }

  // Walk the node hierarchy (preorder) accumulating transforms; every instance of a mesh is emitted.
  struct Item {
    const aiNode* node;
    aiMatrix4x4 global;
    int32_t parent;
  };
  std::vector<Item> stack{{scene->mRootNode, scene->mRootNode->mTransformation, -1}};
  std::vector<std::pair<const aiNode*, aiMatrix4x4>> instances;
  std::vector<int32_t> instance_node;
  size_t max_vertices = 0, max_triangles = 0;
  while (!stack.empty()) {
    Item it = stack.back();
    stack.pop_back();
    const int32_t index = static_cast<int32_t>(raw.node_names.size());
    raw.node_names.emplace_back(it.node->mName.C_Str());
    raw.node_parent.push_back(it.parent);
    if (it.node->mNumMeshes > 0) {
      instances.emplace_back(it.node, it.global);
      instance_node.push_back(index);
      for (unsigned k = 0; k < it.node->mNumMeshes; ++k) {
        const unsigned mi = it.node->mMeshes[k];
        if (mi >= scene->mNumMeshes)
          return ParseError(path + ": node '" + it.node->mName.C_Str() + "' refers to a missing mesh");
        max_vertices += scene->mMeshes[mi]->mNumVertices;
        max_triangles += scene->mMeshes[mi]->mNumFaces;
      }
    }
    for (unsigned c = it.node->mNumChildren; c-- > 0;) {
      const aiNode* child = it.node->mChildren[c];
      stack.push_back({child, it.global * child->mTransformation, index});
    }
  }
  if (!want_nodes) {
    raw.node_names.clear();
    raw.node_parent.clear();
  }

  mesh.vertices.reserve(max_vertices);
  mesh.indices.reserve(max_triangles * 3);
  mesh.triangle_color.reserve(max_triangles);
  mesh.triangle_texture.reserve(max_triangles);
  if (want_nodes) raw.triangle_node.reserve(max_triangles);
  bool any_uv = false;
  for (size_t ii = 0; ii < instances.size(); ++ii) {
    const aiNode* node = instances[ii].first;
    const aiMatrix4x4& g = instances[ii].second;
    // Combined affine map: world = frame * global * p.
    float a[3][4];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        a[r][c] = frame.m[r][0] * g[0][c] + frame.m[r][1] * g[1][c] + frame.m[r][2] * g[2][c];
      }
    }
    const float det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                      a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                      a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    const bool mirrored = det < 0;  // a mirroring transform flips winding; swap to keep CCW front faces
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      const aiMesh* m = scene->mMeshes[node->mMeshes[k]];
      const uint32_t base = static_cast<uint32_t>(mesh.vertices.size());
      for (unsigned v = 0; v < m->mNumVertices; ++v) {
        const aiVector3D& p = m->mVertices[v];
        mesh.vertices.push_back({a[0][0] * p.x + a[0][1] * p.y + a[0][2] * p.z + a[0][3],
                                 a[1][0] * p.x + a[1][1] * p.y + a[1][2] * p.z + a[1][3],
                                 a[2][0] * p.x + a[2][1] * p.y + a[2][2] * p.z + a[2][3]});
      }
      const bool has_uv = m->HasTextureCoords(0);
      if (has_uv && !any_uv) {
        any_uv = true;
        mesh.uvs.resize(base);  // meshes before this one had none
      }
      if (any_uv) {
        for (unsigned v = 0; v < m->mNumVertices; ++v) {
          // assimp puts v = 0 at the image bottom; SceneMesh (like glTF) puts v = 0 at the top row.
          mesh.uvs.push_back(has_uv ? std::array<float, 2>{m->mTextureCoords[0][v].x, 1.f - m->mTextureCoords[0][v].y}
                                    : std::array<float, 2>{0.f, 0.f});
        }
      }
      const aiColor4D* vc = m->HasVertexColors(0) ? m->mColors[0] : nullptr;
      if (vc != nullptr && !raw.has_vertex_colors) {
        raw.has_vertex_colors = true;
        raw.vertex_colors.assign(base, {0, 0, 0});
      }
      if (raw.has_vertex_colors) {
        for (unsigned v = 0; v < m->mNumVertices; ++v) {
          raw.vertex_colors.push_back(vc ? std::array<uint8_t, 3>{ToByte(vc[v].r), ToByte(vc[v].g), ToByte(vc[v].b)}
                                         : std::array<uint8_t, 3>{0, 0, 0});
        }
      }
      const MaterialInfo& mat = m->mMaterialIndex < materials.size() ? materials[m->mMaterialIndex] : MaterialInfo{};
      const int32_t tex = has_uv ? mat.texture : -1;
      for (unsigned f = 0; f < m->mNumFaces; ++f) {
        const aiFace& face = m->mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines carry no surface
        uint32_t i0 = face.mIndices[0], i1 = face.mIndices[1], i2 = face.mIndices[2];
        if (i0 >= m->mNumVertices || i1 >= m->mNumVertices || i2 >= m->mNumVertices) {
          return ParseError(path + ": mesh '" + m->mName.C_Str() + "' face " + std::to_string(f) +
                            " has a vertex index out of range");
        }
        if (mirrored) std::swap(i1, i2);
        mesh.indices.insert(mesh.indices.end(), {base + i0, base + i1, base + i2});
        float rgb[3] = {mat.color[0], mat.color[1], mat.color[2]};
        if (vc != nullptr) {
          for (int ch = 0; ch < 3; ++ch) {
            rgb[ch] *= (vc[i0][ch] + vc[i1][ch] + vc[i2][ch]) / 3.f;
          }
        }
        std::array<uint8_t, 3> out;
        for (int ch = 0; ch < 3; ++ch) out[ch] = linear_colors ? LinearToSrgbByte(rgb[ch]) : ToByte(rgb[ch]);
        mesh.triangle_color.push_back(out);
        mesh.triangle_texture.push_back(tex);
        if (want_nodes) raw.triangle_node.push_back(instance_node[ii]);
      }
    }
  }
  if (mesh.NumTriangles() == 0) return ParseError(path + ": mesh file contains no triangles");
  if (mesh.textures.empty()) mesh.triangle_texture.clear();
  return raw;
}

// An MP3D semantic PLY as the scene itself (assimp would drop its per-face object ids).
Result<RawScene> ImportPly(const std::string& path, const Frame& frame, PlyMesh* ply_out) {
  BN_ASSIGN_OR_RETURN(PlyMesh ply, ReadPly(path));
  if (ply.NumTriangles() == 0) return ParseError(path + ": mesh file contains no triangles");
  RawScene raw;
  SceneMesh& mesh = raw.mesh;
  mesh.vertices.resize(ply.vertices.size());
  for (size_t i = 0; i < ply.vertices.size(); ++i) {
    const Vec3f& p = ply.vertices[i];
    mesh.vertices[i] = {frame.m[0][0] * p.x + frame.m[0][1] * p.y + frame.m[0][2] * p.z,
                        frame.m[1][0] * p.x + frame.m[1][1] * p.y + frame.m[1][2] * p.z,
                        frame.m[2][0] * p.x + frame.m[2][1] * p.y + frame.m[2][2] * p.z};
  }
  mesh.indices = ply.indices;
  const size_t t_count = ply.NumTriangles();
  mesh.triangle_color.assign(t_count, {200, 200, 200});
  if (!ply.vertex_colors.empty()) {
    for (size_t t = 0; t < t_count; ++t) {
      const auto& c0 = ply.vertex_colors[ply.indices[3 * t]];
      const auto& c1 = ply.vertex_colors[ply.indices[3 * t + 1]];
      const auto& c2 = ply.vertex_colors[ply.indices[3 * t + 2]];
      for (int ch = 0; ch < 3; ++ch)
        mesh.triangle_color[t][ch] = static_cast<uint8_t>((c0[ch] + c1[ch] + c2[ch] + 1) / 3);
    }
  }
  raw.node_names = {fs::path(path).stem().string()};
  raw.node_parent = {-1};
  raw.triangle_node.assign(t_count, 0);
  *ply_out = std::move(ply);
  return raw;
}

// ---------------------------------------------------------------------------------------------------------
// Semantics

uint32_t PackColor(const std::array<uint8_t, 3>& c) { return uint32_t(c[0]) << 16 | uint32_t(c[1]) << 8 | c[2]; }

std::string HexColor(uint32_t c) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "%06X", c);
  return buf;
}

// When the semantic mesh is not triangle-for-triangle the render mesh, its geometry becomes the scene's.
void ReplaceGeometry(SceneMesh* mesh, SceneMesh&& semantic) {
  mesh->vertices = std::move(semantic.vertices);
  mesh->indices = std::move(semantic.indices);
  mesh->triangle_color = std::move(semantic.triangle_color);
  mesh->uvs.clear();  // a semantic texture encodes ids, not appearance
  mesh->triangle_texture.clear();
  mesh->textures.clear();
}

Status AttachHm3d(SceneMesh* mesh, const SemanticSources& src, const Frame& frame) {
  BN_ASSIGN_OR_RETURN(std::vector<Hm3dSemanticEntry> table, ParseHm3dSemanticTxt(src.table_path));
  std::unordered_map<uint32_t, int32_t> id_of_color;
  id_of_color.reserve(table.size() * 2);
  for (const auto& e : table) id_of_color.emplace(e.color, e.id);

  BN_ASSIGN_OR_RETURN(RawScene sem, ImportWithAssimp(src.mesh_path, frame, /*load_textures=*/true, false));
  const SceneMesh& sm = sem.mesh;
  const size_t t_count = sm.NumTriangles();
  std::vector<int32_t> ids(t_count, -1);
  if (sem.has_vertex_colors) {
    // Older HM3D (and our procedural houses): per-vertex COLOR_0. A triangle takes the colour two of its
    // vertices share, else its first vertex's (flat-coloured objects give all three the same colour).
    for (size_t t = 0; t < t_count; ++t) {
      const auto& c0 = sem.vertex_colors[sm.indices[3 * t]];
      const auto& c1 = sem.vertex_colors[sm.indices[3 * t + 1]];
      const auto& c2 = sem.vertex_colors[sm.indices[3 * t + 2]];
      const uint32_t key = PackColor((c1 == c2 && c0 != c1) ? c1 : c0);
      if (key == 0) continue;  // black: unlabeled
      auto it = id_of_color.find(key);
      if (it == id_of_color.end()) {
        return ParseError(src.mesh_path + ": triangle " + std::to_string(t) + " has vertex colour #" + HexColor(key) +
                          ", which is not in " + src.table_path);
      }
      ids[t] = it->second;
    }
  } else if (!sm.textures.empty() && !sm.uvs.empty() && !sm.triangle_texture.empty()) {
    // HM3D v0.2: texture-based ids. One nearest-texel sample at the triangle's UV centroid per triangle;
    // an approximation for triangles spanning several objects' texels (the renderer can sample per pixel).
    size_t unknown = 0;
    uint32_t first_unknown = 0;
    for (size_t t = 0; t < t_count; ++t) {
      const int32_t ti = sm.triangle_texture[t];
      if (ti < 0) continue;
      const Texture& tex = sm.textures[ti];
      const auto& a = sm.uvs[sm.indices[3 * t]];
      const auto& b = sm.uvs[sm.indices[3 * t + 1]];
      const auto& c = sm.uvs[sm.indices[3 * t + 2]];
      float u = (a[0] + b[0] + c[0]) / 3.f, v = (a[1] + b[1] + c[1]) / 3.f;
      u -= std::floor(u);  // repeat wrapping
      v -= std::floor(v);
      const int x = std::min(static_cast<int>(u * tex.width), tex.width - 1);
      const int y = std::min(static_cast<int>(v * tex.height), tex.height - 1);
      const uint8_t* px = &tex.rgb[(static_cast<size_t>(y) * tex.width + x) * 3];
      const uint32_t key = uint32_t(px[0]) << 16 | uint32_t(px[1]) << 8 | px[2];
      if (key == 0) continue;
      auto it = id_of_color.find(key);
      if (it == id_of_color.end()) {
        if (unknown++ == 0) first_unknown = key;
        continue;
      }
      ids[t] = it->second;
    }
    if (unknown > 0) {
      LogWarning(src.mesh_path + ": " + std::to_string(unknown) + " triangles sample texture colours not in " +
                 src.table_path + " (first #" + HexColor(first_unknown) + "); left unlabeled");
    }
  } else {
    return ParseError(src.mesh_path + ": semantic mesh has neither vertex colours (COLOR_0) nor a decodable texture");
  }

  if (t_count == mesh->NumTriangles()) {
    mesh->triangle_object = std::move(ids);
  } else {
    ReplaceGeometry(mesh, std::move(sem.mesh));
    mesh->triangle_object = std::move(ids);
  }
  mesh->objects.clear();
  mesh->objects.reserve(table.size());
  for (auto& e : table) {
    SceneObject o;
    o.id = e.id;
    o.category = std::move(e.category);
    o.region_id = e.region_id;
    mesh->objects.push_back(std::move(o));
  }
  return Status::Ok();
}

Status AttachMp3d(SceneMesh* mesh, const SemanticSources& src, const Frame& frame, PlyMesh* loaded_ply) {
  BN_ASSIGN_OR_RETURN(Mp3dHouse house, ParseHouseFile(src.table_path));
  RawScene sem;
  PlyMesh ply;
  if (loaded_ply != nullptr && !loaded_ply->indices.empty()) {
    ply = std::move(*loaded_ply);
  } else {
    BN_ASSIGN_OR_RETURN(sem, ImportPly(src.mesh_path, frame, &ply));
  }
  if (ply.triangle_object.empty()) return ParseError(src.mesh_path + ": faces have no 'object_id' property");
  std::unordered_map<int32_t, int> known;
  known.reserve(house.objects.size() * 2);
  for (const auto& o : house.objects) known.emplace(o.index, 0);
  std::vector<int32_t> ids = std::move(ply.triangle_object);
  for (size_t t = 0; t < ids.size(); ++t) {
    if (ids[t] < 0) {
      ids[t] = -1;
      continue;
    }
    if (!known.count(ids[t])) {
      return ParseError(src.mesh_path + ": face " + std::to_string(t) + " has object_id " + std::to_string(ids[t]) +
                        ", which is not an object in " + src.table_path);
    }
  }
  if (ids.size() != mesh->NumTriangles()) ReplaceGeometry(mesh, std::move(sem.mesh));
  mesh->triangle_object = std::move(ids);
  mesh->objects.clear();
  for (const auto& o : house.objects) {
    SceneObject so;
    so.id = o.index;
    so.category = house.CategoryOf(o);
    so.region_id = o.region_id;
    mesh->objects.push_back(std::move(so));
  }
  return Status::Ok();
}

Status AttachYaml(SceneMesh* mesh, const RawScene& raw, const std::string& map_path,
                  std::vector<ScenePatternMatch>* matches) {
  BN_ASSIGN_OR_RETURN(std::vector<SemanticMapRule> rules, ParseSemanticMapYaml(map_path));
  matches->assign(rules.size(), ScenePatternMatch{});
  for (size_t r = 0; r < rules.size(); ++r) {
    (*matches)[r].pattern = rules[r].pattern;
    (*matches)[r].category = rules[r].category;
  }
  // Preorder: a parent is resolved before its children, and a matched node claims its whole subtree.
  std::vector<int32_t> node_object(raw.node_names.size(), -1);
  std::vector<int> object_rule;
  for (size_t n = 0; n < raw.node_names.size(); ++n) {
    const int32_t parent = raw.node_parent[n];
    if (parent >= 0 && node_object[parent] >= 0) {
      node_object[n] = node_object[parent];
      continue;
    }
    const int r = FirstMatchingRule(rules, raw.node_names[n]);
    if (r >= 0) ++(*matches)[static_cast<size_t>(r)].nodes;
    if (r >= 0) {
      node_object[n] = static_cast<int32_t>(object_rule.size());
      object_rule.push_back(r);
    }
  }
  // Matched nodes without triangles (lights, empties) are dropped; ids are 1.. in node order.
  std::vector<size_t> count(object_rule.size(), 0);
  for (int32_t node : raw.triangle_node) {
    if (node_object[node] >= 0) ++count[node_object[node]];
  }
  std::vector<int32_t> id_of(object_rule.size(), -1);
  mesh->objects.clear();
  for (size_t k = 0; k < object_rule.size(); ++k) {
    if (count[k] == 0) continue;
    SceneObject o;
    o.id = static_cast<int32_t>(mesh->objects.size()) + 1;
    o.category = rules[object_rule[k]].category;
    o.region_id = rules[object_rule[k]].region_id;
    id_of[k] = o.id;
    ScenePatternMatch& m = (*matches)[static_cast<size_t>(object_rule[k])];
    ++m.objects;
    m.triangles += count[k];
    mesh->objects.push_back(std::move(o));
  }
  const size_t t_count = mesh->NumTriangles();
  for (size_t t = 0; t < t_count; ++t) {
    const int32_t k = node_object[raw.triangle_node[t]];
    mesh->triangle_object[t] = k >= 0 ? id_of[k] : -1;
  }
  return Status::Ok();
}

// Sorts the object table and fills each object's world bounds and area-weighted centroid (one pass).
Status FinalizeObjects(SceneMesh* mesh) {
  auto& objects = mesh->objects;
  std::sort(objects.begin(), objects.end(), [](const SceneObject& a, const SceneObject& b) { return a.id < b.id; });
  // Tables downstream are indexed by id; each format's parser checks the range where it reads an id.
  if (!objects.empty() && (objects.front().id < 0 || objects.back().id > kMaxObjectId)) {
    const int32_t bad = objects.front().id < 0 ? objects.front().id : objects.back().id;
    return ParseError(mesh->source_path + ": object id " + std::to_string(bad) + " is outside [0, " +
                      std::to_string(kMaxObjectId) + "]");
  }
  for (size_t i = 1; i < objects.size(); ++i) {
    if (objects[i].id == objects[i - 1].id) {
      return Internal(mesh->source_path + ": duplicate object id " + std::to_string(objects[i].id));
    }
  }
  std::unordered_map<int32_t, uint32_t> slot_of;
  slot_of.reserve(objects.size() * 2);
  for (uint32_t i = 0; i < objects.size(); ++i) slot_of.emplace(objects[i].id, i);
  struct Acc {
    double area = 0, cx = 0, cy = 0, cz = 0;
  };
  std::vector<Acc> acc(objects.size());
  int32_t last_id = -1;
  uint32_t last_slot = 0;
  const size_t t_count = mesh->NumTriangles();
  for (size_t t = 0; t < t_count; ++t) {
    const int32_t id = mesh->triangle_object[t];
    if (id < 0) continue;
    if (id != last_id) {  // consecutive triangles mostly share an object: skip the hash lookup
      auto it = slot_of.find(id);
      if (it == slot_of.end()) {
        mesh->triangle_object[t] = -1;
        continue;
      }
      last_id = id;
      last_slot = it->second;
    }
    const Vec3f& a = mesh->vertices[mesh->indices[3 * t]];
    const Vec3f& b = mesh->vertices[mesh->indices[3 * t + 1]];
    const Vec3f& c = mesh->vertices[mesh->indices[3 * t + 2]];
    SceneObject& o = objects[last_slot];
    o.bounds.Extend(a);
    o.bounds.Extend(b);
    o.bounds.Extend(c);
    const double area = 0.5 * (b - a).Cross(c - a).Norm();
    Acc& s = acc[last_slot];
    s.area += area;
    s.cx += area * (a.x + b.x + c.x) / 3.0;
    s.cy += area * (a.y + b.y + c.y) / 3.0;
    s.cz += area * (a.z + b.z + c.z) / 3.0;
  }
  for (size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].bounds.Empty()) continue;  // declared but without triangles: centroid stays (0,0,0)
    objects[i].centroid = acc[i].area > 0 ? Vec3f{static_cast<float>(acc[i].cx / acc[i].area),
                                                  static_cast<float>(acc[i].cy / acc[i].area),
                                                  static_cast<float>(acc[i].cz / acc[i].area)}
                                          : objects[i].bounds.Center();  // degenerate (zero-area) triangles only
  }
  return Status::Ok();
}

SemanticsFormat FormatFromName(const std::string& path) {
  const std::string lower = AsciiLower(path);
  if (EndsWith(lower, ".txt")) return SemanticsFormat::kHm3d;
  if (EndsWith(lower, ".house") || EndsWith(lower, "_semantic.ply")) return SemanticsFormat::kMp3d;
  if (EndsWith(lower, ".yaml") || EndsWith(lower, ".yml")) return SemanticsFormat::kYaml;
  return SemanticsFormat::kAuto;
}

std::string StripSuffix(const std::string& s, size_t n) { return s.substr(0, s.size() - n); }

std::string AxisName(const Vec3f& up) {
  if (up == Vec3f{0, 1, 0}) return "y";
  if (up == Vec3f{0, 0, 1}) return "z";
  if (up == Vec3f{1, 0, 0}) return "x";
  char buf[96];
  std::snprintf(buf, sizeof(buf), "up [%g, %g, %g]", up.x, up.y, up.z);
  return buf;
}

std::string Area(double m2) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f m2", m2);
  return buf;
}

void Warn(SceneLoadReport* report, const std::string& message) {
  LogWarning(message);
  report->warnings.push_back(message);
}

// Which file axis would leave walkable-facing surface, compared with the chosen one.
void CheckUpAxis(const SceneMesh& mesh, const FrameSpec& spec, SceneLoadReport* report) {
  report->up_facing_area_m2 = UpFacingArea(mesh, {0, 1, 0});
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const Vec3f file_axis{a == 0 ? 1.f : 0.f, a == 1 ? 1.f : 0.f, a == 2 ? 1.f : 0.f};
    if (std::fabs(file_axis.Dot(spec.up)) > 0.99f) continue;
    // The world direction the file axis has under the chosen frame.
    Vec3f w{spec.frame.m[0][a], spec.frame.m[1][a], spec.frame.m[2][a]};
    w = w * (1.f / w.Norm());
    const double area = UpFacingArea(mesh, w);
    if (area > report->best_other_up_facing_area_m2) {
      report->best_other_up_facing_area_m2 = area;
      report->best_other_up = names[a];
    }
  }
  if (report->best_other_up_facing_area_m2 >= 1.0 &&
      report->up_facing_area_m2 < 0.25 * report->best_other_up_facing_area_m2) {
    report->better_up = report->best_other_up;
    report->up_hint = report->better_up == "x"
                          ? "write a " + fs::path(mesh.source_path).stem().string() +
                                ".stage_config.json with \"up\": [1, 0, 0] beside it"
                          : "set --up " + report->better_up + " (scene.up: " + report->better_up + ")";
    Warn(report, mesh.source_path + ": with up axis " + report->up_axis + " (" + report->up_source + ") only " +
                     Area(report->up_facing_area_m2) + " of surface faces up, with " + report->better_up + " up " +
                     Area(report->best_other_up_facing_area_m2) + " would; the model is probably " + report->better_up +
                     "-up (glTF exporters write y-up): " + report->up_hint);
  }
}

Result<SceneMesh> LoadSceneImpl(const std::string& path, const SceneLoadOptions& options, SceneLoadReport* report) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFound(path + ": file not found");
  if (!IsFile(path)) return InvalidArgument(path + ": not a regular file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe.good()) return IoError(path + ": cannot read file");
  }
  BN_ASSIGN_OR_RETURN(FrameSpec spec, ResolveFrame(path, options.up_axis, options.scale));
  const Frame& frame = spec.frame;
  BN_ASSIGN_OR_RETURN(SemanticSources sources, ResolveSemantics(path, options));
  report->file_up = spec.up;
  report->file_front = spec.front;
  report->file_scale = spec.scale;
  report->up_axis = AxisName(spec.up);
  report->up_source = spec.up_source;
  report->scale_source = spec.scale_source;

  RawScene raw;
  PlyMesh scene_ply;
  if (EndsWith(AsciiLower(path), "_semantic.ply")) {
    BN_ASSIGN_OR_RETURN(raw, ImportPly(path, frame, &scene_ply));
  } else {
    BN_ASSIGN_OR_RETURN(raw, ImportWithAssimp(path, frame, options.load_textures, /*want_nodes=*/true));
  }
  report->nodes = static_cast<int>(raw.node_names.size());
  {
    std::vector<uint8_t> listed(raw.node_names.size(), 0);
    for (int32_t node : raw.triangle_node) {
      if (report->node_names.size() >= 12) break;
      if (listed[static_cast<size_t>(node)]++ == 0)
        report->node_names.push_back(raw.node_names[static_cast<size_t>(node)]);
    }
  }
  SceneMesh mesh = std::move(raw.mesh);
  mesh.source_path = path;
  mesh.triangle_object.assign(mesh.NumTriangles(), -1);
  switch (sources.format) {
    case SemanticsFormat::kHm3d: BN_RETURN_IF_ERROR(AttachHm3d(&mesh, sources, frame)); break;
    case SemanticsFormat::kMp3d: {
      const bool same = fs::equivalent(sources.mesh_path, path, ec);
      BN_RETURN_IF_ERROR(AttachMp3d(&mesh, sources, frame, same ? &scene_ply : nullptr));
      break;
    }
    case SemanticsFormat::kYaml:
      BN_RETURN_IF_ERROR(AttachYaml(&mesh, raw, sources.table_path, &report->semantic_rules));
      break;
    default: break;
  }
  if (sources.format == SemanticsFormat::kYaml) {
    size_t labelled = 0;
    for (const ScenePatternMatch& m : report->semantic_rules) labelled += m.objects;
    std::string names;
    for (size_t i = 0; i < report->node_names.size() && i < 6; ++i)
      names += (i ? ", " : "") + ("'" + report->node_names[i] + "'");
    if (labelled == 0) {
      Warn(report, sources.table_path + " labels no object of " + path + ": none of its " +
                       std::to_string(report->semantic_rules.size()) +
                       " patterns matches a node with triangles (the file has " + std::to_string(report->nodes) +
                       " nodes" + (names.empty() ? "" : ", e.g. " + names) +
                       "; an export that drops node names, e.g. OBJ without groups, cannot carry this map)");
    } else {
      for (const ScenePatternMatch& m : report->semantic_rules) {
        if (m.objects == 0) {
          Warn(report,
               sources.table_path + ": pattern '" + m.pattern + "' (" + m.category + ") matches no node of " + path);
        }
      }
    }
  }

  // Edits: only the render mesh's triangles carry nodes; a semantic mesh that replaced it is matched by category.
  SceneNodeTable nodes;
  nodes.names = std::move(raw.node_names);
  nodes.parent = std::move(raw.node_parent);
  if (raw.triangle_node.size() == mesh.NumTriangles()) nodes.triangle_node = std::move(raw.triangle_node);
  BN_RETURN_IF_ERROR(ApplySceneEdits(&mesh, &nodes, options.remove, options.non_walkable, report));
  if (mesh.NumTriangles() == 0) return InvalidArgument(path + ": scene.remove removed every triangle");
  for (const auto* list : {&report->remove, &report->non_walkable}) {
    const char* option = list == &report->remove ? "scene.remove" : "navmesh.non_walkable";
    for (const ScenePatternMatch& m : *list) {
      if (m.triangles == 0) {
        Warn(report, path + ": " + option + " pattern '" + m.pattern + "' matches no node name or object category");
      }
    }
  }

  // What differs from the file as Habitat would load it (a dataset's own navmesh was built from that).
  BN_ASSIGN_OR_RETURN(FrameSpec habitat, ResolveFrame(path, UpAxis::kAuto, 0));
  std::string edits;
  auto add = [&](const std::string& e) { edits += (edits.empty() ? "" : ", ") + e; };
  if (!(spec.up == habitat.up) || !(spec.front == habitat.front)) add("up axis " + report->up_axis);
  if (!(spec.scale == habitat.scale)) add("scale " + std::to_string(spec.scale.x));
  if (report->removed_triangles > 0) add(std::to_string(report->removed_triangles) + " triangles removed");
  if (report->non_walkable_triangles > 0)
    add(std::to_string(report->non_walkable_triangles) + " triangles non-walkable");
  mesh.geometry_edits = edits;

  mesh.bounds = Aabb{};
  for (const Vec3f& v : mesh.vertices) mesh.bounds.Extend(v);
  BN_RETURN_IF_ERROR(FinalizeObjects(&mesh));
  CheckUpAxis(mesh, spec, report);
  const Vec3f size = mesh.bounds.max - mesh.bounds.min;
  const float extent = std::max({size.x, size.y, size.z});
  if (extent > 500.f && options.scale <= 0) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.0f m", extent);
    Warn(report, path + ": the scene is " + buf +
                     " across; if its units are centimetres or millimetres, set "
                     "--scale 0.01 or 0.001 (scene.scale)");
  }
  return mesh;
}

}  // namespace

const char* UpAxisName(UpAxis axis) {
  switch (axis) {
    case UpAxis::kAuto: return "auto";
    case UpAxis::kY: return "y";
    case UpAxis::kZ: return "z";
  }
  return "?";
}

Result<UpAxis> ParseUpAxis(const std::string& text) {
  if (text == "auto" || text.empty()) return UpAxis::kAuto;
  if (text == "y") return UpAxis::kY;
  if (text == "z") return UpAxis::kZ;
  return InvalidArgument("up axis '" + text + "': expected auto, y or z");
}

const char* SemanticsFormatName(SemanticsFormat format) {
  switch (format) {
    case SemanticsFormat::kAuto: return "auto";
    case SemanticsFormat::kNone: return "none";
    case SemanticsFormat::kHm3d: return "hm3d";
    case SemanticsFormat::kMp3d: return "mp3d";
    case SemanticsFormat::kYaml: return "yaml";
  }
  return "?";
}

Result<SemanticSources> ResolveSemantics(const std::string& scene_path, const SceneLoadOptions& options) {
  SemanticSources s;
  if (options.semantics == SemanticsFormat::kNone) return s;
  const SceneName n = SplitSceneName(scene_path);
  const std::string& explicit_path = options.semantics_path;

  if (!explicit_path.empty()) {
    SemanticsFormat fmt =
        options.semantics != SemanticsFormat::kAuto ? options.semantics : FormatFromName(explicit_path);
    const std::string lower = AsciiLower(explicit_path);
    s.format = fmt;
    switch (fmt) {
      case SemanticsFormat::kHm3d:
        s.table_path = explicit_path;
        // X.semantic.txt -> X.semantic.glb
        s.mesh_path = (EndsWith(lower, ".txt") ? StripSuffix(explicit_path, 4) : explicit_path) + ".glb";
        break;
      case SemanticsFormat::kMp3d:
        if (EndsWith(lower, "_semantic.ply")) {
          s.mesh_path = explicit_path;
          s.table_path = StripSuffix(explicit_path, std::strlen("_semantic.ply")) + ".house";
        } else {
          s.table_path = explicit_path;
          s.mesh_path = (EndsWith(lower, ".house") ? StripSuffix(explicit_path, 6) : explicit_path) + "_semantic.ply";
        }
        break;
      case SemanticsFormat::kYaml: s.table_path = explicit_path; break;
      default:
        return InvalidArgument(explicit_path +
                               ": cannot tell the semantics format from the name (expected <id>.semantic.txt, "
                               "<id>.house, <id>_semantic.ply or a .yaml/.yml map)");
    }
    if (!IsFile(s.table_path)) return NotFound(s.table_path + ": semantics file not found");
    if (!s.mesh_path.empty() && !IsFile(s.mesh_path)) {
      return NotFound(s.mesh_path + ": semantic mesh not found (needed by " + s.table_path + ")");
    }
    return s;
  }

  const bool any = options.semantics == SemanticsFormat::kAuto;
  auto want = [&](SemanticsFormat f) { return any || options.semantics == f; };
  if (want(SemanticsFormat::kHm3d)) {
    const std::string txt = Join(n.dir, n.id + ".semantic.txt"), glb = Join(n.dir, n.id + ".semantic.glb");
    if (IsFile(txt) && IsFile(glb)) return SemanticSources{SemanticsFormat::kHm3d, txt, glb};
    if (IsFile(txt) != IsFile(glb)) {
      LogWarning(scene_path + ": found only one of " + txt + " and " + glb + "; HM3D semantics need both");
    }
    if (!any) return NotFound(scene_path + ": HM3D semantics need " + txt + " and " + glb);
  }
  if (want(SemanticsFormat::kMp3d)) {
    const std::string house = Join(n.dir, n.id + ".house"), ply = Join(n.dir, n.id + "_semantic.ply");
    if (IsFile(house) && IsFile(ply)) return SemanticSources{SemanticsFormat::kMp3d, house, ply};
    if (IsFile(house) != IsFile(ply)) {
      LogWarning(scene_path + ": found only one of " + house + " and " + ply + "; MP3D semantics need both");
    }
    if (!any) return NotFound(scene_path + ": MP3D semantics need " + house + " and " + ply);
  }
  if (want(SemanticsFormat::kYaml)) {
    for (const char* ext : {".semantics.yaml", ".semantics.yml"}) {
      const std::string map = Join(n.dir, n.stem + ext);
      if (IsFile(map)) return SemanticSources{SemanticsFormat::kYaml, map, ""};
    }
    if (!any) return NotFound(scene_path + ": no " + Join(n.dir, n.stem + ".semantics.yaml") + " beside the scene");
  }
  return s;
}

Status CheckGltfBytes(std::string_view bytes, uint64_t file_size, bool text_gltf, const std::string& path) {
  if (text_gltf) return CheckJsonNesting(bytes, path);
  // assimp accepts some truncated .glb files as empty scenes; the header's length field tells us directly.
  if (bytes.size() < 12 || ReadU32(bytes, 0) != kGlbMagic) return Status::Ok();  // not binary glTF
  const uint32_t version = ReadU32(bytes, 4), length = ReadU32(bytes, 8);
  if (version != 2) {
    return ParseError(path + ": binary glTF version " + std::to_string(version) + " (only version 2 is supported)");
  }
  if (length > file_size) {
    return ParseError(path + ": truncated binary glTF: the header declares " + std::to_string(length) +
                      " bytes, the file has " + std::to_string(file_size));
  }
  if (bytes.size() < 20 || ReadU32(bytes, 16) != kGlbJsonChunk) {
    return ParseError(path + ": binary glTF does not start with a JSON chunk");
  }
  const uint32_t chunk = ReadU32(bytes, 12);
  if (chunk > length - std::min<uint32_t>(length, 20) || bytes.size() < 20 + static_cast<size_t>(chunk)) {
    return ParseError(path + ": binary glTF JSON chunk of " + std::to_string(chunk) +
                      " bytes runs past the end of the file");
  }
  // assimp parses the chunk with a recursive parser: deep nesting would overflow the stack inside it.
  return CheckJsonNesting(bytes.substr(20, chunk), path + ": glTF JSON chunk");
}

SemanticSources DetectedSemanticsNames(const std::string& scene_path, SemanticsFormat format) {
  const SceneName n = SplitSceneName(scene_path);
  SemanticSources s;
  s.format = format;
  switch (format) {
    case SemanticsFormat::kHm3d:
      s.table_path = Join(n.dir, n.id + ".semantic.txt");
      s.mesh_path = Join(n.dir, n.id + ".semantic.glb");
      break;
    case SemanticsFormat::kMp3d:
      s.table_path = Join(n.dir, n.id + ".house");
      s.mesh_path = Join(n.dir, n.id + "_semantic.ply");
      break;
    case SemanticsFormat::kYaml: s.table_path = Join(n.dir, n.stem + ".semantics.yaml"); break;
    default: break;
  }
  return s;
}

Status WithUpAxisHint(const Status& status, const SceneLoadReport& report) {
  if (status.ok() || report.up_hint.empty()) return status;
  return Status(status.code(), status.message() + "; the up axis looks wrong: " + report.up_hint);
}

Result<SceneMesh> LoadScene(const std::string& path, const SceneLoadOptions& options, SceneLoadReport* report) {
  SceneLoadReport local;
  SceneLoadReport& out = report != nullptr ? *report : local;
  out = SceneLoadReport();
  // assimp, OpenCV, yaml-cpp and the standard library may throw; nothing escapes src/.
  try {
    return LoadSceneImpl(path, options, &out);
  } catch (const std::bad_alloc&) {
    return Internal(path + ": out of memory while loading");
  } catch (const std::exception& e) {
    return Internal(path + ": " + e.what());
  }
}

}  // namespace bn
