#include "src/render/headlight.h"

namespace bn {

void ShadeHeadlightLanes(int n, const float* __restrict nx, const float* __restrict ny, const float* __restrict nz,
                         const float* __restrict dir_x, const float* __restrict dir_y, const float* __restrict dir_z,
                         const uint32_t* __restrict color, uint32_t* __restrict out) {
  for (int i = 0; i < n; ++i) {
    const float shade = HeadlightShade(nx[i], ny[i], nz[i], dir_x[i], dir_y[i], dir_z[i]);
    const uint32_t c = color[i];
    out[i] = ShadedChannel(c & 0xffu, shade) | ShadedChannel((c >> 8) & 0xffu, shade) << 8 |
             ShadedChannel((c >> 16) & 0xffu, shade) << 16;
  }
}

}  // namespace bn
