# vitreo_render: the off-screen GLSL ray-caster (OSMesa or EGL). Knows nothing of ChainMail.
file(GLOB VITREO_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vitreo_render STATIC ${VITREO_RENDER_SOURCES})
target_include_directories(vitreo_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vitreo_render PUBLIC OpenVDB::openvdb Eigen3::Eigen ${OpenCV_LIBS}
                                    PRIVATE PkgConfig::OSMesa OpenGL::EGL OpenGL::OpenGL
                                            assimp::assimp vitreo_warnings)
