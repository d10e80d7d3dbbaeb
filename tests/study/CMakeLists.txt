# batchnav study: spec errors, the cell grid, a 2x2 end to end with its effects checked by hand, SIGKILL +
# --resume through the CLI, changed cell configs refused.
bn_add_test(study_tests SOURCES study_test.cpp LIBS batchnav_eval batchnav_gen nlohmann_json::nlohmann_json)
add_dependencies(study_tests batchnav)
target_compile_definitions(study_tests PRIVATE BN_BATCHNAV_BIN="$<TARGET_FILE:batchnav>")
