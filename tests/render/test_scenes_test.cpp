// The synthetic scenes used by the renderer tests and `batchnav bench sensor`.
#include <gtest/gtest.h>

#include <memory>

#include "src/render/test_scenes.h"

namespace bn {
namespace {

TEST(AppendBox, FacesPointOutward) {
  SceneMesh mesh;
  AppendBox({{0.f, 0.f, 0.f}, {1.f, 2.f, 3.f}}, 5, {1, 2, 3}, &mesh, 2);
  ASSERT_EQ(mesh.NumTriangles(), 6u * 2 * 2 * 2);
  const Vec3f centre{0.5f, 1.f, 1.5f};
  for (size_t t = 0; t < mesh.NumTriangles(); ++t) {
    const Vec3f& p0 = mesh.vertices[mesh.indices[3 * t]];
    const Vec3f n = (mesh.vertices[mesh.indices[3 * t + 1]] - p0).Cross(mesh.vertices[mesh.indices[3 * t + 2]] - p0);
    EXPECT_GT(n.Dot(p0 - centre), 0.f) << "triangle " << t;
    EXPECT_EQ(mesh.triangle_object[t], 5);
  }
}

TEST(SyntheticApartment, IsDeterministicAndSizedLikeTheAnchorScene) {
  const SceneMesh a = MakeSyntheticApartment();
  const SceneMesh b = MakeSyntheticApartment();
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.indices, b.indices);
  // 6 slabs + 8 walls + placed furniture, 108 triangles per box at 3 subdivisions.
  const size_t furniture = a.objects.size() - 14;
  EXPECT_GE(furniture, 40u);
  EXPECT_EQ(a.NumTriangles(), (14 + furniture) * 108);
  EXPECT_NEAR(a.bounds.max.x - a.bounds.min.x, 10.4f, 2 * 0.005f + 1e-4f);  // slabs jitter by 5 mm
  ApartmentOptions other;
  other.seed = 2;
  EXPECT_NE(MakeSyntheticApartment(other).vertices, a.vertices);
}

TEST(SyntheticApartment, ObjectsAreSortedWithBounds) {
  const SceneMesh mesh = MakeSyntheticApartment();
  for (size_t i = 1; i < mesh.objects.size(); ++i) EXPECT_LT(mesh.objects[i - 1].id, mesh.objects[i].id);
  const SceneObject* floor = mesh.FindObject(1);
  ASSERT_NE(floor, nullptr);
  EXPECT_EQ(floor->category, "floor");
  EXPECT_NEAR(floor->bounds.max.y, 0.f, 0.005f + 1e-6f);  // 5 mm face jitter
  for (const SceneObject& object : mesh.objects) {
    EXPECT_FALSE(object.bounds.Empty()) << object.id;
    EXPECT_GE(object.centroid.x, object.bounds.min.x - 1e-4f);
    EXPECT_LE(object.centroid.x, object.bounds.max.x + 1e-4f);
  }
}

TEST(SampleViewPoses, PosesAreOnTheFloorAndOutsideFurniture) {
  auto scene = RenderScene::Build(std::make_shared<const SceneMesh>(MakeSyntheticApartment()));
  ASSERT_TRUE(scene.ok());
  const std::vector<AgentPose> poses = SampleViewPoses(**scene, 0.f, 32, 3);
  ASSERT_EQ(poses.size(), 32u);
  for (const AgentPose& pose : poses) {
    EXPECT_EQ(pose.position.y, 0.f);
    EXPECT_GT(pose.position.x, 0.f);
    EXPECT_LT(pose.position.x, 10.f);
    for (const SceneObject& object : (*scene)->mesh().objects) {
      if (object.id < 100) continue;  // furniture ids start at 100
      const bool inside = pose.position.x > object.bounds.min.x && pose.position.x < object.bounds.max.x &&
                          pose.position.z > object.bounds.min.z && pose.position.z < object.bounds.max.z;
      EXPECT_FALSE(inside) << "pose inside object " << object.id;
    }
  }
  const std::vector<AgentPose> again = SampleViewPoses(**scene, 0.f, 32, 3);
  EXPECT_EQ(again[31].position, poses[31].position);
}

}  // namespace
}  // namespace bn
