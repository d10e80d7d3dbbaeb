# InstructNav-GT: its value-map kernels against brute force, the panorama, and the policy end to end.
bn_add_test(instructnav_kernel_tests SOURCES view_maps_test.cpp LIBS batchnav_kernels)
bn_add_test(instructnav_panorama_tests SOURCES panorama_test.cpp LIBS batchnav_sim ${OpenCV_LIBS})
target_include_directories(instructnav_panorama_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
bn_add_test(instructnav_memory_tests SOURCES memory_test.cpp LIBS batchnav_sim)
