// CameraSpec validation (one test per bad field) and the intrinsics the mapping code relies on.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "src/render/camera.h"
#include "src/render/renderer.h"
#include "tests/common/error_cases.h"

namespace bn {
namespace {

void ExpectRejected(const CameraSpec& camera, const std::string& field) {
  const Status status = ValidateCamera(camera);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find(field), std::string::npos) << status.message();
}

TEST(ValidateCamera, DefaultsAreValid) { EXPECT_TRUE(ValidateCamera(CameraSpec{}).ok()); }

// One bad field per case: CameraSpec{} as `spoil` changes it, and the key the error must name.
using BadCamera = testing::SpoiledCase<CameraSpec>;

const BadCamera kBadCameras[] = {
    {"ZeroWidthIsRejected", [](CameraSpec& c) { c.width = 0; }, "camera.width"},
    {"NegativeHeightIsRejected", [](CameraSpec& c) { c.height = -4; }, "camera.height"},
    {"HugeWidthIsRejected", [](CameraSpec& c) { c.width = 100000; }, "camera.width"},
    {"ZeroHfovIsRejected", [](CameraSpec& c) { c.hfov_deg = 0.f; }, "camera.hfov_deg"},
    {"Hfov180IsRejected", [](CameraSpec& c) { c.hfov_deg = 180.f; }, "camera.hfov_deg"},
    {"NanHfovIsRejected", [](CameraSpec& c) { c.hfov_deg = NAN; }, "camera.hfov_deg"},
    {"InfiniteCameraHeightIsRejected", [](CameraSpec& c) { c.height_m = INFINITY; }, "camera.height_m"},
    {"NegativeMinDepthIsRejected", [](CameraSpec& c) { c.min_depth_m = -0.1f; }, "camera.min_depth_m"},
    {"MinDepthNotBelowMaxIsRejected", [](CameraSpec& c) { c.min_depth_m = c.max_depth_m = 5.f; }, "camera.max_depth_m"},
};

class ValidateCameraBad : public ::testing::TestWithParam<BadCamera> {};

TEST_P(ValidateCameraBad, IsRejected) {
  CameraSpec c;
  GetParam().spoil(c);
  ExpectRejected(c, GetParam().what);
}

INSTANTIATE_TEST_SUITE_P(ValidateCamera, ValidateCameraBad, ::testing::ValuesIn(kBadCameras),
                         testing::CaseName<BadCamera>);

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
