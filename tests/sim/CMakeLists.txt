bn_add_test(sim_tests SOURCES metrics_test.cpp LIBS batchnav_sim)
# The step's stage list on a generated house (ScenePool from batchnav_eval, the test datasets from batchnav_gen).
bn_add_test(sim_step_tests SOURCES step_test.cpp LIBS batchnav_gen batchnav_eval batchnav_sim)
bn_add_test(sim_scheduler_tests SOURCES slot_scheduler_test.cpp LIBS batchnav_gen batchnav_eval batchnav_sim)
