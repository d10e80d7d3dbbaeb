# Kernel tests: brute-force references, hand-made fixtures, and OpenCV as the reference for the seed's
# cv2.findContours/drawContours/dilate frontier rule.
file(GLOB kernel_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
bn_add_test(kernels_tests SOURCES ${kernel_test_sources} LIBS batchnav_kernels ${OpenCV_LIBS})
# [[nodiscard]] KernelStatus: the snippet compiles as written and fails once it drops a status (the compiler's
# message names the ignored return value).
set(bn_dropped_status_cmd ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -Werror=unused-result -I${CMAKE_SOURCE_DIR}
    ${CMAKE_CURRENT_SOURCE_DIR}/compile/dropped_status.cpp)
add_test(NAME kernel_status_checked_calls_compile COMMAND ${bn_dropped_status_cmd})
add_test(NAME kernel_status_is_nodiscard COMMAND ${bn_dropped_status_cmd} -DBN_DROP_STATUS)
set_tests_properties(kernel_status_is_nodiscard PROPERTIES PASS_REGULAR_EXPRESSION "ignoring return(ed)? value")
