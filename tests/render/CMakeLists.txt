bn_add_test(render_tests SOURCES renderer_test.cpp camera_test.cpp test_scenes_test.cpp LIBS batchnav_render)

# `batchnav bench sensor` end to end (a separate binary so the library tests build without the CLI).
if(TARGET batchnav)
  bn_add_test(render_cli_tests SOURCES bench_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
  target_include_directories(render_cli_tests PRIVATE ${CMAKE_SOURCE_DIR})
  add_dependencies(render_cli_tests batchnav)
  target_compile_definitions(render_cli_tests PRIVATE BN_BATCHNAV_EXE="$<TARGET_FILE:batchnav>")
endif()
