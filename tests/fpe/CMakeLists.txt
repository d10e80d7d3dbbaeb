# FPE policy tests: end to end on generated houses (evaluator), determinism, and the state machine.
file(GLOB fpe_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
bn_add_test(fpe_tests SOURCES ${fpe_test_sources} LIBS batchnav_eval batchnav_gen batchnav_sim)
