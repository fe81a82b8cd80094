# The vitreo program: the application library (commands, scene glue joining core and render)
# and the executable. tools -> render, core; never the other way.
configure_file(Version.h.in ${CMAKE_BINARY_DIR}/generated/tools/Version.h @ONLY)

file(GLOB VITREO_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM VITREO_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)

add_library(vitreo_app STATIC ${VITREO_APP_SOURCES})
vitreo_unity(vitreo_app)
target_include_directories(vitreo_app PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(vitreo_app PRIVATE VITREO_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
target_link_libraries(vitreo_app PUBLIC vitreo_core vitreo_render nlohmann_json::nlohmann_json
                                        ${OpenCV_LIBS} TBB::tbb PRIVATE assimp::assimp vitreo_warnings)

add_executable(vitreo main.cpp)
target_link_libraries(vitreo PRIVATE vitreo_app vitreo_warnings)
