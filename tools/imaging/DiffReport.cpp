// JSON, text and HTML reports of image comparisons.
#include "tools/DiffReport.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <numeric>
#include <sstream>

#include "tools/Error.h"

namespace fs = std::filesystem;

namespace vitreo::diff {

namespace {

nlohmann::json finiteOrNull(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

std::string channelName(int channels, int c) {
    if (c < 0) return "-";
    if (channels <= 2) return c == 0 ? "Y" : "A";
    static const char* rgba[] = {"R", "G", "B", "A"};
    return c < 4 ? rgba[c] : std::to_string(c);
}

std::string num(double v, int precision = 6) {
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    std::ostringstream s;
    s << std::setprecision(precision) << v;
    return s.str();
}

std::string upper(const char* s) {
    std::string u = s;
    std::transform(u.begin(), u.end(), u.begin(), [](unsigned char c) { return std::toupper(c); });
    return u;
}

std::string escapeHtml(const std::string& s) {
    std::string out;
    out.reserve(s.size());
    for (char c : s) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&#39;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

std::string base64(const std::vector<unsigned char>& bytes) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const unsigned v = bytes[i] << 16 | bytes[i + 1] << 8 | bytes[i + 2];
        out += table[v >> 18 & 63];
        out += table[v >> 12 & 63];
        out += table[v >> 6 & 63];
        out += table[v & 63];
    }
    if (i + 1 == bytes.size()) {
        const unsigned v = bytes[i] << 16;
        out += table[v >> 18 & 63];
        out += table[v >> 12 & 63];
        out += "==";
    } else if (i + 2 == bytes.size()) {
        const unsigned v = bytes[i] << 16 | bytes[i + 1] << 8;
        out += table[v >> 18 & 63];
        out += table[v >> 12 & 63];
        out += table[v >> 6 & 63];
        out += '=';
    }
    return out;
}

bool readBytes(const fs::path& file, std::vector<unsigned char>& bytes) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return false;
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return !in.bad() && !bytes.empty();
}

std::string dataUri(const std::vector<unsigned char>& png) {
    return "data:image/png;base64," + base64(png);
}

const char* kStyle = R"(
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; background: #f6f6f6; color: #222; }
h1 { font-size: 1.4em; } h2 { font-size: 1.1em; margin: 0 0 .4em; }
table { border-collapse: collapse; margin: .4em 0; }
td, th { padding: .15em .6em; border-bottom: 1px solid #ddd; text-align: left; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
.badge { display: inline-block; padding: 0 .5em; border-radius: 3px; color: #fff; font-weight: 600; }
.v-pass { background: #2e7d32; } .v-warn { background: #d08600; } .v-fail { background: #c62828; }
.v-mismatch { background: #6a1b9a; } .v-unreadable { background: #37474f; }
section.frame { background: #fff; border: 1px solid #ddd; border-radius: 4px; padding: .8em;
                margin: 1em 0; }
.images { display: flex; flex-wrap: wrap; gap: .8em; }
figure { margin: 0; }
figure img { display: block; max-width: 100%; image-rendering: pixelated; border: 1px solid #ccc;
             background: repeating-conic-gradient(#ddd 0 25%, #fff 0 50%) 0 0 / 16px 16px; }
figcaption { margin-top: .2em; color: #555; }
.missing { width: 12em; height: 6em; display: flex; align-items: center; justify-content: center;
           border: 1px dashed #c62828; color: #c62828; }
.message { color: #c62828; }
#vitreo-status { color: #777; font-size: .9em; }
)";

// Flip: the first two panes exchange their images (and captions), so the first pane alternates
// between reference and new in place; hover flips while the pointer is over it, the button (or
// the F key, for every frame) toggles.
const char* kScript = R"(
(function () {
  function panes(section) {
    var figs = section.querySelectorAll('figure.flippable');
    return figs.length === 2 ? figs : null;
  }
  function flip(section) {
    var f = panes(section);
    if (!f) return false;
    var a = f[0].querySelector('img'), b = f[1].querySelector('img');
    var ca = f[0].querySelector('.label'), cb = f[1].querySelector('.label');
    var src = a.src; a.src = b.src; b.src = src;
    var t = ca.textContent; ca.textContent = cb.textContent; cb.textContent = t;
    section.dataset.flipped = section.dataset.flipped === '1' ? '0' : '1';
    return true;
  }
  var sections = Array.prototype.slice.call(document.querySelectorAll('section.frame'));
  sections.forEach(function (s) {
    var button = s.querySelector('button.flip');
    if (button) button.addEventListener('click', function () { flip(s); });
    var f = panes(s);
    if (f) {
      var img = f[0].querySelector('img');
      img.addEventListener('mouseenter', function () { flip(s); });
      img.addEventListener('mouseleave', function () { flip(s); });
    }
  });
  document.addEventListener('keydown', function (e) {
    if (e.key === 'f' || e.key === 'F') sections.forEach(flip);
  });
  function selftest() {
    var problems = [];
    sections.forEach(function (s) {
      var f = panes(s);
      if (!f) return;
      var first = f[0].querySelector('img').src, second = f[1].querySelector('img').src;
      flip(s);
      if (f[0].querySelector('img').src !== second || f[1].querySelector('img').src !== first)
        problems.push(s.id + ': flip did not swap the images');
      flip(s);
      if (f[0].querySelector('img').src !== first) problems.push(s.id + ': flip back failed');
    });
    return problems.length ? 'failed: ' + problems.join('; ') : 'ok';
  }
  window.addEventListener('load', function () {
    // Small frames are shown enlarged by an integer factor, pixels kept sharp.
    Array.prototype.forEach.call(document.images, function (i) {
      if (i.naturalWidth > 0 && i.naturalWidth < 320)
        i.style.width = (i.naturalWidth * Math.ceil(320 / i.naturalWidth)) + 'px';
    });
    var status = document.getElementById('vitreo-status');
    var imgs = Array.prototype.slice.call(document.images);
    var broken = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });
    var errors = window.vitreoErrors || [];
    status.dataset.images = String(imgs.length);
    status.dataset.broken = String(broken.length);
    status.dataset.errors = String(errors.length);
    if (location.search.indexOf('selftest') >= 0) status.dataset.selftest = selftest();
    status.dataset.state = broken.length || errors.length ? 'error' : 'ok';
    status.textContent = imgs.length + ' images loaded, ' + broken.length + ' broken, ' +
                         errors.length + ' script errors' + (errors.length ? ': ' + errors.join('; ') : '');
  });
})();
)";

void metricsRows(std::ostream& out, const FrameResult& f, const Thresholds& t) {
    const Metrics& m = *f.metrics;
    auto row = [&](const std::string& name, const std::string& value) {
        out << "<tr><th>" << name << "</th><td class=\"n\">" << escapeHtml(value) << "</td></tr>";
    };
    row("size", std::to_string(f.width) + " x " + std::to_string(f.height) + ", " +
                    std::to_string(f.channels) + " channels, " + std::to_string(f.bitDepth) +
                    "-bit");
    row("max error",
        num(m.maxError) + (m.maxX >= 0
                               ? " at (" + std::to_string(m.maxX) + ", " + std::to_string(m.maxY) +
                                     ", " + channelName(f.channels, m.maxChannel) + ")"
                               : ""));
    row("mean error", num(m.meanError));
    row("RMS error", num(m.rmsError));
    row("PSNR", num(m.psnr) + " dB");
    row("SSIM", num(m.ssim));
    row("FLIP (mean)", num(m.flip));
    row("pixels over fail " + num(t.fail),
        std::to_string(m.failPixels) + " (" + num(m.failPercent(), 4) + "%)");
    row("pixels over warn " + num(t.warn),
        std::to_string(m.warnPixels) + " (" + num(m.warnPercent(), 4) + "%)");
}

void imagePane(std::ostream& out, const fs::path& file, const std::string& label, bool flippable) {
    std::vector<unsigned char> bytes;
    out << "<figure" << (flippable ? " class=\"flippable\"" : "") << ">";
    if (!file.empty() && readBytes(file, bytes))
        out << "<img alt=\"" << escapeHtml(label) << "\" src=\"" << dataUri(bytes) << "\">";
    else
        out << "<div class=\"missing\">" << (file.empty() ? "missing" : "unreadable") << "</div>";
    out << "<figcaption><span class=\"label\">" << escapeHtml(label)
        << "</span></figcaption></figure>";
}

}  // namespace

nlohmann::json toJson(const DiffResult& result) {
    using nlohmann::json;
    const Thresholds& t = result.thresholds;
    json j;
    j["reference"] = result.reference.string();
    j["test"] = result.test.string();
    j["thresholds"] = {
        {"fail", t.fail}, {"failPercent", t.failPercent}, {"hardFail", finiteOrNull(t.hardFail)},
        {"warn", t.warn}, {"warnPercent", t.warnPercent}, {"hardWarn", finiteOrNull(t.hardWarn)}};
    json frames = json::array();
    int counts[5] = {0, 0, 0, 0, 0};
    int missing = 0;
    for (const FrameResult& f : result.frames) {
        ++counts[static_cast<int>(f.verdict)];
        json fj;
        fj["name"] = f.name;
        fj["reference"] = f.reference.empty() ? json(nullptr) : json(f.reference.string());
        fj["test"] = f.test.empty() ? json(nullptr) : json(f.test.string());
        fj["verdict"] = toString(f.verdict);
        fj["exitCode"] = static_cast<int>(f.verdict);
        fj["message"] = f.message;
        if (f.missing()) {
            ++missing;
            fj["missing"] = f.reference.empty() ? "reference" : "test";
        }
        if (f.width > 0) {
            fj["width"] = f.width;
            fj["height"] = f.height;
            fj["channels"] = f.channels;
            fj["bitDepth"] = f.bitDepth;
        }
        if (f.metrics) {
            const Metrics& m = *f.metrics;
            fj["metrics"] = {
                {"maxError", m.maxError},
                {"maxErrorAt", m.maxX >= 0
                                   ? json{{"x", m.maxX},
                                          {"y", m.maxY},
                                          {"channel", m.maxChannel},
                                          {"channelName", channelName(f.channels, m.maxChannel)}}
                                   : json(nullptr)},
                {"meanError", m.meanError},
                {"rmsError", m.rmsError},
                {"psnr", finiteOrNull(m.psnr)},
                {"ssim", m.ssim},
                {"flip", m.flip},
                {"pixels", m.pixels},
                {"failPixels", m.failPixels},
                {"failPercent", m.failPercent()},
                {"warnPixels", m.warnPixels},
                {"warnPercent", m.warnPercent()}};
        }
        if (!f.diffImage.empty()) fj["diffImage"] = f.diffImage.string();
        frames.push_back(std::move(fj));
    }
    j["frames"] = std::move(frames);
    j["summary"] = {{"frames", result.frames.size()},
                    {"pass", counts[0]},
                    {"warn", counts[1]},
                    {"fail", counts[2]},
                    {"mismatch", counts[3]},
                    {"unreadable", counts[4]},
                    {"missing", missing}};
    j["verdict"] = toString(result.verdict());
    j["exitCode"] = result.exitCode();
    return j;
}

std::string summaryLine(const FrameResult& f) {
    std::ostringstream s;
    std::string v = upper(toString(f.verdict));
    s << v << std::string(v.size() < 11 ? 11 - v.size() : 1, ' ') << f.name;
    if (!f.metrics) {
        s << "  " << f.message;
        return s.str();
    }
    const Metrics& m = *f.metrics;
    s << "  max " << num(m.maxError);
    if (m.maxX >= 0)
        s << " @ (" << m.maxX << ", " << m.maxY << ", " << channelName(f.channels, m.maxChannel)
          << ")";
    s << "  mean " << num(m.meanError) << "  rms " << num(m.rmsError) << "  psnr " << num(m.psnr)
      << "  ssim " << num(m.ssim) << "  flip " << num(m.flip) << "  fail " << m.failPixels << " ("
      << num(m.failPercent(), 3) << "%)  warn " << m.warnPixels << " (" << num(m.warnPercent(), 3)
      << "%)";
    return s.str();
}

std::string overallLine(const DiffResult& result) {
    int counts[5] = {0, 0, 0, 0, 0};
    int missing = 0;
    for (const FrameResult& f : result.frames) {
        ++counts[static_cast<int>(f.verdict)];
        missing += f.missing();
    }
    std::ostringstream s;
    s << result.frames.size() << (result.frames.size() == 1 ? " frame: " : " frames: ") << counts[0]
      << " pass, " << counts[1] << " warn, " << counts[2] << " fail, " << counts[3] << " mismatch, "
      << counts[4] << " unreadable";
    if (missing) s << " (" << missing << " missing)";
    s << " -> " << upper(toString(result.verdict()));
    return s.str();
}

void writeHtmlReport(const DiffResult& result, const fs::path& file,
                     const HtmlReportOptions& options) {
    const Thresholds& t = result.thresholds;
    // Failures first (worst verdict first), then by name.
    std::vector<std::size_t> order(result.frames.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return result.frames[a].verdict > result.frames[b].verdict;
    });

    std::ostringstream out;
    const std::string verdict = toString(result.verdict());
    out << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>"
        << escapeHtml(options.title) << " - " << upper(verdict.c_str()) << "</title>\n"
        << "<script>window.vitreoErrors = []; window.addEventListener('error', function (e) { "
           "window.vitreoErrors.push(String(e.message || (e.target && e.target.tagName) || "
           "e.type)); }, true);</script>\n"
        << "<style>" << kStyle << "</style></head>\n<body>\n";
    out << "<h1>" << escapeHtml(options.title) << " <span class=\"badge v-" << verdict << "\">"
        << upper(verdict.c_str()) << "</span></h1>\n";
    out << "<p>reference <code>" << escapeHtml(result.reference.string()) << "</code>, new <code>"
        << escapeHtml(result.test.string()) << "</code><br>" << escapeHtml(overallLine(result))
        << "<br>thresholds: fail " << num(t.fail) << " (" << num(t.failPercent)
        << "% of pixels allowed), hard fail " << num(t.hardFail) << ", warn " << num(t.warn) << " ("
        << num(t.warnPercent) << "%), hard warn " << num(t.hardWarn)
        << "; errors in channel values normalised to [0, 1]. Hover a reference image or press "
           "F to flip between reference and new.</p>\n";
    out << "<div id=\"vitreo-status\" data-state=\"loading\">loading...</div>\n";

    out << "<table class=\"summary\"><tr><th>frame</th><th>verdict</th><th>max</th><th>mean</th>"
           "<th>RMS</th><th>PSNR</th><th>SSIM</th><th>FLIP</th><th>fail %</th></tr>\n";
    for (std::size_t i : order) {
        const FrameResult& f = result.frames[i];
        out << "<tr><td><a href=\"#frame-" << i << "\">" << escapeHtml(f.name)
            << "</a></td><td><span class=\"badge v-" << toString(f.verdict) << "\">"
            << toString(f.verdict) << "</span></td>";
        if (f.metrics) {
            const Metrics& m = *f.metrics;
            for (double v :
                 {m.maxError, m.meanError, m.rmsError, m.psnr, m.ssim, m.flip, m.failPercent()})
                out << "<td class=\"n\">" << num(v, 4) << "</td>";
        } else {
            out << "<td colspan=\"7\">" << escapeHtml(f.message) << "</td>";
        }
        out << "</tr>\n";
    }
    out << "</table>\n";

    for (std::size_t i : order) {
        const FrameResult& f = result.frames[i];
        out << "<section class=\"frame\" id=\"frame-" << i << "\" data-verdict=\""
            << toString(f.verdict) << "\">\n<h2><span class=\"badge v-" << toString(f.verdict)
            << "\">" << upper(toString(f.verdict)) << "</span> " << escapeHtml(f.name);
        if (!f.reference.empty() && !f.test.empty())
            out << " <button class=\"flip\" type=\"button\">flip reference / new</button>";
        out << "</h2>\n";
        if (!f.message.empty()) out << "<p class=\"message\">" << escapeHtml(f.message) << "</p>\n";
        if (f.metrics) {
            out << "<table class=\"metrics\">";
            metricsRows(out, f, t);
            out << "</table>\n";
        }
        const bool both = !f.reference.empty() && !f.test.empty();
        out << "<div class=\"images\">";
        imagePane(out, f.reference, "reference", both);
        imagePane(out, f.test, "new", both);
        std::vector<unsigned char> diffPng = f.diffPng;
        if (diffPng.empty() && !f.diffImage.empty()) readBytes(f.diffImage, diffPng);
        if (!diffPng.empty())
            out << "<figure><img alt=\"diff\" src=\"" << dataUri(diffPng)
                << "\"><figcaption>difference</figcaption></figure>";
        out << "</div>\n</section>\n";
    }
    out << "<script>" << kScript << "</script>\n</body></html>\n";
    const std::string page = out.str();
    writeFileAtomically(
        file, std::span(reinterpret_cast<const unsigned char*>(page.data()), page.size()));
}

}  // namespace vitreo::diff
