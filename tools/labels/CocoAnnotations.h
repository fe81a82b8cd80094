// A dataset's labels in the COCO format (Lin et al., "Microsoft COCO: Common Objects in
// Context", ECCV 2014; the format as cocodataset.org documents it and pycocotools reads it):
// one image per frame, one annotation per instrument seen, with its box, its mask as
// compressed RLE and its tip and its shadow's tip as keypoints.
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vitreo {

/// A binary mask (CV_8UC1, nonzero = in) as COCO's run-length encoding: runs down the columns
/// (column-major), starting with a run of zeros, in the compressed text form of pycocotools
/// (each run less the one two before, 5 bits a character from '0' with a continuation bit).
std::string cocoRle(const cv::Mat& binary);

/// One frame for annotations.json: its image file and labels (frame_NNNN.json's contents) and
/// its mask (CV_16UC1, as frame_NNNN_mask.png).
struct CocoFrame {
    int imageId = 0;
    std::string imageFile;
    nlohmann::json labels;
    cv::Mat mask;
};

/// annotations.json: "info", "images", "annotations" (instrument instances: id, image_id,
/// category_id = the instrument's mask id, bbox [x, y, w, h], area, segmentation {size,
/// counts}, iscrowd 0, keypoints [tip u, v, vis, shadow tip u, v, vis] with vis 2 seen, 1 in
/// the image but hidden, 0 not labelled; num_keypoints) and "categories" (one per instrument).
nlohmann::json cocoAnnotations(const std::vector<CocoFrame>& frames, const nlohmann::json& info);

}  // namespace vitreo
