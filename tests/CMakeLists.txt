# GoogleTest suites, one per library, registered with CTest; Google Benchmark executables.
include(GoogleTest)

# A gtest main that points Mesa's shader cache (and other caches) into the build folder, so
# tests never write into the home folder.
add_library(vitreo_test_main STATIC TestMain.cpp)
target_compile_definitions(vitreo_test_main PRIVATE VITREO_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache")
target_link_libraries(vitreo_test_main PUBLIC GTest::gtest PRIVATE vitreo_warnings)

# vitreo_add_test_suite(NAME SOURCES... [LABELS L...]): a test executable in build/bin, each test
# a CTest test.
function(vitreo_add_test_suite name)
  cmake_parse_arguments(ARG "" "" "LABELS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  # OpenCV's own codecs and video reader: the tests' decoders, independent of the program's.
  target_link_libraries(${name} PRIVATE vitreo_test_main vitreo_warnings opencv_imgcodecs opencv_videoio)
  target_compile_definitions(${name} PRIVATE
    VITREO_SOURCE_DIR="${PROJECT_SOURCE_DIR}" VITREO_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set(labels "")
  if(ARG_LABELS)
    set(labels LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "MESA_SHADER_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache/mesa"
                                  ${labels})
endfunction()

# vitreo_add_benchmark(NAME SOURCES...): a Google Benchmark executable in build/bin.
function(vitreo_add_benchmark name)
  if(VITREO_BENCHMARKS)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE benchmark::benchmark vitreo_warnings)
  endif()
endfunction()

foreach(dir core render tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The Slurm farm test: a real one-node cluster (installs slurm-wlm and munge when missing).
add_test(NAME farm_slurm
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/farm/farm_test.sh $<TARGET_FILE:vitreo>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-output/farm)
set_tests_properties(farm_slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS slow
                     RUN_SERIAL TRUE)
