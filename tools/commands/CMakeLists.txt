# vitreo_commands: one file per `vitreo` subcommand; the registry in Commands.cpp.
add_library(vitreo_commands STATIC
  Commands.cpp FrameRange.cpp RenderCommand.cpp SimulateCommand.cpp RenderVdbCommand.cpp DiffCommand.cpp Deform2dCommand.cpp
  ShadowStudyCommand.cpp DatasetCommand.cpp WorkerProcesses.cpp FarmCommand.cpp MakeMeshesCommand.cpp)
vitreo_unity(vitreo_commands)
target_link_libraries(vitreo_commands PUBLIC vitreo_labels vitreo_studies vitreo_scene vitreo_imaging vitreo_common
                                      PRIVATE assimp::assimp TBB::tbb vitreo_warnings)
