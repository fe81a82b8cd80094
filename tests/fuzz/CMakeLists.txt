# libFuzzer targets (Clang only; configure with -DVITREO_FUZZ=ON -DVITREO_SANITIZE=ON and
# CMAKE_CXX_COMPILER=clang++): the scene reader, instrumented for coverage with its libraries.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VITREO_FUZZ needs Clang (libFuzzer): set CMAKE_CXX_COMPILER=clang++")
endif()

foreach(lib vitreo_scene_file vitreo_common vitreo_image_probe)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

add_executable(vitreo_fuzz_scene FuzzScene.cpp)
target_compile_options(vitreo_fuzz_scene PRIVATE -fsanitize=fuzzer)
target_link_options(vitreo_fuzz_scene PRIVATE -fsanitize=fuzzer)
target_compile_definitions(vitreo_fuzz_scene PRIVATE VITREO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
target_link_libraries(vitreo_fuzz_scene PRIVATE vitreo_scene_file vitreo_warnings)

# The regression inputs (every finding is kept in corpus/scene/) and the example scenes, each
# run once; then a brief run from them (tests/fuzz/run_fuzzer.sh; VITREO_FUZZ_SECONDS).
add_test(NAME fuzz_scene_regressions
         COMMAND vitreo_fuzz_scene -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 -runs=0
                 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/scene ${PROJECT_SOURCE_DIR}/scenes)
add_test(NAME fuzz_scene_brief
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:vitreo_fuzz_scene>
                 ${CMAKE_BINARY_DIR}/fuzz-scene ${CMAKE_CURRENT_SOURCE_DIR}/scene.dict
                 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/scene ${PROJECT_SOURCE_DIR}/scenes)
set_tests_properties(fuzz_scene_brief PROPERTIES TIMEOUT 900 DEPENDS fuzz_scene_regressions)
