# vitreo_render: the off-screen GLSL ray-caster (OSMesa or EGL). Knows nothing of ChainMail
# and needs no grid library: it takes dense VolumeData.
set(VITREO_RENDER_SOURCES
    Camera.cpp
    GlContext.cpp
    Interreflection.cpp
    Light.cpp
    Mesh.cpp
    Renderer.cpp
    Volume.cpp
    impl/DensityRecords.cpp
    impl/FrameTargets.cpp
    impl/GlObjects.cpp
    impl/GpuLights.cpp
    impl/GpuMeshCache.cpp
    impl/GpuVolume.cpp
    impl/LabelPass.cpp
    impl/LightVolumePass.cpp
    impl/LightingInputs.cpp
    impl/MaterialTextures.cpp
    impl/MeshPass.cpp
    impl/Readback.cpp
    impl/ShaderProgram.cpp
    impl/ShaderPrograms.cpp
    impl/ShadowPass.cpp
    impl/VolumePass.cpp)

# shaders/*.{glsl,vert,frag,comp} -> a generated .cpp with the sources as string literals.
file(GLOB VITREO_SHADER_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl
     ${PROJECT_SOURCE_DIR}/shaders/*.vert ${PROJECT_SOURCE_DIR}/shaders/*.frag
     ${PROJECT_SOURCE_DIR}/shaders/*.comp)
set(VITREO_EMBEDDED_SHADERS ${CMAKE_BINARY_DIR}/generated/render/EmbeddedShaders.cpp)
add_custom_command(
  OUTPUT ${VITREO_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${PROJECT_SOURCE_DIR}/shaders
          -DOUT=${VITREO_EMBEDDED_SHADERS} -P ${CMAKE_CURRENT_SOURCE_DIR}/EmbedShaders.cmake
  DEPENDS ${VITREO_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/EmbedShaders.cmake
  COMMENT "Embedding shaders/ into the renderer")

add_library(vitreo_render STATIC ${VITREO_RENDER_SOURCES} ${VITREO_EMBEDDED_SHADERS})
vitreo_unity(vitreo_render)
target_include_directories(vitreo_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vitreo_render PUBLIC vitreo_error Eigen3::Eigen opencv_core opencv_imgproc
                                    PRIVATE PkgConfig::OSMesa OpenGL::EGL OpenGL::OpenGL
                                            assimp::assimp vitreo_warnings)
