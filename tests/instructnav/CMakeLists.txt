# InstructNav-GT: its value-map kernels against brute force, the panorama, and the policy end to end.
bn_add_test(instructnav_kernel_tests SOURCES view_maps_test.cpp LIBS batchnav_kernels)
