bn_add_test(scene_tests
  SOURCES scene_loader_test.cpp semantics_test.cpp bad_input_test.cpp hostile_input_test.cpp scene_edits_test.cpp
  LIBS batchnav_scene nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(scene_tests PRIVATE ${OpenCV_INCLUDE_DIRS})

# The scene-info command end to end (a separate binary so the library tests build without the CLI).
if(TARGET batchnav)
  bn_add_test(scene_cli_tests SOURCES scene_info_cli_test.cpp LIBS nlohmann_json::nlohmann_json ${OpenCV_LIBS})
  target_include_directories(scene_cli_tests PRIVATE ${CMAKE_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
  add_dependencies(scene_cli_tests batchnav)
  target_compile_definitions(scene_cli_tests PRIVATE BN_BATCHNAV_EXE="$<TARGET_FILE:batchnav>")
endif()
