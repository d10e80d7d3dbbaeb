bn_add_test(nav_tests
  SOURCES test_scenes.cpp navmesh_settings_test.cpp navmesh_test.cpp navmesh_io_test.cpp try_step_test.cpp
          follower_test.cpp
  LIBS batchnav_nav)
