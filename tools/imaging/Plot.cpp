#include "tools/imaging/Plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace vitreo {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200), kWhite(255, 255, 255);

std::string tickLabel(double v, double step) {
    char buf[32];
    const int digits = std::max(0, int(std::ceil(-std::log10(step) - 1e-9)));
    std::snprintf(buf, sizeof buf, "%.*f", digits, std::abs(v) < 1e-12 ? 0.0 : v);
    return buf;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale, const cv::Scalar& colour,
          int thickness = 1) {
    cv::putText(img, s, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

cv::Size textSize(const std::string& s, double scale, int thickness = 1) {
    int baseline = 0;
    return cv::getTextSize(s, kFont, scale, thickness, &baseline);
}

void dashedLine(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& colour,
                int thickness) {
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    constexpr double kDash = 8, kGap = 5;
    for (double s = 0; s < len; s += kDash + kGap) {
        const double e = std::min(len, s + kDash);
        const cv::Point2d p = a + (b - a) * (s / len), q = a + (b - a) * (e / len);
        cv::line(img, cv::Point(p), cv::Point(q), colour, thickness, cv::LINE_AA);
    }
}

}  // namespace

std::vector<double> niceTicks(double lo, double hi, int target) {
    if (!(hi > lo)) {
        hi = lo + 1;
        lo -= 1;
    }
    const double raw = (hi - lo) / std::max(target, 1);
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    double step = p;
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * p >= raw) {
            step = m * p;
            break;
        }
    std::vector<double> ticks;
    for (double t = std::floor(lo / step) * step; t <= hi + 1e-9 * step; t += step)
        if (t >= lo - 1e-9 * step) ticks.push_back(t);
    return ticks;
}

cv::Scalar seriesColour(int index) {
    static const cv::Scalar colours[] = {
        {180, 119, 31}, {14, 127, 255},  {44, 160, 44},   {40, 39, 214},  {189, 103, 148},
        {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
    return colours[index % 10];
}

namespace {

// The data range of a panel widened to nice ticks, and the mapping into the plot area.
struct Axes {
    cv::Rect area;
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    std::vector<double> xt, yt;

    cv::Point2d toPx(double x, double y) const {
        return cv::Point2d(area.x + (x - x0) / (x1 - x0) * area.width,
                           area.y + area.height - (y - y0) / (y1 - y0) * area.height);
    }
};

Axes axesFor(const PlotPanel& panel, const cv::Rect& area) {
    Axes a;
    a.area = area;
    for (const PlotSeries& s : panel.series)
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
            a.x0 = std::min(a.x0, s.x[i]), a.x1 = std::max(a.x1, s.x[i]);
            a.y0 = std::min(a.y0, s.y[i]), a.y1 = std::max(a.y1, s.y[i]);
        }
    if (!std::isfinite(a.x0)) a.x0 = 0, a.x1 = 1, a.y0 = 0, a.y1 = 1;
    a.y0 = std::min(a.y0, 0.0);  // gaps and widths: keep zero in view
    if (a.x1 - a.x0 < 1e-9) a.x0 -= 0.5, a.x1 += 0.5;
    if (a.y1 - a.y0 < 1e-9) a.y1 = a.y0 + 1;
    a.y1 += 0.08 * (a.y1 - a.y0);
    a.xt = niceTicks(a.x0, a.x1);
    a.yt = niceTicks(a.y0, a.y1);
    a.x0 = std::min(a.x0, a.xt.front()), a.x1 = std::max(a.x1, a.xt.back());
    a.y0 = std::min(a.y0, a.yt.front()), a.y1 = std::max(a.y1, a.yt.back());
    return a;
}

// Grid, ticks, tick labels, the frame, the title and the axis labels.
void drawAxes(cv::Mat& img, const PlotPanel& panel, const Axes& ax) {
    const cv::Rect& area = ax.area;
    for (double t : ax.xt) {
        const cv::Point2d p = ax.toPx(t, ax.y0);
        cv::line(img, cv::Point(int(p.x), area.y), cv::Point(int(p.x), area.y + area.height), kGrey,
                 1);
        const std::string l = tickLabel(t, ax.xt.size() > 1 ? ax.xt[1] - ax.xt[0] : 1);
        text(img, l, cv::Point(int(p.x) - textSize(l, 0.4).width / 2, area.y + area.height + 16),
             0.4, kBlack);
    }
    for (double t : ax.yt) {
        const cv::Point2d p = ax.toPx(ax.x0, t);
        cv::line(img, cv::Point(area.x, int(p.y)), cv::Point(area.x + area.width, int(p.y)), kGrey,
                 1);
        const std::string l = tickLabel(t, ax.yt.size() > 1 ? ax.yt[1] - ax.yt[0] : 1);
        text(img, l, cv::Point(area.x - 6 - textSize(l, 0.4).width, int(p.y) + 4), 0.4, kBlack);
    }
    cv::rectangle(img, area, kBlack, 1);
    text(img, panel.title, cv::Point(area.x, 22), 0.5, kBlack, 1);
    const cv::Size xs = textSize(panel.xLabel, 0.45);
    text(img, panel.xLabel, cv::Point(area.x + (area.width - xs.width) / 2, img.rows - 12), 0.45,
         kBlack);
    // The y label, rotated a quarter turn.
    const cv::Size ys = textSize(panel.yLabel, 0.45);
    cv::Mat label(ys.height + 8, ys.width + 4, CV_8UC3, kWhite);
    text(label, panel.yLabel, cv::Point(2, ys.height + 2), 0.45, kBlack);
    cv::rotate(label, label, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int y = std::max(0, area.y + (area.height - label.rows) / 2);
    const int h = std::min(label.rows, img.rows - y);
    label(cv::Rect(0, 0, label.cols, h)).copyTo(img(cv::Rect(4, y, label.cols, h)));
}

// One series: its points in x order, joined where both ends are finite, with markers.
void drawSeries(cv::Mat& img, const PlotSeries& s, const Axes& ax) {
    std::vector<std::pair<double, double>> pts;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) pts.emplace_back(s.x[i], s.y[i]);
    std::stable_sort(pts.begin(), pts.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
        if (!std::isfinite(pts[i].second) || !std::isfinite(pts[i + 1].second)) continue;
        const cv::Point2d a = ax.toPx(pts[i].first, pts[i].second);
        const cv::Point2d b = ax.toPx(pts[i + 1].first, pts[i + 1].second);
        if (s.dashed)
            dashedLine(img, a, b, s.colour, 2);
        else
            cv::line(img, cv::Point(a), cv::Point(b), s.colour, 2, cv::LINE_AA);
    }
    if (!s.markers) return;
    for (const auto& [x, y] : pts) {
        if (!std::isfinite(y)) continue;
        const cv::Point c(ax.toPx(x, y));
        if (s.dashed)
            cv::drawMarker(img, c, s.colour, cv::MARKER_TILTED_CROSS, 8, 1, cv::LINE_AA);
        else
            cv::circle(img, c, 3, s.colour, cv::FILLED, cv::LINE_AA);
    }
}

// The legend, top left inside the axes.
void drawLegend(cv::Mat& img, const PlotPanel& panel, const cv::Rect& area) {
    if (panel.series.empty()) return;
    int widest = 0;
    for (const PlotSeries& s : panel.series)
        widest = std::max(widest, textSize(s.label, 0.4).width);
    const cv::Rect box(area.x + 8, area.y + 4, widest + 48, int(panel.series.size()) * 16 + 8);
    img(box & cv::Rect(0, 0, img.cols, img.rows)).setTo(kWhite);
    cv::rectangle(img, box, kGrey, 1);
    int ly = area.y + 16;
    for (const PlotSeries& s : panel.series) {
        const cv::Point2d a(area.x + 14, ly - 4), b(area.x + 44, ly - 4);
        if (s.dashed)
            dashedLine(img, a, b, s.colour, 2);
        else
            cv::line(img, cv::Point(a), cv::Point(b), s.colour, 2, cv::LINE_AA);
        text(img, s.label, cv::Point(area.x + 50, ly), 0.4, kBlack);
        ly += 16;
    }
}

}  // namespace

cv::Mat drawLinePlot(const PlotPanel& panel, int width, int height) {
    cv::Mat img(height, width, CV_8UC3, kWhite);
    const int left = 70, right = 20, top = 36, bottom = 52;
    const cv::Rect area(left, top, width - left - right, height - top - bottom);
    const Axes ax = axesFor(panel, area);
    drawAxes(img, panel, ax);
    for (const PlotSeries& s : panel.series) drawSeries(img, s, ax);
    drawLegend(img, panel, area);
    return img;
}

cv::Mat sideBySide(const std::vector<cv::Mat>& images) {
    int h = 0, w = 0;
    for (const cv::Mat& m : images) h = std::max(h, m.rows), w += m.cols;
    cv::Mat out(std::max(h, 1), std::max(w, 1), CV_8UC3, kWhite);
    int x = 0;
    for (const cv::Mat& m : images) {
        m.copyTo(out(cv::Rect(x, 0, m.cols, m.rows)));
        x += m.cols;
    }
    return out;
}

cv::Mat contactSheet(const std::vector<cv::Mat>& tiles,
                     const std::vector<std::vector<std::string>>& captions, int columns,
                     cv::Size tile) {
    std::size_t lines = 0;
    for (const auto& c : captions) lines = std::max(lines, c.size());
    const int pad = 6, lineH = 15;
    const int cellW = tile.width + pad, cellH = tile.height + int(lines) * lineH + pad + 4;
    const int n = int(tiles.size()), cols = std::max(1, std::min(columns, n));
    const int rows = (n + cols - 1) / cols;
    cv::Mat sheet(std::max(1, rows * cellH + pad), cols * cellW + pad, CV_8UC3, kWhite);
    for (int i = 0; i < n; ++i) {
        const int x = pad + (i % cols) * cellW, y = pad + (i / cols) * cellH;
        cv::Mat t;
        cv::resize(tiles[std::size_t(i)], t, tile, 0, 0, cv::INTER_AREA);
        t.copyTo(sheet(cv::Rect(x, y, tile.width, tile.height)));
        if (std::size_t(i) < captions.size())
            for (std::size_t l = 0; l < captions[std::size_t(i)].size(); ++l)
                text(sheet, captions[std::size_t(i)][l],
                     cv::Point(x, y + tile.height + 13 + int(l) * lineH), 0.38, kBlack);
    }
    return sheet;
}

}  // namespace vitreo
