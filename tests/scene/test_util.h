#pragma once
// Shared helpers for the scene tests: scratch directories and PNG encoding for fixtures.
#include <opencv2/imgcodecs.hpp>

#include <unistd.h>
#include <filesystem>
#include <string>
#include <vector>

namespace bn::testing {

// A fresh, empty directory BN_TEST_TMP/scene/<pid>/<name> (per process: ctest runs tests in parallel).
inline std::string TmpDir(const std::string& name) {
  std::filesystem::path dir = std::filesystem::path(BN_TEST_TMP) / "scene" / std::to_string(getpid()) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// PNG bytes of an 8-bit RGB image given row-major [h][w][3] (row 0 = top).
inline std::vector<uint8_t> EncodePng(const std::vector<uint8_t>& rgb, int w, int h) {
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const uint8_t* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(p[2], p[1], p[0]);
    }
  }
  std::vector<uint8_t> out;
  cv::imencode(".png", img, out);
  return out;
}

}  // namespace bn::testing
