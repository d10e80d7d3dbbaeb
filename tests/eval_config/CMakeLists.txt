bn_add_test(eval_config_tests SOURCES config_test.cpp hostile_config_test.cpp validate_test.cpp LIBS batchnav_eval nlohmann_json::nlohmann_json)
