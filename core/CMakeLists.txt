# vitreo_core: Enhanced ChainMail (and Gibson's ChainMail) on sparse OpenVDB grids. No GL.
file(GLOB VITREO_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vitreo_core STATIC ${VITREO_CORE_SOURCES})
target_include_directories(vitreo_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vitreo_core PUBLIC OpenVDB::openvdb Eigen3::Eigen TBB::tbb
                                  PRIVATE vitreo_warnings)
# The solver's kernels have an x86-64-v3 clone (core/KernelTarget.h): no fused multiply-adds,
# so both clones give the same bytes.
set_source_files_properties(ChainMail.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# The explicit OpenVDB instantiations (core/VdbGrids.h) are OpenVDB's own code and the slowest
# units of the sanitizer build: 187 s each at its -O1, 119 s at -O0 (still instrumented).
if(VITREO_SANITIZE)
  set_source_files_properties(VdbGridsFloatBool.cpp VdbGridsVec3fInt32.cpp PROPERTIES COMPILE_OPTIONS -O0)
endif()
