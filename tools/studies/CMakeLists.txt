# vitreo_studies: the shadow depth-cue study and the seed paper's 2D demonstration (deform2d).
# Models only: no command-line parsing (tools/common/Cli.h is for tools/commands).
add_library(vitreo_studies STATIC
  StudyParams.cpp NeedleGauge.cpp StudySetup.cpp Sweep.cpp PixelProjector.cpp
  ShadowPredictor.cpp ShadowMeasurement.cpp StudyRow.cpp StudyChecks.cpp
  impl/Polygon.cpp impl/ShadowEdge.cpp impl/PixelRegions.cpp
  MaterialLut.cpp DemoImage.cpp Deform2d.cpp ImageWarp.cpp)
vitreo_unity(vitreo_studies)
target_link_libraries(vitreo_studies PUBLIC vitreo_scene PRIVATE vitreo_warnings)
