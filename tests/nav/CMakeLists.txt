bn_add_test(nav_tests
  SOURCES test_scenes.cpp navmesh_settings_test.cpp navmesh_test.cpp navmesh_io_test.cpp try_step_test.cpp
          follower_test.cpp
  LIBS batchnav_nav)

# Real habitat-sim scenes through the scene loader: a separate binary so nav_tests never waits on src/scene.
if(TARGET batchnav_scene)
  bn_add_test(nav_scene_tests SOURCES nav_scene_test.cpp LIBS batchnav_nav batchnav_scene)
endif()

# Micro-benchmarks (not a test): build-*/bin/nav_bench
if(TARGET benchmark::benchmark)
  add_executable(nav_bench nav_bench.cpp test_scenes.cpp)
  target_link_libraries(nav_bench PRIVATE batchnav_nav benchmark::benchmark)
  target_compile_definitions(nav_bench PRIVATE BN_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp")
endif()
