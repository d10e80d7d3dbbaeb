# Dataset makers: procedural houses (configs/house_rooms.yaml) and ObjectNav episode generation on any scene.
# They sit beside src/eval (above scene, render, nav and data), so the evaluator never reaches into generation.
file(GLOB gen_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
bn_add_library(batchnav_gen
  SOURCES ${gen_sources}
  PUBLIC_LIBS batchnav_core batchnav_data batchnav_scene batchnav_render batchnav_nav
  PRIVATE_LIBS yaml-cpp nlohmann_json::nlohmann_json)
