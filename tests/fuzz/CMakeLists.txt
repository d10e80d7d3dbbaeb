# Fuzz targets: one fuzz_<name>.cpp (LLVMFuzzerTestOneInput) per parser that takes outside bytes.
#   BATCHNAV_FUZZ=ON (clang, tools/fuzz.sh -> build-fuzz/): each links libFuzzer into bin/fuzz_<name>.
#   otherwise: each links replay_main.cpp into bin/fuzz_<name>_replay, and ctest replays its seed corpus
#   (corpus/<name>/) and every crash found so far (regressions/<name>/) in the ordinary build.
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
add_custom_target(fuzz_targets)
foreach(source ${fuzz_sources})
  get_filename_component(target ${source} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name ${target})
  if(BATCHNAV_FUZZ)
    add_executable(${target} ${source})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_targets ${target})
  else()
    set(target ${target}_replay)
    add_executable(${target} ${source} replay_main.cpp)
    add_test(NAME ${target} COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                                              ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(${target} PROPERTIES TIMEOUT 300)
  endif()
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE BN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(${target} PRIVATE batchnav_eval)
endforeach()
