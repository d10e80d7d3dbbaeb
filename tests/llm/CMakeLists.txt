bn_add_test(llm_unit_tests
  SOURCES prompts_test.cpp prices_cache_test.cpp cooccurrence_test.cpp
  LIBS batchnav_llm batchnav_core)
# Against the real local server, started in-process on 127.0.0.1 (ephemeral port).
bn_add_test(llm_client_tests
  SOURCES client_server_test.cpp hostile_input_test.cpp
  LIBS batchnav_llm batchnav_core CURL::libcurl)
