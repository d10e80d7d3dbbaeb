bn_add_test(eval_tests SOURCES evaluator_test.cpp profile_test.cpp results_test.cpp config_cli_test.cpp hardening_test.cpp
  compare_test.cpp
  LIBS batchnav_eval batchnav_gen nlohmann_json::nlohmann_json)
add_dependencies(eval_tests batchnav)
target_compile_definitions(eval_tests PRIVATE BN_BATCHNAV_BIN="$<TARGET_FILE:batchnav>")
