// Run-length encoding and the COCO document.
#include "tools/labels/CocoAnnotations.h"

#include "tools/scene/EyeModel.h"

#include <algorithm>
#include <cstdint>
#include <map>

namespace vitreo {

namespace {

std::vector<long> columnRuns(const cv::Mat& binary) {
    std::vector<long> runs;
    std::uint8_t current = 0;
    long length = 0;
    for (int x = 0; x < binary.cols; ++x)
        for (int y = 0; y < binary.rows; ++y) {
            const std::uint8_t v = binary.at<std::uint8_t>(y, x) ? 1 : 0;
            if (v != current) {
                runs.push_back(length);
                current = v;
                length = 0;
            }
            ++length;
        }
    runs.push_back(length);
    return runs;
}

// A keypoint: its pixel, 2 when seen, 1 when in the image but hidden, 0 (and 0, 0) when not in
// the image or not defined (an instrument without a shadow).
void addKeypoint(nlohmann::json& keypoints, int& labelled, const nlohmann::json& px,
                 const nlohmann::json& visible, int width, int height) {
    if (px.is_null()) {
        keypoints.insert(keypoints.end(), {0, 0, 0});
        return;
    }
    const double u = px[0].get<double>(), v = px[1].get<double>();
    if (!(u >= 0 && v >= 0 && u < width && v < height)) {
        keypoints.insert(keypoints.end(), {0, 0, 0});
        return;
    }
    keypoints.insert(keypoints.end(), {u, v, visible.get<bool>() ? 2 : 1});
    ++labelled;
}

}  // namespace

std::string cocoRle(const cv::Mat& binary) {
    const std::vector<long> runs = columnRuns(binary);
    std::string s;
    for (std::size_t i = 0; i < runs.size(); ++i) {
        long x = runs[i];
        if (i > 2) x -= runs[i - 2];
        bool more = true;
        while (more) {
            long c = x & 0x1f;
            x >>= 5;  // arithmetic: negative differences end at -1
            more = (c & 0x10) ? x != -1 : x != 0;
            if (more) c |= 0x20;
            s.push_back(char(c + 48));
        }
    }
    return s;
}

nlohmann::json cocoAnnotations(const std::vector<CocoFrame>& frames, const nlohmann::json& info) {
    nlohmann::json images = nlohmann::json::array(), annotations = nlohmann::json::array();
    std::map<int, std::string> categories;
    int annotationId = 1;
    // The mask's surface id, without the gel's bit.
    const auto surfaceBits = std::uint16_t(~std::uint16_t(LabelId::Gel));
    for (const CocoFrame& f : frames) {
        const int w = f.mask.cols, h = f.mask.rows;
        images.push_back(
            {{"id", f.imageId}, {"file_name", f.imageFile}, {"width", w}, {"height", h}});
        for (const nlohmann::json& t : f.labels["instruments"]) {
            const int id = t["id"].get<int>();
            categories[id] = t["name"].get<std::string>();
            cv::Mat binary(h, w, CV_8UC1, cv::Scalar(0));
            int minX = w, minY = h, maxX = -1, maxY = -1, area = 0;
            for (int y = 0; y < h; ++y) {
                const auto* m = f.mask.ptr<std::uint16_t>(y);
                auto* b = binary.ptr<std::uint8_t>(y);
                for (int x = 0; x < w; ++x)
                    if ((m[x] & surfaceBits) == id) {
                        b[x] = 1;
                        ++area;
                        minX = std::min(minX, x), maxX = std::max(maxX, x);
                        minY = std::min(minY, y), maxY = std::max(maxY, y);
                    }
            }
            if (area == 0) continue;  // not seen: no instance
            nlohmann::json keypoints = nlohmann::json::array();
            int labelled = 0;
            addKeypoint(keypoints, labelled, t["tip_px"], t["tip_visible"], w, h);
            addKeypoint(keypoints, labelled, t["shadow_tip_px"], t["shadow_visible"], w, h);
            annotations.push_back(
                {{"id", annotationId++},
                 {"image_id", f.imageId},
                 {"category_id", id},
                 {"bbox", {minX, minY, maxX - minX + 1, maxY - minY + 1}},
                 {"area", area},
                 {"segmentation", {{"size", {h, w}}, {"counts", cocoRle(binary)}}},
                 {"iscrowd", 0},
                 {"keypoints", keypoints},
                 {"num_keypoints", labelled}});
        }
    }
    nlohmann::json cats = nlohmann::json::array();
    for (const auto& [id, name] : categories)
        cats.push_back({{"id", id},
                        {"name", name},
                        {"supercategory", "instrument"},
                        {"keypoints", {"tip", "shadow_tip"}},
                        {"skeleton", {{1, 2}}}});
    return {{"info", info}, {"images", images}, {"annotations", annotations}, {"categories", cats}};
}

}  // namespace vitreo
