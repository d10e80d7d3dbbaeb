#include "src/sim/instructnav_panorama.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <string_view>

#include "src/llm/chat.h"

namespace bn {

namespace {

// The canvas is built in BGR, like the code's arrays (its frames are BGR after cvtColor(obs['rgb'],
// BGR2RGB)), so the stamp colour (255, 0, 0) is the same blue and imencode sees the channel order it expects.
Status RenderBgr(const PanoramaLayout& l, const std::array<const uint8_t*, kPanoramaViews>& views, cv::Mat* canvas) {
  if (l.view_width <= 0 || l.view_height <= 0) return InvalidArgument("panorama: empty view size");
  try {
    *canvas = cv::Mat::zeros(l.canvas_height(), l.canvas_width(), CV_8UC3);
    cv::Mat tile;
    for (int i = 0; i < kPanoramaViews; ++i) {
      if (!PanoramaLayout::Tiled(i) || views[static_cast<size_t>(i)] == nullptr) continue;
      const cv::Mat rgb(l.view_height, l.view_width, CV_8UC3, const_cast<uint8_t*>(views[static_cast<size_t>(i)]));
      cv::cvtColor(rgb, tile, cv::COLOR_RGB2BGR);
      // Stamped on the tile itself, so text running past the tile's edge is clipped there.
      cv::putText(tile, "Direction " + std::to_string(i), cv::Point(100, 100), cv::FONT_HERSHEY_SIMPLEX, 2,
                  cv::Scalar(255, 0, 0), 6, cv::LINE_AA);
      tile.copyTo((*canvas)(cv::Rect(l.TileX(i), l.TileY(i), l.view_width, l.view_height)));
    }
  } catch (const cv::Exception& e) {
    return Internal(std::string("panorama: ") + e.what());
  }
  return Status::Ok();
}

Result<std::string> EncodeBgr(const cv::Mat& bgr, int quality) {
  if (quality < 1 || quality > 100) return InvalidArgument("JPEG quality must be in [1, 100]");
  std::vector<uchar> bytes;
  try {
    if (!cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, quality})) {
      return Internal("JPEG encoding failed");
    }
  } catch (const cv::Exception& e) {
    return Internal(std::string("JPEG encoding: ") + e.what());
  }
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace

Status RenderPanorama(const PanoramaLayout& layout, const std::array<const uint8_t*, kPanoramaViews>& views,
                      std::vector<uint8_t>* canvas_rgb) {
  cv::Mat bgr;
  BN_RETURN_IF_ERROR(RenderBgr(layout, views, &bgr));
  canvas_rgb->resize(static_cast<size_t>(layout.canvas_width()) * layout.canvas_height() * 3);
  cv::Mat out(layout.canvas_height(), layout.canvas_width(), CV_8UC3, canvas_rgb->data());
  cv::cvtColor(bgr, out, cv::COLOR_BGR2RGB);
  return Status::Ok();
}

Result<std::string> EncodeJpeg(const std::vector<uint8_t>& rgb, int width, int height, int quality) {
  if (width <= 0 || height <= 0 || rgb.size() != static_cast<size_t>(width) * height * 3) {
    return InvalidArgument("JPEG: image is not " + std::to_string(width) + " x " + std::to_string(height) + " RGB");
  }
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(height, width, CV_8UC3, const_cast<uint8_t*>(rgb.data())), bgr, cv::COLOR_RGB2BGR);
  return EncodeBgr(bgr, quality);
}

Result<std::string> PanoramaDataUrl(const PanoramaLayout& layout,
                                    const std::array<const uint8_t*, kPanoramaViews>& views, int jpeg_quality) {
  cv::Mat bgr;
  BN_RETURN_IF_ERROR(RenderBgr(layout, views, &bgr));
  BN_ASSIGN_OR_RETURN(std::string jpeg, EncodeBgr(bgr, jpeg_quality));
  return llm::JpegDataUrl(jpeg);
}

}  // namespace bn
