# bn_add_library(NAME SOURCES ... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
# Every library includes from the repository root (#include "kernels/edt.h").
function(bn_add_library name)
  cmake_parse_arguments(A "" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(${name} STATIC ${A_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${A_PUBLIC_LIBS} PRIVATE ${A_PRIVATE_LIBS})
endfunction()

# bn_add_test(NAME SOURCES ... LIBS ...): a GoogleTest executable registered with ctest.
# Tests find ../shared through BN_SHARED_DIR and may write scratch files under BN_TEST_TMP.
function(bn_add_test name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_LIBS} GTest::gtest_main GTest::gtest)
  target_compile_definitions(${name} PRIVATE
    BN_SHARED_DIR="${BATCHNAV_SHARED_DIR}"
    BN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    BN_BINARY_DIR="${CMAKE_BINARY_DIR}"
    BN_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp")
  # A private cache folder (navmeshes batchnav builds): tests never read or fill the user's ~/.cache.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 600 ENVIRONMENT "XDG_CACHE_HOME=${CMAKE_BINARY_DIR}/test_cache")
endfunction()
