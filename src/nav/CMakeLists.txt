# Recast/Detour stay private: no public nav header includes them (navmesh_impl.h is for the navmesh_*.cpp only).
bn_add_library(batchnav_nav
  SOURCES navmesh_settings.cpp navmesh.cpp navmesh_build.cpp navmesh_io.cpp navmesh_query.cpp navmesh_cache.cpp
          agent_dynamics.cpp greedy_follower.cpp
  PUBLIC_LIBS batchnav_core
  PRIVATE_LIBS Recast::Recast Recast::Detour yaml-cpp nlohmann_json::nlohmann_json)
