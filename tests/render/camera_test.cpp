// CameraSpec validation (one test per bad field) and the intrinsics the mapping code relies on.
#include <gtest/gtest.h>

#include "src/render/camera.h"
#include "src/render/renderer.h"

namespace bn {
namespace {

void ExpectRejected(const CameraSpec& camera, const std::string& field) {
  const Status status = ValidateCamera(camera);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find(field), std::string::npos) << status.message();
}

TEST(ValidateCamera, DefaultsAreValid) { EXPECT_TRUE(ValidateCamera(CameraSpec{}).ok()); }

TEST(ValidateCamera, ZeroWidthIsRejected) {
  CameraSpec c;
  c.width = 0;
  ExpectRejected(c, "camera.width");
}

TEST(ValidateCamera, NegativeHeightIsRejected) {
  CameraSpec c;
  c.height = -4;
  ExpectRejected(c, "camera.height");
}

TEST(ValidateCamera, HugeWidthIsRejected) {
  CameraSpec c;
  c.width = 100000;
  ExpectRejected(c, "camera.width");
}

TEST(ValidateCamera, ZeroHfovIsRejected) {
  CameraSpec c;
  c.hfov_deg = 0.f;
  ExpectRejected(c, "camera.hfov_deg");
}

TEST(ValidateCamera, Hfov180IsRejected) {
  CameraSpec c;
  c.hfov_deg = 180.f;
  ExpectRejected(c, "camera.hfov_deg");
}

TEST(ValidateCamera, NanHfovIsRejected) {
  CameraSpec c;
  c.hfov_deg = NAN;
  ExpectRejected(c, "camera.hfov_deg");
}

TEST(ValidateCamera, InfiniteCameraHeightIsRejected) {
  CameraSpec c;
  c.height_m = INFINITY;
  ExpectRejected(c, "camera.height_m");
}

TEST(ValidateCamera, NegativeMinDepthIsRejected) {
  CameraSpec c;
  c.min_depth_m = -0.1f;
  ExpectRejected(c, "camera.min_depth_m");
}

TEST(ValidateCamera, MinDepthNotBelowMaxIsRejected) {
  CameraSpec c;
  c.min_depth_m = 5.f;
  c.max_depth_m = 5.f;
  ExpectRejected(c, "camera.max_depth_m");
}

TEST(ValidateCamera, CreateRejectsBadCamera) {
  CameraSpec c;
  c.hfov_deg = 200.f;
  auto renderer = BatchRenderer::Create(c, 1, false);
  ASSERT_FALSE(renderer.ok());
  EXPECT_NE(renderer.status().message().find("camera.hfov_deg"), std::string::npos);
}

TEST(BatchRendererCreate, ZeroSlotsIsRejected) {
  auto renderer = BatchRenderer::Create(CameraSpec{}, 0, false);
  ASSERT_FALSE(renderer.ok());
  EXPECT_NE(renderer.status().message().find("num_slots"), std::string::npos);
}

TEST(BatchRendererCreate, UnsupportedPacketWidthIsRejected) {
  auto renderer = BatchRenderer::Create(CameraSpec{}, 1, false, 4);
  ASSERT_FALSE(renderer.ok());
  EXPECT_NE(renderer.status().message().find("packet_width"), std::string::npos);
}

TEST(Intrinsics, MatchTheSeedCodeAt640x480) {
  const CameraIntrinsics k = IntrinsicsOf(CameraSpec{});
  EXPECT_NEAR(k.f_px, 320.0 / std::tan(39.5 * M_PI / 180.0), 1e-3);
  EXPECT_NEAR(k.f_px, 388.19, 0.01);
  EXPECT_FLOAT_EQ(k.cx, 319.5f);
  EXPECT_FLOAT_EQ(k.cy, 239.5f);
}

TEST(Intrinsics, CameraSitsAboveTheAgentBase) {
  AgentPose pose;
  pose.position = {1.f, 0.25f, -2.f};
  const Vec3f p = CameraPositionOf(CameraSpec{}, pose);
  EXPECT_FLOAT_EQ(p.x, 1.f);
  EXPECT_FLOAT_EQ(p.y, 0.25f + 0.88f);
  EXPECT_FLOAT_EQ(p.z, -2.f);
}

}  // namespace
}  // namespace bn
