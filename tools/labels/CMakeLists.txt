# vitreo_labels: the ground truth of rendered frames (render --labels) and the seeded
# randomised datasets made of them (vitreo dataset).
add_library(vitreo_labels STATIC FrameLabels.cpp Distribution.cpp DatasetParams.cpp CocoAnnotations.cpp)
vitreo_unity(vitreo_labels)
target_link_libraries(vitreo_labels PUBLIC vitreo_studies PRIVATE vitreo_warnings)
