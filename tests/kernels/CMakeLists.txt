# Kernel tests: brute-force references, hand-made fixtures, and OpenCV as the reference for the seed's
# cv2.findContours/drawContours/dilate frontier rule.
file(GLOB kernel_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
bn_add_test(kernels_tests SOURCES ${kernel_test_sources} LIBS batchnav_kernels ${OpenCV_LIBS})
