# SHF / LFG policies end to end through the evaluator against the in-process LLM server (cooccurrence).
bn_add_test(shf_tests SOURCES shf_eval_test.cpp LIBS batchnav_eval batchnav_gen batchnav_sim batchnav_llm)
