#include "src/scene/ply_reader.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "src/core/python_float.h"
#include "src/scene/scene_mesh.h"

namespace bn {

namespace {

// Far beyond any building in metres or centimetres, and a float (a double beyond FLT_MAX is UB to convert).
constexpr double kMaxCoordinate = 1e9;

// A number from the file as text for a message, as Python prints it: it may not fit any integer type.
std::string NumberText(double v) {
  std::string out;
  if (!AppendPythonFloat(&out, v)) out = std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf";
  return out;
}

enum class PlyType { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

bool ParseType(const std::string& s, PlyType* t) {
  if (s == "char" || s == "int8")
    *t = PlyType::kInt8;
  else if (s == "uchar" || s == "uint8")
    *t = PlyType::kUInt8;
  else if (s == "short" || s == "int16")
    *t = PlyType::kInt16;
  else if (s == "ushort" || s == "uint16")
    *t = PlyType::kUInt16;
  else if (s == "int" || s == "int32")
    *t = PlyType::kInt32;
  else if (s == "uint" || s == "uint32")
    *t = PlyType::kUInt32;
  else if (s == "float" || s == "float32")
    *t = PlyType::kFloat32;
  else if (s == "double" || s == "float64")
    *t = PlyType::kFloat64;
  else
    return false;
  return true;
}

size_t SizeOf(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUInt8: return 1;
    case PlyType::kInt16:
    case PlyType::kUInt16: return 2;
    case PlyType::kInt32:
    case PlyType::kUInt32:
    case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 0;
}

struct Property {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::kUInt8;
  PlyType type = PlyType::kFloat32;
};

struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> properties;
};

// Reads values one at a time from the body, binary little-endian or ascii. Returns false at the end of data.
class Cursor {
 public:
  Cursor(const char* begin, const char* end, bool ascii) : p_(begin), end_(end), ascii_(ascii) {}

  bool Next(PlyType t, double* out) {
    if (ascii_) {
      while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\n' || *p_ == '\r')) ++p_;
      if (p_ >= end_) return false;
      char* stop = nullptr;
      *out = std::strtod(p_, &stop);  // the buffer is NUL-terminated, so strtod cannot overrun
      if (stop == p_) return false;
      p_ = stop;
      return true;
    }
    size_t n = SizeOf(t);
    if (static_cast<size_t>(end_ - p_) < n) return false;
    switch (t) {
      case PlyType::kInt8: *out = Load<int8_t>(); break;
      case PlyType::kUInt8: *out = Load<uint8_t>(); break;
      case PlyType::kInt16: *out = Load<int16_t>(); break;
      case PlyType::kUInt16: *out = Load<uint16_t>(); break;
      case PlyType::kInt32: *out = Load<int32_t>(); break;
      case PlyType::kUInt32: *out = Load<uint32_t>(); break;
      case PlyType::kFloat32: *out = Load<float>(); break;
      case PlyType::kFloat64: *out = Load<double>(); break;
    }
    p_ += n;
    return true;
  }

 private:
  template <class T>
  T Load() const {
    T v;
    std::memcpy(&v, p_, sizeof(T));  // the host is little-endian (x86-64/arm64)
    return v;
  }
  const char* p_;
  const char* end_;
  bool ascii_;
};

int FindProperty(const Element& e, std::initializer_list<const char*> names) {
  for (size_t i = 0; i < e.properties.size(); ++i) {
    for (const char* n : names) {
      if (e.properties[i].name == n) return static_cast<int>(i);
    }
  }
  return -1;
}

// A colour channel as stored (0..255 for uchar; other types are clamped, NaN is 0).
uint8_t ColorByte(double v) { return static_cast<uint8_t>(v >= 0 ? (v <= 255 ? v : 255) : 0); }

}  // namespace

Result<PlyMesh> ReadPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) return NotFound(path + ": file not found");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return IoError(path + ": read failed");
  return ParsePly(data, path);
}

Result<PlyMesh> ParsePly(const std::string& data, const std::string& path) {
  // Header: "ply", "format ...", "element ...", "property ...", "comment ...", "end_header".
  size_t pos = 0;
  int line_no = 0;
  bool ascii = false, have_format = false;
  std::vector<Element> elements;
  for (;;) {
    size_t eol = data.find('\n', pos);
    if (eol == std::string::npos) return ParseError(path + ": PLY header has no end_header line");
    std::string line = data.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = eol + 1;
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    std::istringstream ss(line);
    std::string word;
    ss >> word;
    if (line_no == 1) {
      if (word != "ply") return ParseError(where + "not a PLY file (first line must be 'ply')");
      continue;
    }
    if (word == "end_header") break;
    if (word == "comment" || word == "obj_info" || word.empty()) continue;
    if (word == "format") {
      std::string fmt, version;
      ss >> fmt >> version;
      if (fmt == "ascii")
        ascii = true;
      else if (fmt != "binary_little_endian")
        return ParseError(where + "unsupported PLY format '" + fmt + "'");
      have_format = true;
    } else if (word == "element") {
      Element e;
      long long count = -1;
      ss >> e.name >> count;
      if (e.name.empty() || count < 0) return ParseError(where + "expected 'element <name> <count>'");
      e.count = static_cast<size_t>(count);
      elements.push_back(std::move(e));
    } else if (word == "property") {
      if (elements.empty()) return ParseError(where + "property before any element");
      Property p;
      std::string type;
      ss >> type;
      if (type == "list") {
        std::string count_type, item_type;
        ss >> count_type >> item_type >> p.name;
        p.is_list = true;
        if (!ParseType(count_type, &p.count_type) || !ParseType(item_type, &p.type)) {
          return ParseError(where + "unknown list property types '" + count_type + " " + item_type + "'");
        }
      } else {
        ss >> p.name;
        if (!ParseType(type, &p.type)) return ParseError(where + "unknown property type '" + type + "'");
      }
      if (p.name.empty()) return ParseError(where + "property has no name");
      elements.back().properties.push_back(std::move(p));
    } else {
      return ParseError(where + "unexpected header keyword '" + word + "'");
    }
  }
  if (!have_format) return ParseError(path + ": PLY header has no format line");

  // Every element takes at least a byte (a digit and a separator in ascii): a count beyond the data is a lie
  // that must not size an allocation or a loop.
  for (const Element& e : elements) {
    if (e.count > data.size() - pos) {
      return ParseError(path + ": element " + e.name + " declares " + std::to_string(e.count) +
                        " entries, more than the " + std::to_string(data.size() - pos) + " bytes of data");
    }
  }
  PlyMesh mesh;
  const char* body = data.c_str() + pos;  // c_str() is NUL-terminated for the ascii strtod
  Cursor cur(body, data.c_str() + data.size(), ascii);
  double v = 0;
  bool have_vertices = false;
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, ir = -1, ig = -1, ib = -1, iidx = -1, iobj = -1;
    if (is_vertex) {
      ix = FindProperty(e, {"x"});
      iy = FindProperty(e, {"y"});
      iz = FindProperty(e, {"z"});
      ir = FindProperty(e, {"red", "diffuse_red", "r"});
      ig = FindProperty(e, {"green", "diffuse_green", "g"});
      ib = FindProperty(e, {"blue", "diffuse_blue", "b"});
      if (ix < 0 || iy < 0 || iz < 0) return ParseError(path + ": element vertex lacks x, y or z");
      // One vertex list: a second would resize the vertices under the colours (and the faces' indices).
      if (have_vertices) return ParseError(path + ": element vertex appears twice");
      mesh.vertices.resize(e.count);
      if (ir >= 0 && ig >= 0 && ib >= 0) mesh.vertex_colors.resize(e.count);
      have_vertices = true;
    } else if (is_face) {
      iidx = FindProperty(e, {"vertex_indices", "vertex_index"});
      iobj = FindProperty(e, {"object_id"});
      if (iidx < 0 || !e.properties[iidx].is_list) {
        return ParseError(path + ": element face lacks a 'vertex_indices' list");
      }
      if (!have_vertices) return ParseError(path + ": element face comes before element vertex");
      mesh.indices.reserve(e.count * 3);
      if (iobj >= 0) mesh.triangle_object.reserve(e.count);
    }
    std::vector<uint32_t> poly;
    for (size_t r = 0; r < e.count; ++r) {
      int32_t object_id = -1;
      poly.clear();
      float xyz[3] = {0, 0, 0};
      uint8_t rgb[3] = {0, 0, 0};
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        const int ki = static_cast<int>(k);
        if (p.is_list) {
          if (!cur.Next(p.count_type, &v)) {
            return ParseError(path + ": data ends inside element " + e.name + " " + std::to_string(r) + " of " +
                              std::to_string(e.count));
          }
          if (!(v >= 0 && v <= static_cast<double>(data.size()))) {
            return ParseError(path + ": element " + e.name + " " + std::to_string(r) + ": list length " +
                              std::to_string(v) + " is not a count that fits the file");
          }
          const long long n = static_cast<long long>(v);
          for (long long j = 0; j < n; ++j) {
            if (!cur.Next(p.type, &v)) {
              return ParseError(path + ": data ends inside element " + e.name + " " + std::to_string(r) + " of " +
                                std::to_string(e.count));
            }
            if (ki == iidx) {
              if (v < 0 || v >= static_cast<double>(mesh.vertices.size())) {
                return ParseError(path + ": face " + std::to_string(r) + ": vertex index " + NumberText(v) +
                                  " out of range (" + std::to_string(mesh.vertices.size()) + " vertices)");
              }
              poly.push_back(static_cast<uint32_t>(v));
            }
          }
          continue;
        }
        if (!cur.Next(p.type, &v)) {
          return ParseError(path + ": data ends inside element " + e.name + " " + std::to_string(r) + " of " +
                            std::to_string(e.count));
        }
        if (is_vertex && (ki == ix || ki == iy || ki == iz) && !(std::fabs(v) <= kMaxCoordinate)) {
          return ParseError(path + ": vertex " + std::to_string(r) + ": coordinate " + NumberText(v) +
                            " is not a finite number within 1e9");
        }
        if (is_vertex) {
          if (ki == ix)
            xyz[0] = static_cast<float>(v);
          else if (ki == iy)
            xyz[1] = static_cast<float>(v);
          else if (ki == iz)
            xyz[2] = static_cast<float>(v);
          else if (ki == ir)
            rgb[0] = ColorByte(v);
          else if (ki == ig)
            rgb[1] = ColorByte(v);
          else if (ki == ib)
            rgb[2] = ColorByte(v);
        } else if (is_face && ki == iobj) {
          if (!(v >= -1 && v <= kMaxObjectId) || v != std::floor(v)) {
            return ParseError(path + ": face " + std::to_string(r) + ": object_id " + std::to_string(v) +
                              " is not an instance id in [-1, " + std::to_string(kMaxObjectId) + "]");
          }
          object_id = static_cast<int32_t>(v);
        }
      }
      if (is_vertex) {
        mesh.vertices[r] = {xyz[0], xyz[1], xyz[2]};
        if (!mesh.vertex_colors.empty()) mesh.vertex_colors[r] = {rgb[0], rgb[1], rgb[2]};
      } else if (is_face) {
        // Polygons become fans; each triangle keeps the face's object id. Faces with < 3 vertices carry no area.
        for (size_t j = 2; j < poly.size(); ++j) {
          mesh.indices.insert(mesh.indices.end(), {poly[0], poly[j - 1], poly[j]});
          if (iobj >= 0) mesh.triangle_object.push_back(object_id);
        }
      }
    }
  }
  if (!have_vertices) return ParseError(path + ": PLY file has no vertex element");
  return mesh;
}

}  // namespace bn
