cmake_minimum_required(VERSION 3.20)
project(batchnav VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BATCHNAV_NATIVE "Build for this machine's instruction set (-march=native) so kernels vectorise" ON)
option(BATCHNAV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(BATCHNAV_BUILD_BENCH "Build the Google Benchmark drivers" ON)
option(BATCHNAV_BUILD_PYTHON "Build the pybind11 module" ON)

# Sanitizers and fuzzing (tools/fuzz.sh and tools/test.sh --sanitize configure build-fuzz/ with clang):
# BATCHNAV_SANITIZE=address,undefined instruments everything (any finding aborts); BATCHNAV_FUZZ also adds
# libFuzzer's coverage to every library and builds the tests/fuzz targets against libFuzzer.
set(BATCHNAV_SANITIZE "" CACHE STRING "sanitizers to build with, e.g. address,undefined (empty: none)")
option(BATCHNAV_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)

set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(BATCHNAV_NATIVE)
  add_compile_options(-march=native)
endif()
if(BATCHNAV_SANITIZE)
  # -O1 keeps the stack traces exact and compiles faster; asserts stay on.
  set(CMAKE_CXX_FLAGS_RELEASE "-O1 -g")
  add_compile_options(-fsanitize=${BATCHNAV_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${BATCHNAV_SANITIZE})
endif()
if(BATCHNAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "BATCHNAV_FUZZ needs clang (tools/fuzz.sh uses clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# A dropped [[nodiscard]] result (every kernel's KernelStatus) is a build error, not a warning.
add_compile_options($<$<CXX_COMPILER_ID:GNU,Clang>:-Werror=unused-result>)
option(BATCHNAV_KERNEL_CHECKS "Abort on a failing kernel status in the step stages (BN_KERNEL_CHECK) in every build type, not only Debug" OFF)
if(BATCHNAV_KERNEL_CHECKS)
  add_compile_definitions(BN_KERNEL_CHECKS)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)

# Third-party packages, all from Debian bookworm (see tools/packages.txt).
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(CURL REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Recast REQUIRED)

# The git revision is written into run.json, summary.json and the other result files. It is stamped at every
# build, not when the build was configured, so a binary rebuilt after a commit or with local edits says which
# (`<rev>-dirty`). The file exists from configure on, so batchnav_core can list it as a source.
set(BATCHNAV_GIT_REV_CPP ${CMAKE_BINARY_DIR}/generated/git_revision.cpp)
set(bn_git_revision_cmd ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${BATCHNAV_GIT_REV_CPP}
    -P ${CMAKE_SOURCE_DIR}/cmake/git_revision.cmake)
execute_process(COMMAND ${bn_git_revision_cmd})
add_custom_target(batchnav_git_revision COMMAND ${bn_git_revision_cmd} BYPRODUCTS ${BATCHNAV_GIT_REV_CPP} VERBATIM)

# The shared test assets live beside the checkout (../shared), in CI as on a developer machine; a checkout
# elsewhere (a git worktree) points at them with -DBATCHNAV_SHARED_DIR=/path/to/shared.
set(BATCHNAV_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared CACHE PATH "the shared test assets (data/third_party, ...)")
get_filename_component(BATCHNAV_SHARED_DIR ${BATCHNAV_SHARED_DIR} ABSOLUTE)

include(BatchnavHelpers)

add_subdirectory(kernels)
add_subdirectory(src)
if(BATCHNAV_BUILD_PYTHON AND EXISTS ${CMAKE_SOURCE_DIR}/bindings/CMakeLists.txt)
  add_subdirectory(bindings)
endif()
if(BATCHNAV_BUILD_BENCH AND EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(BATCHNAV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
