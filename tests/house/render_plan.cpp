// house_render_plan: draws a generated house seen from above (ceilings removed) into a PNG, for eyeballing
// layouts. Usage: house_render_plan [--seed S] [--index I] [--count N] [--fixed X Z] [--config FILE] [--out DIR]
// Writes <out>/plan_<scene id>.png (default out: BN_TEST_TMP).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <string>
#include <vector>

#include "src/gen/house_generator.h"

namespace {

cv::Mat RenderPlan(const bn::GeneratedHouse& h, float px_per_m) {
  const bn::SceneMesh& m = h.mesh;
  const float margin = 0.5f;
  const float x0 = m.bounds.min.x - margin, z0 = m.bounds.min.z - margin;
  const int w = static_cast<int>((m.bounds.max.x - m.bounds.min.x + 2 * margin) * px_per_m);
  const int ht = static_cast<int>((m.bounds.max.z - m.bounds.min.z + 2 * margin) * px_per_m);
  cv::Mat img(ht, w, CV_8UC3, cv::Scalar(40, 40, 40));
  // Painter's algorithm: lowest triangles first; ceilings skipped.
  std::vector<size_t> order;
  for (size_t t = 0; t < m.NumTriangles(); ++t) {
    const bn::SceneObject* o = m.FindObject(m.triangle_object[t]);
    if (o && o->category == "ceiling") continue;
    order.push_back(t);
  }
  auto top = [&](size_t t) {
    float y = -1e9f;
    for (int k = 0; k < 3; ++k) y = std::max(y, m.vertices[m.indices[3 * t + k]].y);
    return y;
  };
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return top(a) < top(b); });
  for (size_t t : order) {
    const bn::Vec3f& a = m.vertices[m.indices[3 * t]];
    const bn::Vec3f& b = m.vertices[m.indices[3 * t + 1]];
    const bn::Vec3f& c = m.vertices[m.indices[3 * t + 2]];
    const bn::Vec3f n = (b - a).Cross(c - a);
    const float len = n.Norm();
    if (len <= 0) continue;
    const float shade = 0.55f + 0.45f * std::fabs(n.y / len);
    const auto& col = m.triangle_color[t];
    const cv::Scalar bgr(col[2] * shade, col[1] * shade, col[0] * shade);
    cv::Point pts[3];
    const bn::Vec3f* v[3] = {&a, &b, &c};
    for (int k = 0; k < 3; ++k) {
      pts[k] = cv::Point(static_cast<int>((v[k]->x - x0) * px_per_m), static_cast<int>((v[k]->z - z0) * px_per_m));
    }
    cv::fillConvexPoly(img, pts, 3, bgr, cv::LINE_AA);
  }
  // Door clearance zones as thin outlines.
  for (const bn::HouseRect& r : h.door_clearance) {
    cv::rectangle(img,
                  cv::Point(static_cast<int>((r.min_x - x0) * px_per_m), static_cast<int>((r.min_z - z0) * px_per_m)),
                  cv::Point(static_cast<int>((r.max_x - x0) * px_per_m), static_cast<int>((r.max_z - z0) * px_per_m)),
                  cv::Scalar(60, 200, 60), 1);
  }
  for (size_t i = 0; i < h.rooms.size(); ++i) {
    const bn::HouseRect& r = h.rooms[i].rect;
    const cv::Point p(static_cast<int>((r.min_x - x0 + 0.25f) * px_per_m),
                      static_cast<int>((r.min_z - z0 + 0.45f) * px_per_m));
    cv::putText(img, std::to_string(i) + " " + h.rooms[i].type, p, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 200),
                1, cv::LINE_AA);
  }
  return img;
}

}  // namespace

int main(int argc, char** argv) {
  uint64_t seed = 1;
  int index = 0, count = 1;
  float fixed_x = 0, fixed_z = 0;
  std::string config_path = std::string(BN_SOURCE_DIR) + "/configs/house_rooms.yaml";
  std::string out = BN_TEST_TMP;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--seed")
      seed = std::stoull(next());
    else if (a == "--index")
      index = std::stoi(next());
    else if (a == "--count")
      count = std::stoi(next());
    else if (a == "--config")
      config_path = next();
    else if (a == "--out")
      out = next();
    else if (a == "--fixed") {
      fixed_x = std::stof(next());
      fixed_z = std::stof(next());
    } else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  bn::Result<bn::HouseConfig> config = bn::LoadHouseConfig(config_path);
  if (!config.ok()) {
    std::fprintf(stderr, "%s\n", config.status().ToString().c_str());
    return 2;
  }
  bn::HouseConfig c = *config;
  if (fixed_x > 0) c = bn::WithFixedFootprint(c, fixed_x, fixed_z);
  std::filesystem::create_directories(out);
  for (int k = index; k < index + count; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    bn::Result<bn::GeneratedHouse> h = bn::GenerateHouse(c, seed, k);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!h.ok()) {
      std::fprintf(stderr, "%s\n", h.status().ToString().c_str());
      return 1;
    }
    const std::string path = out + "/plan_" + h->id + ".png";
    cv::imwrite(path, RenderPlan(*h, 60.0f));
    std::printf("%s  %.1f x %.1f m  rooms %zu  objects %zu  triangles %zu  attempts %d  %.1f ms  -> %s\n",
                h->id.c_str(), h->size_x_m, h->size_z_m, h->rooms.size(), h->mesh.objects.size(),
                h->mesh.NumTriangles(), h->layout_attempts, ms, path.c_str());
    for (const std::string& g : h->missing_goal_categories) std::printf("  missing goal: %s\n", g.c_str());
  }
  return 0;
}
