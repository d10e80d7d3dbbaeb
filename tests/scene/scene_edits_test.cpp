// scene.remove / navmesh.non_walkable on a hand-made mesh, the up-facing area behind the up-axis check, and
// the dataset's scene record (write, read back, bad input).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "src/scene/scene_edits.h"
#include "src/scene/scene_record.h"
#include "tests/scene/test_util.h"

namespace bn {
namespace {

// Four unit squares in the y = 0 plane (two triangles each), one per node: root "House" with children
// "Door_Leaf" (object 1, door) and "Rug" (object 2, rug); "Garden" (object 3, terrain) is a second root.
struct Fixture {
  SceneMesh mesh;
  SceneNodeTable nodes;
  Fixture() {
    nodes.names = {"House", "Floor", "Door_Leaf", "Rug", "Garden"};
    nodes.parent = {-1, 0, 0, 0, -1};
    const int32_t object_of_node[5] = {-1, -1, 1, 2, 3};
    for (int n = 1; n < 5; ++n) {
      const float x = static_cast<float>(n);
      const uint32_t base = static_cast<uint32_t>(mesh.vertices.size());
      mesh.vertices.insert(mesh.vertices.end(), {{x, 0, 0}, {x, 0, 1}, {x + 1, 0, 1}, {x + 1, 0, 0}});
      mesh.uvs.insert(mesh.uvs.end(), {{x, 0}, {x, 1}, {x + 1, 1}, {x + 1, 0}});
      mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
      for (int k = 0; k < 2; ++k) {
        mesh.triangle_object.push_back(object_of_node[n]);
        mesh.triangle_color.push_back({static_cast<uint8_t>(n), 0, 0});
        nodes.triangle_node.push_back(n);
      }
    }
    mesh.objects = {
        {1, "door", -1, {}, {}}, {2, "rug", -1, {}, {}}, {3, "terrain", -1, {}, {}}, {4, "lamp", -1, {}, {}}};
  }
};

TEST(SceneEdits, RemoveByNodeNameOrCategoryCompactsTheMesh) {
  Fixture f;
  SceneLoadReport report;
  ASSERT_TRUE(ApplySceneEdits(&f.mesh, &f.nodes, {"^door", "TERRAIN"}, {}, &report).ok());
  EXPECT_EQ(f.mesh.NumTriangles(), 4u);
  EXPECT_EQ(f.mesh.vertices.size(), 8u);  // only the kept squares' corners
  EXPECT_EQ(f.mesh.uvs.size(), 8u);
  for (uint32_t i : f.mesh.indices) EXPECT_LT(i, 8u);
  EXPECT_EQ(f.mesh.triangle_color[2][0], 3);  // Floor (1) then Rug (3) stay, in order
  ASSERT_EQ(f.mesh.objects.size(), 2u);       // door and terrain lost their triangles; the lamp never had any
  EXPECT_EQ(f.mesh.objects[0].category, "rug");
  EXPECT_EQ(f.mesh.objects[1].category, "lamp");
  ASSERT_EQ(report.remove.size(), 2u);
  EXPECT_EQ(report.remove[0].nodes, 1);    // case-insensitive: Door_Leaf
  EXPECT_EQ(report.remove[0].objects, 1);  // and the category door
  EXPECT_EQ(report.remove[0].triangles, 2u);
  EXPECT_EQ(report.remove[1].objects, 1);
  EXPECT_EQ(report.removed_triangles, 4u);
  EXPECT_TRUE(f.mesh.triangle_non_walkable.empty());
}

TEST(SceneEdits, ANodeTakesItsSubtreeAndNonWalkableMarksStay) {
  Fixture f;
  SceneLoadReport report;
  ASSERT_TRUE(ApplySceneEdits(&f.mesh, &f.nodes, {}, {"^House$"}, &report).ok());
  ASSERT_EQ(f.mesh.triangle_non_walkable.size(), 8u);
  for (size_t t = 0; t < 8; ++t) EXPECT_EQ(f.mesh.triangle_non_walkable[t], t < 6 ? 1 : 0) << t;
  EXPECT_EQ(report.non_walkable[0].nodes, 1);
  EXPECT_EQ(report.non_walkable[0].triangles, 6u);
  EXPECT_EQ(report.non_walkable_triangles, 6u);
  // Without node information only categories match.
  Fixture g;
  ASSERT_TRUE(ApplySceneEdits(&g.mesh, nullptr, {"^House$", "rug"}, {}, &report).ok());
  EXPECT_EQ(g.mesh.NumTriangles(), 6u);
  EXPECT_EQ(report.remove[0].triangles, 0u);
}

TEST(SceneEdits, InvalidPatternNamesTheOption) {
  Fixture f;
  const Status s = ApplySceneEdits(&f.mesh, &f.nodes, {}, {"(unclosed"}, nullptr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("navmesh.non_walkable: pattern '(unclosed'"), std::string::npos) << s.message();
}

TEST(SceneEdits, UpFacingAreaCountsFrontFacesWithinTheSlope) {
  Fixture f;
  // The squares' triangles wind (x,0,0) -> (x,0,1) -> (x+1,0,1): normal +y.
  EXPECT_NEAR(UpFacingArea(f.mesh, {0, 1, 0}), 4.0, 1e-9);
  EXPECT_NEAR(UpFacingArea(f.mesh, {0, -1, 0}), 0.0, 1e-9);
  EXPECT_NEAR(UpFacingArea(f.mesh, {0.6f, 0.8f, 0}), 4.0, 1e-9);  // 37 degrees off
  EXPECT_NEAR(UpFacingArea(f.mesh, {0.8f, 0.6f, 0}), 0.0, 1e-9);  // 53 degrees off
}

TEST(SceneRecord, WritesAndReadsBack) {
  const std::string dir = testing::TmpDir("scene_record");
  SceneRecord r;
  r.scene_id = "house/house.glb";
  r.source = "/data/it's here/house.glb";
  r.semantics = "yaml";
  r.semantics_source = "/maps/house.yaml";
  r.up_source = "override (--up / scene.up)";
  r.scale_source = "default";
  r.options.up_axis = UpAxis::kY;
  r.options.scale = 0.01f;
  r.options.remove = {"^Door", "a, b"};
  r.options.non_walkable = {"terrain"};
  r.files = {"scenes/house/house.glb"};
  const std::string path = dir + "/val.scenes.yaml";
  ASSERT_TRUE(WriteSceneRecords(path, {r}).ok());
  auto back = ReadSceneRecords(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->size(), 1u);
  const SceneRecord& b = (*back)[0];
  EXPECT_EQ(b.source, r.source);
  EXPECT_EQ(b.options.up_axis, UpAxis::kY);
  EXPECT_FLOAT_EQ(b.options.scale, 0.01f);
  EXPECT_EQ(b.options.remove, r.options.remove);
  EXPECT_EQ(b.options.non_walkable, r.options.non_walkable);
  EXPECT_EQ(b.files, r.files);
  EXPECT_EQ(SceneRecordsToYaml(*back), SceneRecordsToYaml({r}));
  EXPECT_EQ(SceneRecordPathFor("/d/episodes/val/val.json.gz"), "/d/episodes/val/val.scenes.yaml");
  EXPECT_TRUE(ReadSceneRecords(dir + "/none.yaml")->empty());

  std::ofstream(dir + "/bad.yaml") << "scenes:\n  - scene_id: a.glb\n    up: sideways\n";
  auto bad = ReadSceneRecords(dir + "/bad.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.yaml:3"), std::string::npos) << bad.status().message();
  std::ofstream(dir + "/unknown.yaml") << "scenes:\n  - scene_id: a.glb\n    colour: red\n";
  auto unknown = ReadSceneRecords(dir + "/unknown.yaml");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("unknown key 'colour'"), std::string::npos) << unknown.status().message();
}

}  // namespace
}  // namespace bn
