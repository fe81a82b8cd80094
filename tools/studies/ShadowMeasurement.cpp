#include "tools/studies/ShadowMeasurement.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "tools/imaging/Srgb.h"
#include "tools/scene/EyeModel.h"
#include "tools/studies/impl/Numbers.h"
#include "tools/studies/impl/PixelRegions.h"
#include "tools/studies/impl/ShadowEdge.h"

namespace vitreo {

using namespace shadow_impl;

namespace {

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();

// The shadow's centre line near its end is taken from its pixels within this of the end: about
// the shaft shadow's width, and within the part of the shadow that the tip region casts.
constexpr double kCentreLineMm = 1.0;

// Linear luminance (Rec. 709) of an sRGB RGBA image, CV_32F.
cv::Mat luminance(const cv::Mat& rgba) {
    cv::Mat y(rgba.size(), CV_32F);
    for (int r = 0; r < rgba.rows; ++r) {
        const cv::Vec4b* in = rgba.ptr<cv::Vec4b>(r);
        float* out = y.ptr<float>(r);
        for (int c = 0; c < rgba.cols; ++c)
            out[c] = 0.2126f * srgb8ToLinear(in[c][0]) + 0.7152f * srgb8ToLinear(in[c][1]) +
                     0.0722f * srgb8ToLinear(in[c][2]);
    }
    return y;
}

// Bilinear sample of a CV_32F image at a continuous pixel position (centres at +0.5); NaN when a
// neighbour is NaN or outside.
double sample(const cv::Mat& img, const Eigen::Vector2d& p) {
    const double x = p.x() - 0.5, y = p.y() - 0.5;
    const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    if (x0 < 0 || y0 < 0 || x0 + 1 >= img.cols || y0 + 1 >= img.rows) return kNaN;
    const double fx = x - x0, fy = y - y0;
    const float a = img.at<float>(y0, x0), b = img.at<float>(y0, x0 + 1);
    const float c = img.at<float>(y0 + 1, x0), d = img.at<float>(y0 + 1, x0 + 1);
    return (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
}

}  // namespace

cv::Mat silhouetteMask(const StudyImages& images, int threshold) {
    cv::Mat sil(images.full.rows, images.full.cols, CV_8U, cv::Scalar(0));
    for (int r = 0; r < sil.rows; ++r)
        for (int c = 0; c < sil.cols; ++c) {
            const cv::Vec4b p = images.noShadow.at<cv::Vec4b>(r, c);
            const cv::Vec4b q = images.noInstruments.at<cv::Vec4b>(r, c);
            int d = 0;
            for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(p[k]) - int(q[k])));
            if (d > threshold) sil.at<uint8_t>(r, c) = 255;
        }
    return sil;
}

namespace {

// The shadow: where the lamp is less than `below` visible, outside every instrument's silhouette.
cv::Mat shadowMask(const cv::Mat& visibility, const cv::Mat& sil, double below) {
    cv::Mat shadow(visibility.rows, visibility.cols, CV_8U, cv::Scalar(0));
    for (int r = 0; r < shadow.rows; ++r)
        for (int c = 0; c < shadow.cols; ++c) {
            const float x = visibility.at<float>(r, c);
            if (!std::isnan(x) && x < below && !sil.at<uint8_t>(r, c))
                shadow.at<uint8_t>(r, c) = 255;
        }
    return shadow;
}

// The end of a region along -dir: the mean of its pixels within 1 px of the extreme one, so
// that a flat end face gives its middle rather than whichever corner sticks out most.
Eigen::Vector2d endOf(const std::vector<Eigen::Vector2d>& pixels, const Eigen::Vector2d& dir) {
    const Eigen::Vector2d e = extreme(pixels, dir);
    Eigen::Vector2d sum(0, 0);
    int n = 0;
    for (const Eigen::Vector2d& p : pixels)
        if ((e - p).dot(dir) > -1.0) sum += p, ++n;
    return sum / std::max(n, 1);
}

// The shadow's end along -dir: where its centre line (the line along dir through `centre`) leaves
// it, as the mean of the pixels within 1 px of the end of a band 3 px wide about that line. The
// end face of the shaft's shadow is as wide as the shadow, and dir is estimated from the pixels:
// tilted 2 degrees against dir, a face's pixels within 1 px of the extreme would be whichever
// corner sticks out, not its middle. A round end gives its apex; an end that the silhouette cuts
// (the shadow coming out from behind the shaft) gives the cut on the centre line, touching it.
Eigen::Vector2d shadowEndOf(const std::vector<Eigen::Vector2d>& pixels, const Eigen::Vector2d& dir,
                            const Eigen::Vector2d& centre) {
    const Eigen::Vector2d across(-dir.y(), dir.x());
    const double side = centre.dot(across);
    auto inBand = [&](const Eigen::Vector2d& p) { return std::abs(p.dot(across) - side) <= 1.5; };
    double bandEnd = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& p : pixels)
        if (inBand(p)) bandEnd = std::min(bandEnd, p.dot(dir));
    if (!std::isfinite(bandEnd)) return endOf(pixels, dir);
    double along = 0;
    int n = 0;
    for (const Eigen::Vector2d& p : pixels)
        if (inBand(p) && p.dot(dir) < bandEnd + 1.0) along += p.dot(dir), ++n;
    return along / n * dir + side * across;
}

// The tip is the end of the silhouette away from the image border (the shaft enters there),
// along the silhouette's axis near that end.
Eigen::Vector2d tipOfSilhouette(const Blob& sil, int w, int h, double nearRadiusPx) {
    auto borderDistance = [&](const Eigen::Vector2d& p) {
        return std::min({p.x(), w - p.x(), p.y(), h - p.y()});
    };
    // extreme(pixels, dir) is the end that dir points away from: make it the tip's.
    Eigen::Vector2d dir = sil.axis;
    if (borderDistance(extreme(sil.pixels, -dir)) > borderDistance(extreme(sil.pixels, dir)))
        dir = -dir;
    Eigen::Vector2d local = localAxis(sil.pixels, extreme(sil.pixels, dir), nearRadiusPx, dir);
    if (local.dot(dir) < 0) local = -local;
    return endOf(sil.pixels, local);
}

// The shadow's tip, and its axis pointing into the shadow: the end of its axis nearer `towards`
// (where the apex's shadow falls, or else the instrument's tip), refined on the axis of the
// shadow's part near it (the shaft's shadow bends far from the tip) and its centre line there.
void tipOfShadow(const Blob& sh, const Eigen::Vector2d& towards, double mmPerPx,
                 Eigen::Vector2d& tip, Eigen::Vector2d& axis) {
    tip = extreme(sh.pixels, sh.axis);
    const Eigen::Vector2d other = extreme(sh.pixels, -sh.axis);
    if ((other - towards).norm() < (tip - towards).norm()) tip = other;
    axis = localAxis(sh.pixels, tip, 2.5 / mmPerPx, sh.axis);
    // The tip is one of the pixels, so the centroid exists.
    const Eigen::Vector2d centroid = *centroidWithin(sh.pixels, tip, 2.5 / mmPerPx);
    if ((centroid - tip).dot(axis) < 0) axis = -axis;  // into the shadow
    // The centre line near the end: the centroid of the shadow within 1 mm of its end, taken
    // again about the end it gives (from a corner of a wide end face, the first is off to that
    // side). Only the shadow's first millimetre counts, which the tip region alone casts.
    for (int pass = 0; pass < 3; ++pass) {
        const auto near = centroidWithin(sh.pixels, tip, kCentreLineMm / mmPerPx);
        if (!near) break;
        tip = shadowEndOf(sh.pixels, axis, *near);
    }
}

// Penumbra: the profile of the lamp's visibility across the shadow a little behind its tip, its
// outer edge (away from the instrument) from the profile's minimum to the lit level. False when
// the profile has no such edge.
bool measurePenumbra(const cv::Mat& visibility, const cv::Mat& sil, const Eigen::Vector2d& shTip,
                     const Eigen::Vector2d& shAxis, const Eigen::Vector2d& tipEnd, double mmPerPx,
                     double behindMm, ShadowMeasurement& m) {
    cv::Mat vSeen = visibility.clone();
    vSeen.setTo(kNaNf, sil);
    Eigen::Vector2d across(-shAxis.y(), shAxis.x());
    if ((shTip + behindMm / mmPerPx * shAxis - tipEnd).dot(across) < 0) across = -across;
    const double halfLength = 1.5 / mmPerPx;
    // Five sections 0.1 mm apart about behindMm, and the one of median width: a single section
    // can cross a lump of the floor (gel glowing in front of the shadow) that the next does not.
    struct Section {
        Eigen::Vector2d c0;
        ShadowEdge edge;
    };
    std::vector<Section> sections;
    for (const double offsetMm : {-0.2, -0.1, 0.0, 0.1, 0.2}) {
        const Eigen::Vector2d c0 = shTip + (behindMm + offsetMm) / mmPerPx * shAxis;
        std::vector<double> t, prof;
        for (double s = -halfLength; s <= halfLength; s += 0.1) {
            t.push_back(s);
            prof.push_back(sample(vSeen, c0 + s * across));
        }
        const ShadowEdge e = outerEdge(t, prof);
        if (!std::isnan(e.width)) sections.push_back({c0, e});
    }
    if (sections.size() < 3) return false;
    std::sort(sections.begin(), sections.end(),
              [](const Section& a, const Section& b) { return a.edge.width < b.edge.width; });
    const Section& mid = sections[sections.size() / 2];
    m.sectionCentre = mid.c0 + mid.edge.tMin * across;
    m.sectionOutward = across;
    m.sectionHalfLengthPx = halfLength;
    m.edge10 = mid.c0 + mid.edge.t10 * across;
    m.edge90 = mid.c0 + mid.edge.t90 * across;
    m.penumbraPx = mid.edge.width;
    return true;
}

}  // namespace

cv::Mat lampVisibility(const StudyImages& images, double minLampShare) {
    const cv::Mat ya = luminance(images.full), yb = luminance(images.noShadow);
    const cv::Mat yc = luminance(images.noInstruments), yd = luminance(images.noLamp);
    cv::Mat v(ya.size(), CV_32F);
    for (int r = 0; r < v.rows; ++r)
        for (int c = 0; c < v.cols; ++c) {
            const float lamp = yc.at<float>(r, c) - yd.at<float>(r, c);
            const bool ok = lamp > 1e-4f && lamp >= minLampShare * yc.at<float>(r, c);
            v.at<float>(r, c) =
                ok ? 1.0f - (yb.at<float>(r, c) - ya.at<float>(r, c)) / lamp : kNaNf;
        }
    return v;
}

ShadowMeasurement readCue(const cv::Mat& silhouette, const cv::Mat& lampVisibility,
                          const CueGeometry& where, const MeasureSettings& settings) {
    ShadowMeasurement m;
    // Pixels that look at the eye's wall rather than the retina are not read.
    cv::Mat visibility = lampVisibility;
    if (where.eye) {
        visibility = lampVisibility.clone();
        for (int r = 0; r < visibility.rows; ++r)
            for (int c = 0; c < visibility.cols; ++c) {
                float& v = visibility.at<float>(r, c);
                if (std::isnan(v)) continue;
                const auto seen =
                    where.projector.retinaPoint(pixelCentre(c, r), where.retinaRadiusMm);
                if (!seen || eyeWallHides(*where.eye, where.projector.cameraPosition(), *seen))
                    v = kNaNf;
            }
    }
    const int w = silhouette.cols, h = silhouette.rows;
    const cv::Mat& sil = silhouette;
    // The instrument's component: the one nearest the pixel we were given.
    cv::Mat labels;
    const int silLabel = nearestComponent(sil, where.nearPx, labels);
    if (silLabel == 0) {
        m.failure = "no instrument silhouette";
        return m;
    }
    const double R = where.retinaRadiusMm;
    const double mmPerPx = where.projector.mmPerPx(where.nearPx, R);
    const Blob silBlob = blobOf(labels, silLabel);
    m.silhouettePixels = int(silBlob.pixels.size());
    const Eigen::Vector2d tipEnd = tipOfSilhouette(silBlob, w, h, settings.tipRegionMm / mmPerPx);

    cv::Mat shadowLabels;
    const int shLabel = nearestComponent(shadowMask(visibility, sil, settings.shadowVisibility),
                                         tipEnd, shadowLabels);
    if (shLabel == 0) {
        m.failure = "no shadow";
        return m;
    }
    const Blob shBlob = blobOf(shadowLabels, shLabel);
    m.shadowPixels = int(shBlob.pixels.size());
    Eigen::Vector2d shTip, shAxis;
    const bool hinted =
        std::isfinite(where.apexShadowPx.x()) && std::isfinite(where.apexShadowPx.y());
    tipOfShadow(shBlob, hinted ? where.apexShadowPx : tipEnd, mmPerPx, shTip, shAxis);

    // The gap: from the shadow's tip to the nearest pixel of the silhouette. Pixel centres of
    // touching regions are 1 px apart, so the gap between their outlines is the distance - 1.
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& p : silBlob.pixels)
        if ((p - shTip).norm() < best) best = (p - shTip).norm(), m.tipPx = p;
    m.shadowTipPx = shTip;
    m.tipEndPx = tipEnd;
    m.gapPx = std::max(0.0, best - 1.0);
    m.gapMm =
        best > 1e-9 ? m.gapPx * where.projector.retinaDistanceMm(m.tipPx, shTip, R) / best : 0.0;
    const auto shadowPoint = where.projector.retinaPoint(shTip, R);
    const Eigen::Vector3d foot = R * where.tipWorld.normalized();
    m.footToShadowMm =
        shadowPoint
            ? R * std::acos(std::clamp(foot.normalized().dot(shadowPoint->normalized()), -1.0, 1.0))
            : kNaN;

    if (!measurePenumbra(visibility, sil, shTip, shAxis, tipEnd, mmPerPx, settings.sectionBehindMm,
                         m)) {
        m.failure = "no shadow edge across the shadow";
        return m;
    }
    m.ok = true;
    return m;
}

ShadowMeasurement measureShadow(const StudyImages& images, const CueGeometry& where,
                                const MeasureSettings& settings) {
    ShadowMeasurement m = readCue(silhouetteMask(images, settings.silhouetteThreshold),
                                  lampVisibility(images, settings.minLampShare), where, settings);
    if (!m.ok) return m;
    const cv::Mat ya = luminance(images.full), yb = luminance(images.noShadow);
    const double lit = sample(yb, m.sectionCentre), shaded = sample(ya, m.sectionCentre);
    m.contrast = lit > 0 ? (lit - shaded) / lit : kNaN;
    return m;
}

}  // namespace vitreo
