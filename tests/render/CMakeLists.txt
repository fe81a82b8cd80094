file(GLOB VITREO_RENDER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*Test.cpp)
vitreo_add_test_suite(vitreo_tests_render ${VITREO_RENDER_TEST_SOURCES})
target_link_libraries(vitreo_tests_render PRIVATE vitreo_render)

vitreo_add_benchmark(vitreo_bench_render ${CMAKE_CURRENT_SOURCE_DIR}/RenderBenchmark.cpp)
if(TARGET vitreo_bench_render)
  target_link_libraries(vitreo_bench_render PRIVATE vitreo_render)
endif()
