# The detector model: identity, measured recall vs the configured curve, false-positive / dropout rates,
# Markov persistence, order independence, mask morphology vs brute force, config-row parsers; and the
# perception.* config keys and presets.
bn_add_test(perception_tests SOURCES detector_test.cpp LIBS batchnav_perception)
bn_add_test(perception_config_tests SOURCES perception_config_test.cpp LIBS batchnav_eval)
# The detect stage end to end on the LLM tests' houses (in-process cooccurrence server).
bn_add_test(detect_eval_tests SOURCES detect_eval_test.cpp LIBS batchnav_eval batchnav_gen batchnav_llm)
