bn_add_test(sim_tests SOURCES metrics_test.cpp LIBS batchnav_sim)
