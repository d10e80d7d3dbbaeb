# InstructNav-GT: its value-map kernels against brute force, the panorama, and the policy end to end.
bn_add_test(instructnav_kernel_tests SOURCES view_maps_test.cpp LIBS batchnav_kernels)
bn_add_test(instructnav_panorama_tests SOURCES panorama_test.cpp LIBS batchnav_sim ${OpenCV_LIBS})
target_include_directories(instructnav_panorama_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
bn_add_test(instructnav_memory_tests SOURCES memory_test.cpp LIBS batchnav_sim)
find_package(PkgConfig REQUIRED)
pkg_check_modules(INAV_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
bn_add_test(instructnav_eval_tests SOURCES instructnav_eval_test.cpp
  LIBS batchnav_eval batchnav_gen batchnav_sim batchnav_llm PkgConfig::INAV_HTTPLIB nlohmann_json::nlohmann_json Threads::Threads ${OpenCV_LIBS})
target_include_directories(instructnav_eval_tests PRIVATE ${OpenCV_INCLUDE_DIRS})
bn_add_test(instructnav_config_tests SOURCES instructnav_config_test.cpp LIBS batchnav_eval)
