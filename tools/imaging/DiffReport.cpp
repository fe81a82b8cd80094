// JSON, text and HTML reports of image comparisons. The page around the generated body is
// tools/imaging/assets/report.html, with report.css and report.js beside it (embedded at build
// time; their bytes are the page's). The script's flip: the first two panes of a frame exchange
// their images (and captions), so the first pane alternates between reference and new in place;
// hover flips while the pointer is over it, the button (or the F key, for every frame) toggles.
#include "tools/imaging/DiffReport.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <sstream>

#include "core/Error.h"
#include "tools/common/AtomicFile.h"
#include "tools/common/ReadFile.h"
#include "tools/imaging/impl/ReportAssets.h"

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

// The file's bytes, or none when it cannot be read (the page then says so).
std::vector<unsigned char> bytesOrNone(const fs::path& file) {
    try {
        return readFileBytes(file);
    } catch (const IoError&) {
        return {};
    }
}

std::string dataUri(const std::vector<unsigned char>& png) {
    return "data:image/png;base64," + base64(png);
}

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
    const std::vector<unsigned char> bytes =
        file.empty() ? std::vector<unsigned char>() : bytesOrNone(file);
    out << "<figure" << (flippable ? " class=\"flippable\"" : "") << ">";
    if (!bytes.empty())
        out << "<img alt=\"" << escapeHtml(label) << "\" src=\"" << dataUri(bytes) << "\">";
    else
        out << "<div class=\"missing\">" << (file.empty() ? "missing" : "unreadable") << "</div>";
    out << "<figcaption><span class=\"label\">" << escapeHtml(label)
        << "</span></figcaption></figure>";
}

void pageHeading(std::ostream& out, const DiffResult& result, const HtmlReportOptions& options) {
    const Thresholds& t = result.thresholds;
    const std::string verdict = toString(result.verdict());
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
}

void summaryTable(std::ostream& out, const DiffResult& result,
                  const std::vector<std::size_t>& order) {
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
}

// Frame `i`: its verdict, message, metrics and the reference, new and diff images.
void frameSection(std::ostream& out, const FrameResult& f, std::size_t i, const Thresholds& t) {
    out << "<section class=\"frame\" id=\"frame-" << i << "\" data-verdict=\""
        << toString(f.verdict) << "\">\n<h2><span class=\"badge v-" << toString(f.verdict) << "\">"
        << upper(toString(f.verdict)) << "</span> " << escapeHtml(f.name);
    const bool both = !f.reference.empty() && !f.test.empty();
    if (both) out << " <button class=\"flip\" type=\"button\">flip reference / new</button>";
    out << "</h2>\n";
    if (!f.message.empty()) out << "<p class=\"message\">" << escapeHtml(f.message) << "</p>\n";
    if (f.metrics) {
        out << "<table class=\"metrics\">";
        metricsRows(out, f, t);
        out << "</table>\n";
    }
    out << "<div class=\"images\">";
    imagePane(out, f.reference, "reference", both);
    imagePane(out, f.test, "new", both);
    const std::vector<unsigned char> diffPng =
        !f.diffPng.empty() || f.diffImage.empty() ? f.diffPng : bytesOrNone(f.diffImage);
    if (!diffPng.empty())
        out << "<figure><img alt=\"diff\" src=\"" << dataUri(diffPng)
            << "\"><figcaption>difference</figcaption></figure>";
    out << "</div>\n</section>\n";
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
    // Failures first (worst verdict first), then by name.
    std::vector<std::size_t> order(result.frames.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return result.frames[a].verdict > result.frames[b].verdict;
    });
    std::ostringstream body;
    pageHeading(body, result, options);
    summaryTable(body, result, order);
    for (std::size_t i : order) frameSection(body, result.frames[i], i, result.thresholds);

    const std::string title = escapeHtml(options.title) + " - " + upper(toString(result.verdict()));
    const std::string bodyText = body.str();
    const std::string page = impl::fillTemplate(impl::reportAsset("report.html"),
                                                {{"title", title},
                                                 {"style", impl::reportAsset("report.css")},
                                                 {"body", bodyText},
                                                 {"script", impl::reportAsset("report.js")}});
    if (file.has_parent_path()) prepareOutputFolder(file.parent_path());
    writeTextAtomically(file, page);
}

}  // namespace vitreo::diff
