# vitreo_common: what every command needs and no model does: atomic files, file reading,
# command-line parsing, progress, shell quoting, hashing, timing. Standard library only.
add_library(vitreo_common STATIC AtomicFile.cpp Cli.cpp Progress.cpp MemoryBudget.cpp ReadFile.cpp StderrCapture.cpp)
target_include_directories(vitreo_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vitreo_common PUBLIC vitreo_error PRIVATE vitreo_warnings)
