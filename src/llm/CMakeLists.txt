# batchnav_llm: OpenAI-compatible client (libcurl multi), price table, SQLite response cache,
# the paper's prompts and parsers, and the local test server (cpp-httplib) with its backend.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

bn_add_library(batchnav_llm
  SOURCES chat.cpp sha256.cpp prices.cpp cache.cpp prompts.cpp cooccurrence.cpp client.cpp server.cpp
  PUBLIC_LIBS batchnav_core
  PRIVATE_LIBS CURL::libcurl SQLite::SQLite3 nlohmann_json::nlohmann_json yaml-cpp PkgConfig::HTTPLIB Threads::Threads)
