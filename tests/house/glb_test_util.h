#pragma once
// Test-side glb reader: checks the container (magic, version, lengths, chunk types, padding) and
// decodes the accessors our writer produces. Independent of the writer's code.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace bn::testing {

inline std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct ParsedGlb {
  bool ok = false;
  nlohmann::json json;
  std::string bin;
  std::vector<float> positions;  // 3 per vertex, file frame
  std::vector<float> normals;    // empty when absent
  std::vector<uint8_t> colors;   // 4 per vertex, sRGB bytes
  bool colors_linear = false;    // stored as linear floats (converted back for `colors`)
  std::vector<uint32_t> indices;
};

inline uint32_t U32(const std::string& b, size_t off) {
  uint32_t v;
  std::memcpy(&v, b.data() + off, 4);
  return v;
}

// Fills `out`; records gtest failures for every violated rule.
inline void ParseGlb(const std::string& bytes, ParsedGlb* out) {
  ASSERT_GE(bytes.size(), 28u);
  ASSERT_EQ(U32(bytes, 0), 0x46546C67u) << "magic";
  ASSERT_EQ(U32(bytes, 4), 2u) << "version";
  ASSERT_EQ(U32(bytes, 8), bytes.size()) << "total length";
  const uint32_t json_len = U32(bytes, 12);
  ASSERT_EQ(U32(bytes, 16), 0x4E4F534Au) << "first chunk must be JSON";
  ASSERT_EQ(json_len % 4, 0u);
  ASSERT_LE(20 + json_len + 8, bytes.size());
  const std::string json_text = bytes.substr(20, json_len);
  out->json = nlohmann::json::parse(json_text, nullptr, false);
  ASSERT_FALSE(out->json.is_discarded()) << "JSON chunk does not parse";
  const size_t bin_off = 20 + json_len;
  const uint32_t bin_len = U32(bytes, bin_off);
  ASSERT_EQ(U32(bytes, bin_off + 4), 0x004E4942u) << "second chunk must be BIN";
  ASSERT_EQ(bin_len % 4, 0u);
  ASSERT_EQ(bin_off + 8 + bin_len, bytes.size());
  out->bin = bytes.substr(bin_off + 8, bin_len);
  const nlohmann::json& j = out->json;
  ASSERT_EQ(j["asset"]["version"], "2.0");
  ASSERT_EQ(j["buffers"].size(), 1u);
  ASSERT_LE(j["buffers"][0]["byteLength"].get<size_t>(), bin_len);
  ASSERT_EQ(j["meshes"].size(), 1u);
  const nlohmann::json& prim = j["meshes"][0]["primitives"][0];
  ASSERT_EQ(prim["mode"], 4);
  auto view_bytes = [&](int accessor, size_t elem_size, size_t* count) -> std::string {
    const nlohmann::json& a = j["accessors"][accessor];
    const nlohmann::json& v = j["bufferViews"][a["bufferView"].get<int>()];
    *count = a["count"].get<size_t>();
    const size_t off = v["byteOffset"].get<size_t>(), len = v["byteLength"].get<size_t>();
    EXPECT_EQ(off % 4, 0u) << "unaligned buffer view";
    EXPECT_LE(off + len, out->bin.size());
    EXPECT_EQ(len, *count * elem_size);
    return out->bin.substr(off, len);
  };
  size_t vn = 0, n = 0;
  {
    const int acc = prim["attributes"]["POSITION"].get<int>();
    EXPECT_EQ(j["accessors"][acc]["componentType"], 5126);
    EXPECT_EQ(j["accessors"][acc]["type"], "VEC3");
    const std::string b = view_bytes(acc, 12, &vn);
    out->positions.resize(3 * vn);
    std::memcpy(out->positions.data(), b.data(), b.size());
    // min/max must bound the data (glTF requires them for POSITION).
    for (int k = 0; k < 3; ++k) {
      float mn = INFINITY, mx = -INFINITY;
      for (size_t v = 0; v < vn; ++v) {
        mn = std::fmin(mn, out->positions[3 * v + k]);
        mx = std::fmax(mx, out->positions[3 * v + k]);
      }
      EXPECT_FLOAT_EQ(j["accessors"][acc]["min"][k].get<float>(), mn);
      EXPECT_FLOAT_EQ(j["accessors"][acc]["max"][k].get<float>(), mx);
    }
  }
  if (prim["attributes"].contains("NORMAL")) {
    const std::string b = view_bytes(prim["attributes"]["NORMAL"].get<int>(), 12, &n);
    EXPECT_EQ(n, vn);
    out->normals.resize(3 * n);
    std::memcpy(out->normals.data(), b.data(), b.size());
  }
  {
    // Raw normalised bytes (semantic meshes) or linear floats (render meshes), returned as sRGB bytes.
    const int acc = prim["attributes"]["COLOR_0"].get<int>();
    EXPECT_EQ(j["accessors"][acc]["type"], "VEC4");
    const int type = j["accessors"][acc]["componentType"].get<int>();
    if (type == 5121) {
      EXPECT_EQ(j["accessors"][acc]["normalized"], true);
      const std::string b = view_bytes(acc, 4, &n);
      out->colors.assign(b.begin(), b.end());
      out->colors_linear = false;
    } else {
      ASSERT_EQ(type, 5126);
      const std::string b = view_bytes(acc, 16, &n);
      std::vector<float> f(4 * n);
      std::memcpy(f.data(), b.data(), b.size());
      out->colors.resize(4 * n);
      for (size_t i = 0; i < f.size(); ++i) {
        const double c = f[i];
        const double s = i % 4 == 3 ? c : (c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055);
        out->colors[i] = static_cast<uint8_t>(std::lround(std::clamp(s, 0.0, 1.0) * 255));
      }
      out->colors_linear = true;
    }
    EXPECT_EQ(n, vn);
  }
  {
    const int acc = prim["indices"].get<int>();
    EXPECT_EQ(j["accessors"][acc]["componentType"], 5125);
    const std::string b = view_bytes(acc, 4, &n);
    out->indices.resize(n);
    std::memcpy(out->indices.data(), b.data(), b.size());
    for (uint32_t i : out->indices) ASSERT_LT(i, vn);
  }
  out->ok = true;
}

}  // namespace bn::testing
