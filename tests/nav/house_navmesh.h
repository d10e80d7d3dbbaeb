#pragma once
// The navmesh of test::HouseScene() with the default settings, built once per test process and shared by the
// tests that only read it (every NavMesh query is const).
#include <gtest/gtest.h>

#include <memory>

#include "src/nav/navmesh.h"
#include "tests/nav/test_scenes.h"

namespace bn::test {

inline std::shared_ptr<NavMesh> HouseNavMesh() {
  static const std::shared_ptr<NavMesh> nav = [] {
    auto built = NavMesh::Build(HouseScene(), NavMeshSettings());
    EXPECT_TRUE(built.ok()) << built.status().ToString();
    return built.ok() ? *built : nullptr;
  }();
  return nav;
}

}  // namespace bn::test
