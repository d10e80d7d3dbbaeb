bn_add_library(batchnav_core
  SOURCES status.cpp rng.cpp parallel.cpp log.cpp repo_paths.cpp content_hash.cpp json_depth.cpp cpu_clock.cpp python_float.cpp config_keys.cpp
          ${BATCHNAV_GIT_REV_CPP}
  PUBLIC_LIBS Threads::Threads
  PRIVATE_LIBS TBB::tbb)
add_dependencies(batchnav_core batchnav_git_revision)
target_compile_definitions(batchnav_core PRIVATE BATCHNAV_VERSION="${PROJECT_VERSION}")
target_compile_definitions(batchnav_core PRIVATE BN_REPO_DIR="${CMAKE_SOURCE_DIR}")
