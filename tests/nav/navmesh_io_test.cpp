#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "src/core/rng.h"
#include "src/nav/navmesh.h"
#include "src/nav/navmesh_cache.h"
#include "tests/common/error_cases.h"
#include "tests/nav/house_navmesh.h"
#include "tests/nav/test_scenes.h"

namespace bn {
namespace {

std::string Tmp(const std::string& name) {
  std::filesystem::create_directories(BN_TEST_TMP);
  return std::string(BN_TEST_TMP) + "/" + name;
}

std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void WriteBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

std::shared_ptr<NavMesh> House() { return test::HouseNavMesh(); }

TEST(NavMeshFile, HeaderIsHabitatVersionTwoWithSettings) {
  const std::vector<uint8_t> bytes = House()->Serialize();
  ASSERT_GT(bytes.size(), 40u + 56u + 8u);
  EXPECT_EQ(std::memcmp(bytes.data(), "TESM", 4), 0);  // 'MSET' little-endian
  int32_t version = 0, tiles = 0;
  std::memcpy(&version, bytes.data() + 4, 4);
  std::memcpy(&tiles, bytes.data() + 8, 4);
  EXPECT_EQ(version, 2);
  EXPECT_EQ(tiles, 1);
  float cell_size = 0, radius = 0;
  std::memcpy(&cell_size, bytes.data() + 40, 4);
  std::memcpy(&radius, bytes.data() + 40 + 12, 4);
  EXPECT_FLOAT_EQ(cell_size, 0.05f);
  EXPECT_FLOAT_EQ(radius, 0.18f);
  int32_t data_size = 0;
  std::memcpy(&data_size, bytes.data() + 96 + 4, 4);
  EXPECT_EQ(bytes.size(), 96u + 8u + static_cast<size_t>(data_size));
  EXPECT_EQ(std::memcmp(bytes.data() + 104, "VAND", 4), 0);  // Detour tile magic 'DNAV'
}

TEST(NavMeshFile, SavedNavmeshLoadsBackIdentical) {
  auto nav = House();
  const std::string path = Tmp("house.navmesh");
  ASSERT_TRUE(nav->Save(path).ok());
  auto loaded = NavMesh::Load(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  const NavMesh& back = **loaded;
  EXPECT_EQ(back.source(), path);
  EXPECT_TRUE(back.settings_known());
  EXPECT_TRUE(SettingsMatch(back.settings(), nav->settings()));
  const NavMeshStats a = nav->Stats(), b = back.Stats();
  EXPECT_EQ(a.num_polys, b.num_polys);
  EXPECT_EQ(a.num_vertices, b.num_vertices);
  EXPECT_EQ(a.num_detail_triangles, b.num_detail_triangles);
  EXPECT_EQ(a.num_islands, b.num_islands);
  EXPECT_EQ(a.navigable_area_m2, b.navigable_area_m2);
  EXPECT_EQ(nav->Triangles().vertices, back.Triangles().vertices);
  EXPECT_EQ(nav->Triangles().triangle_island, back.Triangles().triangle_island);
  for (uint64_t k = 0; k < 300; ++k) {
    CounterRng rng(5, k, 0);
    const Vec3f p = *nav->RandomNavigablePoint(rng);
    const Vec3f q = *nav->RandomNavigablePoint(rng);
    CounterRng rng2(5, k, 0);
    EXPECT_EQ(*back.RandomNavigablePoint(rng2), p);
    EXPECT_EQ(nav->GeodesicDistance(p, q), back.GeodesicDistance(p, q));
    EXPECT_EQ(nav->IslandId(q), back.IslandId(q));
    const Vec3f to = p + Vec3f{0.3f, 0, -0.2f};
    EXPECT_EQ(nav->TryStep(p, to).position, back.TryStep(p, to).position);
  }
  // Byte-identical re-save.
  const std::string again = Tmp("house_again.navmesh");
  ASSERT_TRUE(back.Save(again).ok());
  EXPECT_EQ(ReadBytes(path), ReadBytes(again));
  EXPECT_EQ(ReadBytes(path), nav->Serialize());
}

TEST(NavMeshFile, VersionOneLoadsWithHabitatDefaultSettings) {
  std::vector<uint8_t> bytes = House()->Serialize();
  // Version 1 = the same file without the 56-byte settings block.
  const int32_t version = 1;
  std::memcpy(bytes.data() + 4, &version, 4);
  bytes.erase(bytes.begin() + 40, bytes.begin() + 96);
  const std::string path = Tmp("v1.navmesh");
  WriteBytes(path, bytes);
  auto loaded = NavMesh::Load(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_FALSE((*loaded)->settings_known());
  EXPECT_TRUE(SettingsMatch((*loaded)->settings(), HabitatDefaultNavMeshSettings()));
  EXPECT_EQ((*loaded)->Stats().num_polys, House()->Stats().num_polys);
  const Vec3f a{1, 0, 1}, b{8, 0, 8};
  EXPECT_EQ((*loaded)->GeodesicDistance(a, b), House()->GeodesicDistance(a, b));
}

// Offsets into the first tile of a serialized navmesh: its data starts at byte 104 with a 100-byte dtMeshHeader,
// then vertices (12 B), polygons (dtPoly, 32 B), links (dtLink, 12 B), detail meshes (dtPolyDetail, 12 B),
// detail vertices (12 B) and detail triangles (4 B).
struct TileOffsets {
  size_t detail_meshes = 0, detail_tris = 0;
  explicit TileOffsets(const std::vector<uint8_t>& bytes) {
    int32_t c[12];
    std::memcpy(c, bytes.data() + 104, sizeof(c));  // magic, version, x, y, layer, userId, then the counts
    const size_t polys = size_t(c[6]), verts = size_t(c[7]), links = size_t(c[8]), dmeshes = size_t(c[9]),
                 dverts = size_t(c[10]);
    detail_meshes = 104 + 100 + verts * 12 + polys * 32 + links * 12;
    detail_tris = detail_meshes + dmeshes * 12 + dverts * 12;
  }
};

// A spoiled copy of House()'s file that Load must refuse: what the error names, whether it names the file's path
// too, and the status code where a case checks one (kOk: not checked).
struct BadFile {
  std::string name;
  std::string file;
  std::function<void(std::vector<uint8_t>&)> spoil;
  std::vector<std::string> message_has;
  bool names_path;
  StatusCode code;
};

void PrintTo(const BadFile& c, std::ostream* os) { *os << c.name; }

void SetVertexFloat(std::vector<uint8_t>& bytes, size_t offset, float value) {
  std::memcpy(bytes.data() + 104 + 100 + offset, &value, 4);  // the first vertex, right after the tile header
}

const BadFile kBadFiles[] = {
    {"WrongMagicIsRejectedNamingTheFile",
     "bad_magic.navmesh",
     [](std::vector<uint8_t>& b) { std::memcpy(b.data(), "XXXX", 4); },
     {"magic"},
     true,
     StatusCode::kParseError},
    {"UnknownVersionIsRejectedNamingTheFile",
     "bad_version.navmesh",
     [](std::vector<uint8_t>& b) {
       const int32_t version = 3;
       std::memcpy(b.data() + 4, &version, 4);
     },
     {"version 3"},
     true,
     StatusCode::kOk},
    {"TruncatedFileIsRejected",
     "truncated.navmesh",
     [](std::vector<uint8_t>& b) { b.resize(b.size() / 2); },
     {"exceeds the file"},
     true,
     StatusCode::kOk},
    {"ShortHeaderIsRejected",
     "short.navmesh",
     [](std::vector<uint8_t>& b) { b = {'T', 'E', 'S', 'M', 2, 0}; },
     {"shorter than"},
     false,
     StatusCode::kOk},
    {"CorruptTileMagicIsRejected",
     "bad_tile.navmesh",
     [](std::vector<uint8_t>& b) { b[104] = 'X'; },
     {"tile 0", "DNAV"},
     false,
     StatusCode::kOk},
    {"CorruptPolygonVertexIndexIsRejected",
     "bad_poly.navmesh",
     [](std::vector<uint8_t>& b) {
       // First polygon's first vertex index sits after the tile header (100 B incl. padding) and the vertices.
       int32_t vert_count = 0;
       std::memcpy(&vert_count, b.data() + 104 + 7 * 4, 4);  // dtMeshHeader::vertCount
       const size_t poly0 = 104 + 100 + static_cast<size_t>(vert_count) * 12;
       const uint16_t bad = 0xfffe;
       std::memcpy(b.data() + poly0 + 4, &bad, 2);  // dtPoly: firstLink (4 B), then verts[]
     },
     {"vertex index"},
     false,
     StatusCode::kOk},
    // A NaN corner made Detour's straight-path funnel loop forever (found by fuzz_navmesh; the regression input is
    // tests/fuzz/regressions/navmesh/): vertices must be finite at load.
    {"NonFiniteVertexIsRejectedNaN",
     "nan_vertex.navmesh",
     [](std::vector<uint8_t>& b) { SetVertexFloat(b, 0, std::numeric_limits<float>::quiet_NaN()); },
     {"not a finite number", "nan_vertex.navmesh"},
     false,
     StatusCode::kOk},
    {"NonFiniteVertexIsRejectedInfinity",
     "inf_vertex.navmesh",  // its own file: ctest may run the two cases at the same time
     [](std::vector<uint8_t>& b) { SetVertexFloat(b, 0, std::numeric_limits<float>::infinity()); },
     {"not a finite number", "inf_vertex.navmesh"},
     false,
     StatusCode::kOk},
    // A polygon whose detail mesh holds no usable triangle made dtNavMeshQuery::getPolyHeight read through a null
    // pointer (found by fuzz_navmesh; the input is in tests/fuzz/regressions/navmesh/): both are refused at load.
    {"EmptyDetailMeshIsRejected",
     "empty_detail.navmesh",
     [](std::vector<uint8_t>& b) { b[TileOffsets(b).detail_meshes + 9] = 0; },  // polygon 0's dtPolyDetail::triCount
     {"polygon 0 has an empty detail mesh"},
     false,
     StatusCode::kOk},
    {"DegenerateDetailTriangleIsRejected",
     "degenerate_detail.navmesh",
     [](std::vector<uint8_t>& b) {
       const TileOffsets at(b);
       uint32_t tri_base = 0;
       std::memcpy(&tri_base, b.data() + at.detail_meshes + 4, 4);  // polygon 0's dtPolyDetail::triBase
       uint8_t* tri = b.data() + at.detail_tris + tri_base * 4;
       tri[1] = tri[0];
     },
     {"polygon 0 has a degenerate detail triangle"},
     false,
     StatusCode::kOk},
    {"VertexFarFromTheOriginIsRejected",
     "far_vertex.navmesh",
     [](std::vector<uint8_t>& b) { SetVertexFloat(b, 8, 3e7f); },
     {"farther than 1000000 m"},
     false,
     StatusCode::kOk},  // the first vertex's z
};

class NavMeshFileBad : public ::testing::TestWithParam<BadFile> {};

TEST_P(NavMeshFileBad, IsRejected) {
  const BadFile& c = GetParam();
  std::vector<uint8_t> bytes = House()->Serialize();
  c.spoil(bytes);
  const std::string path = Tmp(c.file);
  WriteBytes(path, bytes);
  auto loaded = NavMesh::Load(path);
  testing::ExpectErrorHas(loaded, c.message_has);
  if (c.names_path) {
    EXPECT_NE(loaded.status().message().find(path), std::string::npos) << loaded.status().message();
  }
  if (c.code != StatusCode::kOk) {
    EXPECT_EQ(loaded.status().code(), c.code);
  }
}

INSTANTIATE_TEST_SUITE_P(NavMeshFile, NavMeshFileBad, ::testing::ValuesIn(kBadFiles), testing::CaseName<BadFile>);

TEST(NavMeshFile, MissingFileIsNotFound) {
  auto loaded = NavMesh::Load(Tmp("nope.navmesh"));
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().code(), StatusCode::kNotFound);
}

TEST(NavMeshCache, PathIsBesideTheScene) {
  EXPECT_EQ(NavMeshPathFor("data/scenes/abc/abc.glb"), "data/scenes/abc/abc.navmesh");
  EXPECT_EQ(NavMeshPathFor("dir.v2/abc.basis.glb"), "dir.v2/abc.basis.navmesh");
  EXPECT_EQ(NavMeshPathFor("dir.v2/abc"), "dir.v2/abc.navmesh");
}

// A fresh scene folder and cache folder per test.
struct CacheFixture {
  std::string scene_dir, cache_dir;
  explicit CacheFixture(const std::string& name) {
    scene_dir = Tmp("cache/" + name + "/scenes");
    cache_dir = Tmp("cache/" + name + "/cache");
    std::filesystem::remove_all(Tmp("cache/" + name));
    std::filesystem::create_directories(scene_dir);
  }
  NavMeshCacheOptions Options() const {
    NavMeshCacheOptions o;
    o.cache_dir = cache_dir;
    return o;
  }
};

std::filesystem::file_time_type MTime(const std::string& path) { return std::filesystem::last_write_time(path); }

TEST(NavMeshCache, BuildsIntoTheCacheFolderThenReusesAndNeverWritesBesideTheScene) {
  CacheFixture f("reuse");
  SceneMesh scene = test::TwoRoomScene();
  scene.source_path = f.scene_dir + "/two_rooms.glb";
  NavMeshCacheInfo info;
  auto first = LoadOrBuildNavMesh(scene, NavMeshSettings(), f.Options(), &info);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_EQ(info.source, NavMeshCacheInfo::Source::kBuilt);
  EXPECT_TRUE(info.saved);
  EXPECT_EQ(info.path, f.cache_dir + "/navmesh/" + NavMeshCacheKey(scene, NavMeshSettings()) + ".navmesh");
  EXPECT_NE(info.reason.find("no navmesh beside the scene"), std::string::npos) << info.reason;
  EXPECT_TRUE(std::filesystem::exists(f.cache_dir + "/navmesh/" + NavMeshCacheKey(scene, NavMeshSettings()) + ".json"));
  EXPECT_TRUE(std::filesystem::is_empty(f.scene_dir));

  auto second = LoadOrBuildNavMesh(scene, NavMeshSettings(), f.Options(), &info);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(info.source, NavMeshCacheInfo::Source::kCache);
  EXPECT_EQ((*second)->Serialize(), (*first)->Serialize());

  NavMeshSettings other;
  other.agent_radius_m = 0.1f;
  const std::string first_entry = info.path;
  auto third = LoadOrBuildNavMesh(scene, other, f.Options(), &info);
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(info.source, NavMeshCacheInfo::Source::kBuilt);
  EXPECT_NE(info.path, first_entry);  // another key: both builds stay cached
  EXPECT_TRUE(SettingsMatch((*third)->settings(), other));
  EXPECT_TRUE(std::filesystem::exists(first_entry));
  EXPECT_TRUE(std::filesystem::is_empty(f.scene_dir));
}

TEST(NavMeshCache, KeyFollowsGeometrySettingsAndNonWalkableMarks) {
  SceneMesh scene = test::TwoRoomScene();
  const std::string key = NavMeshCacheKey(scene, NavMeshSettings());
  EXPECT_EQ(key.size(), 32u);
  EXPECT_EQ(NavMeshCacheKey(test::TwoRoomScene(), NavMeshSettings()), key);
  scene.source_path = "elsewhere/two_rooms.glb";  // the same bytes anywhere are the same entry
  EXPECT_EQ(NavMeshCacheKey(scene, NavMeshSettings()), key);
  NavMeshSettings other;
  other.cell_height_m = 0.05f;
  EXPECT_NE(NavMeshCacheKey(scene, other), key);
  SceneMesh moved = scene;
  moved.vertices[0].y += 1e-3f;
  EXPECT_NE(NavMeshCacheKey(moved, NavMeshSettings()), key);
  SceneMesh marked = scene;
  marked.triangle_non_walkable.assign(marked.NumTriangles(), 0);
  marked.triangle_non_walkable[0] = 1;
  EXPECT_NE(NavMeshCacheKey(marked, NavMeshSettings()), key);
}

TEST(NavMeshCache, DatasetNavmeshIsUsedReadOnlyWhenItsSettingsFit) {
  CacheFixture f("dataset");
  SceneMesh scene = test::TwoRoomScene();
  scene.source_path = f.scene_dir + "/two_rooms.glb";
  const std::string own = f.scene_dir + "/two_rooms.navmesh";
  auto built = NavMesh::Build(scene, NavMeshSettings());
  ASSERT_TRUE(built.ok());
  ASSERT_TRUE((*built)->Save(own).ok());
  const std::vector<uint8_t> bytes = ReadBytes(own);
  const auto mtime = MTime(own);

  NavMeshCacheInfo info;
  auto nav = LoadOrBuildNavMesh(scene, NavMeshSettings(), f.Options(), &info);
  ASSERT_TRUE(nav.ok());
  EXPECT_EQ(info.source, NavMeshCacheInfo::Source::kDataset);
  EXPECT_EQ(info.path, own);
  EXPECT_FALSE(std::filesystem::exists(f.cache_dir));

  // Other settings: built into the cache; the dataset's file keeps its bytes and its time stamp.
  NavMeshSettings other;
  other.agent_radius_m = 0.1f;
  auto rebuilt = LoadOrBuildNavMesh(scene, other, f.Options(), &info);
  ASSERT_TRUE(rebuilt.ok());
  EXPECT_EQ(info.source, NavMeshCacheInfo::Source::kBuilt);
  EXPECT_NE(info.reason.find("other settings: agent_radius_m 0.18 (wanted 0.1)"), std::string::npos) << info.reason;
  EXPECT_EQ(info.path.rfind(f.cache_dir, 0), 0u);
  EXPECT_EQ(ReadBytes(own), bytes);
  EXPECT_EQ(MTime(own), mtime);

  // Edited geometry (scene.remove, an up override, ...): the dataset's navmesh does not describe it.
  scene.geometry_edits = "12 triangles removed";
  auto edited = LoadOrBuildNavMesh(scene, NavMeshSettings(), f.Options(), &info);
  ASSERT_TRUE(edited.ok());
  EXPECT_EQ(info.source, NavMeshCacheInfo::Source::kBuilt);
  EXPECT_NE(info.reason.find("built without the scene edits (12 triangles removed)"), std::string::npos) << info.reason;
  EXPECT_EQ(ReadBytes(own), bytes);
}

TEST(NavMeshCache, CorruptDatasetNavmeshIsLeftAloneAndACorruptCacheEntryIsReplaced) {
  CacheFixture f("corrupt");
  SceneMesh scene = test::FloorScene();
  scene.source_path = f.scene_dir + "/floor.glb";
  const std::string own = f.scene_dir + "/floor.navmesh";
  WriteBytes(own, {'n', 'o', 'p', 'e'});
  NavMeshCacheInfo info;
  auto nav = LoadOrBuildNavMesh(scene, NavMeshSettings(), f.Options(), &info);
  ASSERT_TRUE(nav.ok());
  EXPECT_EQ(info.source, NavMeshCacheInfo::Source::kBuilt);
  EXPECT_NE(info.reason.find("unreadable"), std::string::npos);
  EXPECT_EQ(ReadBytes(own), (std::vector<uint8_t>{'n', 'o', 'p', 'e'}));

  const std::string entry = info.path;
  WriteBytes(entry, {'b', 'a', 'd'});  // our own file, damaged: rebuilt in place
  nav = LoadOrBuildNavMesh(scene, NavMeshSettings(), f.Options(), &info);
  ASSERT_TRUE(nav.ok());
  EXPECT_EQ(info.source, NavMeshCacheInfo::Source::kBuilt);
  EXPECT_NE(info.reason.find("cache entry"), std::string::npos) << info.reason;
  EXPECT_TRUE(NavMesh::Load(entry).ok());
}

TEST(NavMeshCache, UnwritableCacheStillReturnsTheBuild) {
  SceneMesh scene = test::FloorScene();
  NavMeshCacheOptions options;
  options.cache_dir = "/proc/batchnav_no_such_dir";
  NavMeshCacheInfo info;
  auto nav = LoadOrBuildNavMesh(scene, NavMeshSettings(), options, &info);
  ASSERT_TRUE(nav.ok());
  EXPECT_FALSE(info.saved);
  EXPECT_NE(info.reason.find("not saved"), std::string::npos);
}

// Sets an environment variable for the scope of a test and restores it afterwards.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    const char* old = std::getenv(name);
    had_ = old != nullptr;
    if (had_) old_ = old;
    setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (had_) {
      setenv(name_, old_.c_str(), 1);
    } else {
      unsetenv(name_);
    }
  }

 private:
  const char* name_;
  bool had_ = false;
  std::string old_;
};

TEST(NavMeshCache, DefaultFolderFollowsXdgCacheHome) {
  {
    ScopedEnv xdg("XDG_CACHE_HOME", "/somewhere/cache");
    EXPECT_EQ(DefaultCacheDir(), "/somewhere/cache/batchnav");
  }
  ScopedEnv xdg("XDG_CACHE_HOME", "relative/is/ignored");
  ScopedEnv home("HOME", "/home/someone");
  EXPECT_EQ(DefaultCacheDir(), "/home/someone/.cache/batchnav");
}

}  // namespace
}  // namespace bn
