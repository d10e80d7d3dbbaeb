bn_add_library(batchnav_core
  SOURCES status.cpp rng.cpp parallel.cpp log.cpp
  PUBLIC_LIBS Threads::Threads
  PRIVATE_LIBS TBB::tbb)
target_compile_definitions(batchnav_core PRIVATE BATCHNAV_GIT_REV="${BATCHNAV_GIT_REV}")
