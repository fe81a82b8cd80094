# vitreo_imaging: image files, comparison metrics (SSIM, FLIP), the diff report, plots.
# OpenCV (matrices and image processing), libpng, libjpeg, OpenEXR and nlohmann-json; no
# OpenVDB, no GL.

# assets/ -> a generated .cpp with the report's page, style sheet and script as string literals.
set(VITREO_REPORT_ASSETS report.html report.css report.js)
list(TRANSFORM VITREO_REPORT_ASSETS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/assets/
     OUTPUT_VARIABLE VITREO_REPORT_ASSET_FILES)
set(VITREO_EMBEDDED_REPORT_ASSETS ${CMAKE_BINARY_DIR}/generated/tools/imaging/ReportAssets.cpp)
string(REPLACE ";" "|" VITREO_REPORT_ASSET_NAMES "${VITREO_REPORT_ASSETS}")
add_custom_command(
  OUTPUT ${VITREO_EMBEDDED_REPORT_ASSETS}
  COMMAND ${CMAKE_COMMAND} -DASSET_DIR=${CMAKE_CURRENT_SOURCE_DIR}/assets
          "-DASSETS=${VITREO_REPORT_ASSET_NAMES}" -DOUT=${VITREO_EMBEDDED_REPORT_ASSETS}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/EmbedAssets.cmake
  DEPENDS ${VITREO_REPORT_ASSET_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/EmbedAssets.cmake
  COMMENT "Embedding tools/imaging/assets/ into the diff report"
  VERBATIM)

# vitreo_image_probe: image headers and PNG integrity, standard library only.
add_library(vitreo_image_probe STATIC ImageProbe.cpp)
target_link_libraries(vitreo_image_probe PUBLIC vitreo_common PRIVATE vitreo_warnings)

add_library(vitreo_imaging STATIC
  Srgb.cpp StereoLayout.cpp codecs/PngCodec.cpp codecs/JpegCodec.cpp codecs/ExrCodec.cpp ImageFile.cpp VideoFile.cpp NormalisedImage.cpp impl/Filtering.cpp Ssim.cpp Flip.cpp
  ErrorMetrics.cpp Verdict.cpp ImageDiff.cpp impl/ReportAssets.cpp DiffReport.cpp Plot.cpp
  ${VITREO_EMBEDDED_REPORT_ASSETS})
vitreo_unity(vitreo_imaging)
target_link_libraries(vitreo_imaging PUBLIC vitreo_common vitreo_image_probe opencv_core opencv_imgproc
                                     PRIVATE nlohmann_json::nlohmann_json TBB::tbb vitreo_warnings ${CMAKE_DL_LIBS}
                                             PNG::PNG JPEG::JPEG OpenEXR::OpenEXR)

# libvitreo_video.so: OpenCV's video I/O (FFmpeg and its libraries), loaded by VideoFile.cpp
# only when a video is written (impl/VideoEncoder.h says why).
add_library(vitreo_video MODULE impl/VideoEncoderModule.cpp)
target_link_libraries(vitreo_video PRIVATE opencv_videoio opencv_core vitreo_warnings)
set_target_properties(vitreo_video PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden)
target_include_directories(vitreo_video PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(vitreo_imaging vitreo_video)
