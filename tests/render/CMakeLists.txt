vitreo_add_test_suite(vitreo_tests_render
  BadInputTest.cpp BeerLambertTest.cpp DensityRecordsTest.cpp DeterminismTest.cpp EmptySpaceTest.cpp
  GelHighlightTest.cpp
  MeshCacheTest.cpp
  RadiometryTest.cpp
  ShadowPenumbraTest.cpp SmokeTest.cpp SpotShadowTest.cpp)
vitreo_unity(vitreo_tests_render)
target_link_libraries(vitreo_tests_render PRIVATE vitreo_render)

vitreo_add_benchmark(vitreo_bench_render ${CMAKE_CURRENT_SOURCE_DIR}/RenderBenchmark.cpp)
if(TARGET vitreo_bench_render)
  target_link_libraries(vitreo_bench_render PRIVATE vitreo_render)
endif()

# The .vdb inputs of tools/compare_vdb_render.sh (a fog sphere of N^3 voxels): a benchmark's
# tool, built with the benchmarks (no test runs it, and it is one of the slowest units to compile).
if(VITREO_BENCHMARKS)
  add_executable(vitreo_make_sphere_vdb MakeSphereVdb.cpp)
  target_link_libraries(vitreo_make_sphere_vdb PRIVATE OpenVDB::openvdb vitreo_warnings)
endif()
