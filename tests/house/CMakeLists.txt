# The loader round trip runs only once src/scene/scene_loader.cpp exists (it is another helper's module).
set(house_test_defs "")
if(EXISTS ${CMAKE_SOURCE_DIR}/src/scene/scene_loader.cpp)
  list(APPEND house_test_defs BN_HAVE_SCENE_LOADER=1)
endif()
bn_add_test(house_tests
  SOURCES house_config_test.cpp house_generator_test.cpp house_files_test.cpp glb_writer_test.cpp
  LIBS batchnav_gen nlohmann_json::nlohmann_json)
target_compile_definitions(house_tests PRIVATE ${house_test_defs})

# Tool: top-down PNG of generated houses (for looking at layouts), not part of the test suite.
add_executable(house_render_plan render_plan.cpp)
target_link_libraries(house_render_plan PRIVATE batchnav_gen ${OpenCV_LIBS})
target_include_directories(house_render_plan PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(house_render_plan PRIVATE BN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BN_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp")
