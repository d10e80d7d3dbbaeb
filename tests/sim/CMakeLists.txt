bn_add_test(sim_tests SOURCES metrics_test.cpp LIBS batchnav_sim)
# The step's stage list on a generated house (ScenePool and the test datasets come from batchnav_eval).
bn_add_test(sim_step_tests SOURCES step_test.cpp LIBS batchnav_eval batchnav_sim)
