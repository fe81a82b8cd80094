// Small raster plots with OpenCV for the study commands: line plots with labelled axes (units in
// the labels), ticks and a legend; side-by-side panels; a contact sheet of captioned tiles.
// Images are CV_8UC3 BGR (OpenCV's drawing order); convert to RGBA before writing them with
// writeImage (tools/imaging/ImageFile.h).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vitreo {

struct PlotSeries {
    std::string label;
    std::vector<double> x, y;  // NaN y values break the line
    cv::Scalar colour{0, 0, 0};
    bool dashed = false;
    bool markers = true;
};

struct PlotPanel {
    std::string title;
    std::string xLabel, yLabel;  // with units, e.g. "tip_height (mm)"
    std::vector<PlotSeries> series;
};

/// Draws a line plot of `panel` into a width x height image (white background).
cv::Mat drawLinePlot(const PlotPanel& panel, int width, int height);

/// Distinct colours for series 0, 1, 2, ... (BGR).
cv::Scalar seriesColour(int index);

/// Images of the same height side by side (a taller one is padded with white).
cv::Mat sideBySide(const std::vector<cv::Mat>& images);

/// Tiles (CV_8UC3, each resized to `tile`) in rows of `columns`, each with its caption lines
/// beneath it.
cv::Mat contactSheet(const std::vector<cv::Mat>& tiles,
                     const std::vector<std::vector<std::string>>& captions, int columns,
                     cv::Size tile);

/// "Nice" tick positions (steps of 1, 2 or 5 times a power of ten) covering [lo, hi].
std::vector<double> niceTicks(double lo, double hi, int target = 6);

}  // namespace vitreo
