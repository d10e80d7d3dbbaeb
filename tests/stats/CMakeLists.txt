bn_add_test(stats_tests SOURCES stats_test.cpp LIBS batchnav_eval)
