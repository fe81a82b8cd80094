# One suite per tools/ library, each linking only that library (and what it links). Tests that
# run the `vitreo` program use tests/tools/RunVitreo.h and depend on the executable.
function(vitreo_tools_suite name lib)
  vitreo_add_test_suite(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${lib})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_dependencies(${name} vitreo)
  target_compile_definitions(${name} PRIVATE VITREO_EXE="$<TARGET_FILE:vitreo>")
endfunction()

vitreo_tools_suite(vitreo_tests_common vitreo_common common/CliTest.cpp common/MemoryBudgetTest.cpp
                   common/StderrCaptureTest.cpp)
vitreo_tools_suite(vitreo_tests_imaging vitreo_imaging imaging/DiffTest.cpp imaging/DiffIdiffTest.cpp
                   imaging/ImageProbeTest.cpp
                   imaging/DiffHtmlTest.cpp imaging/ImageFileTest.cpp imaging/CodecsTest.cpp)
vitreo_tools_suite(vitreo_tests_scene vitreo_scene scene/SceneTest.cpp scene/OutputPatternTest.cpp
                   scene/VdbInputTest.cpp scene/HostileSceneTest.cpp scene/FundusTest.cpp)
vitreo_tools_suite(vitreo_tests_studies vitreo_studies studies/ShadowStudyTest.cpp
                   studies/Deform2dTest.cpp)
vitreo_tools_suite(vitreo_tests_labels vitreo_labels labels/FrameLabelsTest.cpp)
target_link_libraries(vitreo_tests_labels PRIVATE OpenEXR::OpenEXR)
# Datasets of 100 frames rendered twice and once more resumed (label slow).
vitreo_tools_suite(vitreo_tests_dataset vitreo_common labels/DatasetTest.cpp LABELS slow)
target_link_libraries(vitreo_tests_dataset PRIVATE nlohmann_json::nlohmann_json)
vitreo_tools_suite(vitreo_tests_commands vitreo_commands commands/RenderCommandTest.cpp
                   commands/HostileInputTest.cpp
                   commands/GoldenTest.cpp)
# Simulation caches read back through OpenVDB by code of the test's own (ExportedLinks.h):
# whole example scenes, labelled `slow` (the sanitizer build skips them).
vitreo_tools_suite(vitreo_tests_simulation vitreo_scene simulation/ExportedLinks.cpp
                   simulation/ExportedLinksTest.cpp LABELS slow)
# The shadow cue on 30 seeded random configurations, rendered (label slow).
vitreo_tools_suite(vitreo_tests_cue vitreo_studies studies/ShadowCueRandomTest.cpp LABELS slow)
# The default scene's frames rendered and measured as the shadow study measures (label slow).
vitreo_tools_suite(vitreo_tests_picture vitreo_studies studies/DefaultScenePictureTest.cpp
                   LABELS slow)
# Comparisons with reference implementations installed from PyPI (tests/reference/): labelled
# `reference`, since their first run needs the network.
vitreo_tools_suite(vitreo_tests_reference vitreo_imaging imaging/FlipReferenceTest.cpp
                   reference/MitsubaReferenceTest.cpp labels/CocoReferenceTest.cpp
                   LABELS reference)
target_link_libraries(vitreo_tests_reference PRIVATE nlohmann_json::nlohmann_json vitreo_render
                                                     OpenVDB::openvdb)
vitreo_unity(vitreo_tests_commands)
vitreo_unity(vitreo_tests_imaging)
vitreo_unity(vitreo_tests_studies)
