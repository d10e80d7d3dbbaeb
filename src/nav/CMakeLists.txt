# Recast/Detour stay private: no nav header includes them.
bn_add_library(batchnav_nav
  SOURCES navmesh_settings.cpp navmesh.cpp navmesh_cache.cpp agent_dynamics.cpp greedy_follower.cpp
  PUBLIC_LIBS batchnav_core
  PRIVATE_LIBS Recast::Recast Recast::Detour yaml-cpp nlohmann_json::nlohmann_json)
