bn_add_test(data_tests SOURCES episode_test.cpp json_writer_test.cpp gzip_test.cpp hostile_input_test.cpp LIBS batchnav_data nlohmann_json::nlohmann_json Eigen3::Eigen)
