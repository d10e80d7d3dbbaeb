# Pure numeric kernels: std + Eigen only, no I/O, no threads.
file(GLOB kernel_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(kernel_sources)
  bn_add_library(batchnav_kernels SOURCES ${kernel_sources} PUBLIC_LIBS Eigen3::Eigen)
  # FP operations never trap here, which lets GCC vectorise floor/convert loops (the voxel keys of every frame).
  # Values are IEEE-identical; only floating-point exception flags could differ.
  target_compile_options(batchnav_kernels PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-trapping-math>)
else()
  add_library(batchnav_kernels INTERFACE)
  target_include_directories(batchnav_kernels INTERFACE ${CMAKE_SOURCE_DIR})
  target_link_libraries(batchnav_kernels INTERFACE Eigen3::Eigen)
endif()
