#include "tools/imaging/ErrorMetrics.h"

#include <cmath>

#include "tools/imaging/Ssim.h"

namespace vitreo::diff {

Metrics compareImages(const Image& ref, const Image& test, const Thresholds& thresholds,
                      std::vector<float>* flipMap, const FlipViewing& viewing) {
    requireSameShape(ref, test);
    Metrics m;
    const int w = ref.width, h = ref.height, n = ref.channels;
    m.pixels = static_cast<std::int64_t>(w) * h;
    double sum = 0, sumSq = 0;
    for (int y = 0; y < h; ++y) {
        double rowSum = 0, rowSq = 0;
        const float* a = ref.values.data() + static_cast<std::size_t>(y) * w * n;
        const float* b = test.values.data() + static_cast<std::size_t>(y) * w * n;
        for (int x = 0; x < w; ++x) {
            bool failed = false, warned = false;
            for (int c = 0; c < n; ++c) {
                const double d = std::abs(static_cast<double>(a[x * n + c]) - b[x * n + c]);
                rowSum += d;
                rowSq += d * d;
                if (d > m.maxError) m.maxError = d, m.maxX = x, m.maxY = y, m.maxChannel = c;
                failed |= d > thresholds.fail;
                warned |= d > thresholds.warn;
            }
            m.failPixels += failed;
            m.warnPixels += warned;
        }
        sum += rowSum;
        sumSq += rowSq;
    }
    const double values = static_cast<double>(m.pixels) * n;
    m.meanError = sum / values;
    m.rmsError = std::sqrt(sumSq / values);
    m.psnr =
        m.rmsError > 0 ? 20 * std::log10(1 / m.rmsError) : std::numeric_limits<double>::infinity();
    m.ssim = ssim(ref, test);

    std::vector<float> map = flipErrorMap(ref, test, viewing);
    double flipSum = 0;
    for (int y = 0; y < h; ++y) {
        double row = 0;
        for (int x = 0; x < w; ++x) row += map[static_cast<std::size_t>(y) * w + x];
        flipSum += row;
    }
    m.flip = flipSum / static_cast<double>(m.pixels);
    if (flipMap) *flipMap = std::move(map);
    return m;
}

}  // namespace vitreo::diff
