# The detector model: identity, measured recall vs the configured curve, false-positive / dropout rates,
# Markov persistence, order independence, mask morphology vs brute force, config-row parsers; and the
# perception.* config keys and presets.
bn_add_test(perception_tests SOURCES detector_test.cpp LIBS batchnav_perception)
bn_add_test(perception_config_tests SOURCES perception_config_test.cpp LIBS batchnav_eval)
