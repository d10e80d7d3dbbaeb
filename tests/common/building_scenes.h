#pragma once
// Small buildings the way users export them (one named node per part, a YAML map from node names to
// categories), made with the project's own writers: src/gen's mesh builder and src/scene's glb writer.
//
//   TwoRoomHouse: rooms A (x 0..4) and B (x 4.1..8.1), z 0..4, 2.5 m high, a 0.1 m wall between them with a
//     0.9 m doorway (z 1.5..2.4) closed by a door leaf ("Door_Leaf"), a flat roof slab (2.5..2.7), site
//     terrain 0.15 m below the floor (x -6..14, z -6..10), in room B a chair on the floor and a 1 x 4 m kitchen
//     counter (0.9 m high, against the far wall) with a plant at its end, a garden plant and a sofa on the
//     terrain and a chair on the roof. Every part is a box.
//   TwoStoreyHouse: 8 x 4 m, ground floor at 0, upper floor slab 2.8..3.0, roof 5.6..5.8; a straight stair
//     (18 treads, 1/6 m rise, 0.3 m run) along z 3..4 from x 1 up to a landing at x 6.4..8 (optional), and a
//     chair on each storey.
#include <array>
#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "src/gen/house_mesh_builder.h"
#include "src/scene/glb_writer.h"
#include "src/scene/scene_mesh.h"

namespace bn::testing {

struct Building {
  SceneMesh mesh;                             // world frame (y up), triangle_object = part id
  std::map<int32_t, std::string> names;       // part id -> node name
  std::map<int32_t, std::string> categories;  // part id -> category (for the YAML map)

  // Adds a named box part; returns its id.
  int32_t Part(const std::string& name, const std::string& category, const Vec3f& lo, const Vec3f& hi) {
    const int32_t id = static_cast<int32_t>(names.size()) + 1;
    names[id] = name;
    categories[id] = category;
    house::MeshBuilder b(&mesh);
    b.SetObject(id);
    b.Box(lo, hi, {180, 170, 160});
    return id;
  }

  // The glb with one node per part. y_up: the glTF convention (no rotation); else Habitat's z-up file frame.
  Status WriteGlb(const std::string& path, bool y_up) const {
    GlbWriteOptions o;
    o.z_up_file_frame = !y_up;
    o.object_node_names = names;
    o.generator = "batchnav test building";
    return WriteGlbFile(path, mesh, mesh.triangle_color, o);
  }

  // A YAML semantic map: one anchored rule per part name whose category is not empty.
  void WriteSemanticsMap(const std::string& path) const {
    std::ofstream out(path);
    for (const auto& [id, name] : names) {
      const std::string& category = categories.at(id);
      if (!category.empty()) out << "- pattern: '^" << name << "$'\n  category: " << category << "\n";
    }
  }

  // The same geometry as a Wavefront OBJ without object or group names (what some exporters do).
  void WriteObjWithoutNames(const std::string& path) const {
    std::ofstream out(path);
    for (const Vec3f& v : mesh.vertices) out << "v " << v.x << " " << v.y << " " << v.z << "\n";
    for (size_t t = 0; t < mesh.NumTriangles(); ++t) {
      out << "f " << mesh.indices[3 * t] + 1 << " " << mesh.indices[3 * t + 1] + 1 << " " << mesh.indices[3 * t + 2] + 1
          << "\n";
    }
  }
};

inline Building TwoRoomHouse() {
  Building b;
  const float h = 2.5f;
  b.Part("Terrain", "terrain", {-6, -0.45f, -6}, {14, -0.15f, 10});
  b.Part("Floor_A", "floor", {0, -0.1f, 0}, {4, 0, 4});
  b.Part("Floor_B", "floor", {4.1f, -0.1f, 0}, {8.1f, 0, 4});
  b.Part("Floor_Doorway", "floor", {4, -0.1f, 1.5f}, {4.1f, 0, 2.4f});
  b.Part("Wall_South", "wall", {-0.1f, -0.1f, -0.1f}, {8.2f, h, 0});
  b.Part("Wall_North", "wall", {-0.1f, -0.1f, 4}, {8.2f, h, 4.1f});
  b.Part("Wall_West", "wall", {-0.1f, -0.1f, 0}, {0, h, 4});
  b.Part("Wall_East", "wall", {8.1f, -0.1f, 0}, {8.2f, h, 4});
  b.Part("Wall_Middle_1", "wall", {4, -0.1f, 0}, {4.1f, h, 1.5f});
  b.Part("Wall_Middle_2", "wall", {4, -0.1f, 2.4f}, {4.1f, h, 4});
  b.Part("Wall_Middle_Lintel", "wall", {4, 2.05f, 1.5f}, {4.1f, h, 2.4f});
  b.Part("Door_Leaf", "door", {4.03f, 0, 1.5f}, {4.07f, 2.05f, 2.4f});
  b.Part("Roof", "roof", {-0.1f, h, -0.1f}, {8.2f, h + 0.2f, 4.1f});
  b.Part("Counter", "counter", {7.1f, 0, 0}, {8.1f, 0.9f, 4});
  b.Part("Chair_Room_B", "chair", {5.5f, 0, 1.2f}, {6.0f, 0.9f, 1.7f});
  b.Part("Plant_On_Counter", "plant", {7.45f, 0.9f, 3.45f}, {7.75f, 1.5f, 3.75f});
  b.Part("Plant_Garden", "plant", {10, -0.15f, 2}, {10.4f, 0.8f, 2.4f});
  b.Part("Chair_On_Roof", "chair", {2, h + 0.2f, 2}, {2.5f, h + 1.1f, 2.5f});
  b.Part("Sofa_Garden", "sofa", {11, -0.15f, 5}, {12.8f, 0.7f, 5.9f});
  return b;
}

inline Building TwoStoreyHouse(bool with_stair) {
  Building b;
  const float up = 3.0f;
  b.Part("Floor_Ground", "floor", {0, -0.1f, 0}, {8, 0, 4});
  b.Part("Wall_South", "wall", {-0.1f, -0.1f, -0.1f}, {8.1f, 5.6f, 0});
  b.Part("Wall_North", "wall", {-0.1f, -0.1f, 4}, {8.1f, 5.6f, 4.1f});
  b.Part("Wall_West", "wall", {-0.1f, -0.1f, 0}, {0, 5.6f, 4});
  b.Part("Wall_East", "wall", {8, -0.1f, 0}, {8.1f, 5.6f, 4});
  b.Part("Floor_Upper", "floor", {0, up - 0.2f, 0}, {8, up, 3});
  b.Part("Landing", "floor", {6.4f, up - 0.2f, 3}, {8, up, 4});
  b.Part("Roof", "roof", {-0.1f, 5.6f, -0.1f}, {8.1f, 5.8f, 4.1f});
  if (with_stair) {
    for (int i = 0; i < 18; ++i) {
      const float x0 = 1.0f + 0.3f * static_cast<float>(i);
      b.Part("Stair_Tread_" + std::to_string(i), "stairs", {x0, 0, 3},
             {x0 + 0.3f, up * static_cast<float>(i + 1) / 18.f, 4});
    }
  }
  b.Part("Chair_Ground", "chair", {2, 0, 1}, {2.5f, 0.9f, 1.5f});
  b.Part("Chair_Upper", "chair", {5, up, 1}, {5.5f, up + 0.9f, 1.5f});
  return b;
}

}  // namespace bn::testing
