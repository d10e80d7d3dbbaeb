file(GLOB scene_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
bn_add_library(batchnav_scene
  SOURCES ${scene_sources}
  PUBLIC_LIBS batchnav_core
  PRIVATE_LIBS assimp::assimp yaml-cpp nlohmann_json::nlohmann_json ZLIB::ZLIB ${OpenCV_LIBS})
target_include_directories(batchnav_scene PRIVATE ${OpenCV_INCLUDE_DIRS})
