#pragma once
// The intuition query's image: InstructNav's concat_panoramic (INAV objnav_agent.py; seed-code-facts §5.4).
// The 12 views of the scan (view i at the planning heading turned 30 deg x i to the right) -> the odd views
// 1, 3, 5, 7, 9, 11 tiled 2 x 3 on a black canvas of (2H + 30) x (3W + 40) pixels: view i goes to row i / 6,
// column (i % 6) / 2, tile origin y = 10 (row + 1) + row H, x = column (W + 10). Each tile is stamped
// "Direction i" at (100, 100) (cv2.putText, FONT_HERSHEY_SIMPLEX, scale 2, thickness 6, LINE_AA, colour
// (255, 0, 0) in the code's BGR arrays, i.e. blue) before it is pasted. The canvas goes out as a JPEG
// (cv2.imencode('.jpg'): quality 95) in a data:image/jpeg;base64 URL. OpenCV stays inside the .cpp.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "src/core/status.h"

namespace bn {

constexpr int kPanoramaViews = 12;

struct PanoramaLayout {
  int view_width = 0;   // W
  int view_height = 0;  // H

  int canvas_width() const { return 3 * view_width + 40; }
  int canvas_height() const { return 2 * view_height + 30; }
  static bool Tiled(int view) { return view % 2 != 0 && view > 0 && view < kPanoramaViews; }
  int TileX(int view) const { return ((view % 6) / 2) * (view_width + 10); }
  int TileY(int view) const {
    const int row = view / 6;
    return 10 * (row + 1) + row * view_height;
  }
};

// The canvas as RGB bytes [canvas_height][canvas_width][3]. views[i]: view i as RGB [H][W][3]; only the
// tiled (odd) views are read and a nullptr one leaves its tile black. Errors: the layout is empty.
Status RenderPanorama(const PanoramaLayout& layout, const std::array<const uint8_t*, kPanoramaViews>& views,
                      std::vector<uint8_t>* canvas_rgb);

// JPEG bytes of an RGB canvas (quality 1..100; the code's cv2 default is 95). Errors: size mismatch,
// encoder failure.
Result<std::string> EncodeJpeg(const std::vector<uint8_t>& rgb, int width, int height, int quality);

// RenderPanorama + EncodeJpeg + data URL: "data:image/jpeg;base64,...".
Result<std::string> PanoramaDataUrl(const PanoramaLayout& layout,
                                    const std::array<const uint8_t*, kPanoramaViews>& views, int jpeg_quality);

}  // namespace bn
