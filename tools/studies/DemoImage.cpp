#include "tools/studies/DemoImage.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace vitreo {

cv::Mat makeDemoImage(int width, int height) {
    cv::Mat img(height, width, CV_8UC1, cv::Scalar(238));
    const double s = std::min(width, height) / 200.0;
    const int spacing = std::max(4, int(std::lround(10 * s)));
    for (int x = spacing / 2; x < width; x += spacing)
        cv::line(img, {x, 0}, {x, height - 1}, cv::Scalar(212), 1);
    for (int y = spacing / 2; y < height; y += spacing)
        cv::line(img, {0, y}, {width - 1, y}, cv::Scalar(212), 1);
    const int thickness = std::max(1, int(std::lround(3 * s)));
    for (int k = 0; k < 5; ++k) {
        std::vector<cv::Point> strand;
        for (int y = -10; y <= height + 10; ++y) {
            const double x = (14 + 11 * k) * s +
                             7 * s * std::sin(2 * std::numbers::pi * y / (80 * s) + 1.3 * k) +
                             0.08 * k * (y - height / 2.0);
            strand.emplace_back(int(std::lround(x)), y);
        }
        cv::polylines(img, strand, false, cv::Scalar(0), thickness, cv::LINE_8);
    }
    cv::circle(img, {int(0.66 * width), int(0.28 * height)}, int(std::lround(16 * s)),
               cv::Scalar(110), cv::FILLED, cv::LINE_8);
    return img;
}

}  // namespace vitreo
