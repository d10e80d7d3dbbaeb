file(GLOB data_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
bn_add_library(batchnav_data
  SOURCES ${data_sources}
  PUBLIC_LIBS batchnav_core
  PRIVATE_LIBS nlohmann_json::nlohmann_json ZLIB::ZLIB)
