bn_add_test(llm_unit_tests
  SOURCES prompts_test.cpp prices_cache_test.cpp cooccurrence_test.cpp
  LIBS batchnav_llm batchnav_core)
# Against the real local server, started in-process on 127.0.0.1 (ephemeral port); hostile_input_test.cpp also
# runs its own httplib servers (one echoing credentials, one sending an endless body).
pkg_check_modules(LLM_TEST_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
bn_add_test(llm_client_tests
  SOURCES client_server_test.cpp hostile_input_test.cpp
  LIBS batchnav_llm batchnav_core CURL::libcurl PkgConfig::LLM_TEST_HTTPLIB nlohmann_json::nlohmann_json)
