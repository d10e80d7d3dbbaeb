# Golden episodes.jsonl rows of every built-in policy (tests/golden/rows/); see golden_rows_test.cpp for the
# regenerate flag.
bn_add_test(golden_rows_tests SOURCES golden_rows_test.cpp LIBS batchnav_eval batchnav_gen batchnav_sim batchnav_llm)
