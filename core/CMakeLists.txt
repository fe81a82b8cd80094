# vitreo_error: the error family (core/Error.h), header-only; every layer links it.
add_library(vitreo_error INTERFACE)
target_include_directories(vitreo_error INTERFACE ${PROJECT_SOURCE_DIR})

# vitreo_core: Enhanced ChainMail (and Gibson's ChainMail) on sparse OpenVDB grids. No GL.
add_library(vitreo_core STATIC
  AxisSolve.cpp
  ChainMailSolver.cpp
  Cutting.cpp
  DensityExport.cpp
  GridExport.cpp
  GridImport.cpp
  Lattice.cpp
  LinkCheck.cpp
  Material.cpp
  Relaxation.cpp
  SolveGrid.cpp
  SplitCut.cpp
  SplitSolve.cpp
  Tearing.cpp
  VdbGridsFloatBool.cpp
  VdbGridsVec3fInt32.cpp)
target_include_directories(vitreo_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vitreo_core PUBLIC vitreo_error OpenVDB::openvdb Eigen3::Eigen TBB::tbb
                                  PRIVATE vitreo_warnings)
# The solver's kernels have an x86-64-v3 clone (core/KernelTarget.h): without fused
# multiply-adds both clones give the same bytes (ChainMail test SameBytesFromEveryKernelBuild).
# Set on the whole target, so that every unit holding a kernel, or inlining one from
# core/impl/, has it.
target_compile_options(vitreo_core PRIVATE -ffp-contract=off)
# The explicit OpenVDB instantiations (core/VdbGrids.h) are OpenVDB's own code and the slowest
# units of the sanitizer build: compiled at -O0 there (still instrumented).
if(VITREO_SANITIZE)
  set_source_files_properties(VdbGridsFloatBool.cpp VdbGridsVec3fInt32.cpp PROPERTIES COMPILE_OPTIONS -O0)
endif()
