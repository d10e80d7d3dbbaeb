bn_add_test(sim_tests SOURCES metrics_test.cpp kernel_check_test.cpp LIBS batchnav_sim)
# The step and the slot scheduler on a generated house (ScenePool from batchnav_eval, the dataset from batchnav_gen).
bn_add_test(sim_step_tests SOURCES step_test.cpp LIBS batchnav_eval batchnav_gen batchnav_sim)
bn_add_test(sim_scheduler_tests SOURCES slot_scheduler_test.cpp LIBS batchnav_eval batchnav_gen batchnav_sim)
