# The vitreo program: five libraries, one dependency direction, and the executable.
#   common   errors' exit codes, atomic files, file reading, command-line parsing, progress
#   imaging  image files, error metrics, SSIM, FLIP, the diff report, plots (no OpenVDB)
#   scene    the scene format, eye model, vitreous field, vitrectomy loop, frame cache and the
#            scene renderer: where core and render meet
#   studies  the shadow depth-cue study and the seed paper's 2D demonstration
#   labels   the ground truth of rendered frames and the randomised datasets made of them
#   commands one file per `vitreo` subcommand
# commands -> labels -> studies -> scene -> imaging -> common; scene -> core, render.
add_subdirectory(common)
add_subdirectory(imaging)
add_subdirectory(scene)
add_subdirectory(studies)
add_subdirectory(labels)
add_subdirectory(commands)

configure_file(Version.h.in ${CMAKE_BINARY_DIR}/generated/tools/Version.h @ONLY)
add_executable(vitreo main.cpp)
target_include_directories(vitreo PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(vitreo PRIVATE vitreo_commands TBB::tbb vitreo_warnings)
