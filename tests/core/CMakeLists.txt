bn_add_test(core_tests SOURCES rng_test.cpp status_test.cpp parallel_test.cpp config_keys_test.cpp git_revision_test.cpp
            LIBS batchnav_core)
