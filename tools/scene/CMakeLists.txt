# vitreo_scene_file: the scene file read and checked, with every file it names probed; no
# OpenVDB, GL or OpenCV, so that the fuzzer builds it alone.
add_library(vitreo_scene_file STATIC
  Scene.cpp SceneJson.cpp JsonStructure.cpp OutputPattern.cpp MeshProbe.cpp WideAngleLens.cpp)
target_compile_definitions(vitreo_scene_file PRIVATE
                           VITREO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
target_link_libraries(vitreo_scene_file PUBLIC vitreo_common vitreo_image_probe Eigen3::Eigen
                                        nlohmann_json::nlohmann_json
                                        PRIVATE vitreo_warnings)

# vitreo_scene: a scene file turned into a simulation (core) and a rendering (render).
add_library(vitreo_scene STATIC
  EyeModel.cpp Fundus.cpp InstrumentContact.cpp Iris.cpp VitreousField.cpp Vitrectomy.cpp FrameCache.cpp
  SceneRenderer.cpp
  VolumeFromGrid.cpp SceneInputs.cpp)
vitreo_unity(vitreo_scene)
target_link_libraries(vitreo_scene PUBLIC vitreo_scene_file vitreo_core vitreo_render
                                   vitreo_imaging nlohmann_json::nlohmann_json
                                   PRIVATE TBB::tbb vitreo_warnings)
