# src/gen: `gen-houses` datasets (bytes depend on the seed only) and the episode rules, checked on the files.
bn_add_test(gen_tests SOURCES house_dataset_test.cpp LIBS batchnav_gen)
