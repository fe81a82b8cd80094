vitreo_add_test_suite(vitreo_tests_core
  ChainMailTest.cpp
  CuttingTest.cpp
  GridTest.cpp
  LatticeTest.cpp
  MaterialTest.cpp
  RadixQueueTest.cpp
  RelaxationTest.cpp
  UsageTest.cpp)
target_link_libraries(vitreo_tests_core PRIVATE vitreo_core)

vitreo_add_benchmark(vitreo_bench_core ${CMAKE_CURRENT_SOURCE_DIR}/bench_core.cpp)
if(TARGET vitreo_bench_core)
  target_link_libraries(vitreo_bench_core PRIVATE vitreo_core)
endif()
