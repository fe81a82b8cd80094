# vitreo_scene: a scene file turned into a simulation (core) and a rendering (render).
add_library(vitreo_scene STATIC
  Scene.cpp SceneJson.cpp EyeModel.cpp VitreousField.cpp Vitrectomy.cpp FrameCache.cpp
  SceneRenderer.cpp VolumeFromGrid.cpp OutputPattern.cpp JsonStructure.cpp)
vitreo_unity(vitreo_scene)
target_compile_definitions(vitreo_scene PRIVATE VITREO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
target_link_libraries(vitreo_scene PUBLIC vitreo_core vitreo_render vitreo_imaging
                                   nlohmann_json::nlohmann_json
                                   PRIVATE TBB::tbb vitreo_warnings)
