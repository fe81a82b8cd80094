vitreo_add_test_suite(vitreo_tests_core
  ChainMailTest.cpp
  CuttingTest.cpp
  GridTest.cpp
  LatticeTest.cpp
  MaterialTest.cpp
  RadixQueueTest.cpp
  RelaxationTest.cpp
  TearingTest.cpp
  UsageTest.cpp)
target_link_libraries(vitreo_tests_core PRIVATE vitreo_core)

# The solver's benchmarks, and whole frames of the default scene's loop (tools/scene), the
# figure users wait for.
vitreo_add_benchmark(vitreo_bench_core ${CMAKE_CURRENT_SOURCE_DIR}/bench_core.cpp
                     ${CMAKE_CURRENT_SOURCE_DIR}/bench_sim_frame.cpp)
if(TARGET vitreo_bench_core)
  target_link_libraries(vitreo_bench_core PRIVATE vitreo_core vitreo_scene)
endif()
