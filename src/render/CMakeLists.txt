bn_add_library(batchnav_render
  SOURCES renderer.cpp test_scenes.cpp
  PUBLIC_LIBS batchnav_scene batchnav_core
  PRIVATE_LIBS embree)
