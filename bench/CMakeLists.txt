# Google Benchmark micro-benchmarks, one executable per module: build/bin/<name>.
# bn_add_bench(NAME SOURCES ... LIBS ...) links only the libraries a benchmark needs, so a module that does
# not build yet never blocks another module's benchmarks.
function(bn_add_bench name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_LIBS} benchmark::benchmark benchmark::benchmark_main)
endfunction()

bn_add_bench(render_bench SOURCES render_bench.cpp LIBS batchnav_render)
if(TARGET batchnav_sim)
  bn_add_bench(map_bench SOURCES map_bench.cpp LIBS batchnav_sim batchnav_gen batchnav_render batchnav_scene)
endif()
bn_add_bench(perception_bench SOURCES perception_bench.cpp LIBS batchnav_render batchnav_perception)
