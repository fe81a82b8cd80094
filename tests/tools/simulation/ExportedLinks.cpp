#include "ExportedLinks.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <regex>
#include <stdexcept>

namespace vitreo::test {

namespace {

constexpr int kRamp = 256;
constexpr double kTolerance = 1e-4;

struct Limits {
    double lo, hi, shear;
};

// The scene's materials as the link rule sees them, by exported material index.
std::vector<Limits> limitsOf(const Scene& scene) {
    const MaterialSpec& r = scene.vitreous.rigid;
    const MaterialSpec& s = scene.vitreous.soft;
    std::vector<Limits> out;
    for (int l = 0; l < kRamp; ++l) {
        // The ramp's levels as floats, the way a float table holds them.
        const float t = float(l) / float(kRamp - 1);
        auto mix = [t](double a, double b) { return double((1.0f - t) * float(a) + t * float(b)); };
        out.push_back(
            {mix(r.minDist, s.minDist), mix(r.maxDist, s.maxDist), mix(r.maxShear, s.maxShear)});
    }
    for (const MaterialSpec& m : scene.vitreous.materials)
        out.push_back(
            {double(float(m.minDist)), double(float(m.maxDist)), double(float(m.maxShear))});
    return out;
}

long metaLong(const openvdb::MetaMap& meta, const std::string& key) {
    const auto m = meta[key];
    if (auto i = openvdb::DynamicPtrCast<const openvdb::Int64Metadata>(m)) return long(i->value());
    if (auto i = openvdb::DynamicPtrCast<const openvdb::Int32Metadata>(m)) return long(i->value());
    return -1;
}

}  // namespace

std::vector<FrameLinks> checkExportedLinks(const Scene& scene, const std::filesystem::path& cache) {
    openvdb::initialize();
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(cache))
        if (std::regex_match(entry.path().filename().string(), std::regex(R"(frame_\d{4}\.vdb)")))
            files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    const std::vector<Limits> limits = limitsOf(scene);
    int membrane = -1;
    for (std::size_t i = 0; i < scene.vitreous.materials.size(); ++i)
        if (scene.vitreous.materials[i].name == "membrane") membrane = kRamp + int(i);
    std::vector<FrameLinks> frames;
    for (const auto& path : files) {
        openvdb::io::File file(path.string());
        file.open();
        const openvdb::MetaMap::Ptr meta = file.getMetadata();
        auto material = openvdb::gridPtrCast<openvdb::Int32Grid>(file.readGrid("material"));
        auto disp = openvdb::gridPtrCast<openvdb::Vec3fGrid>(file.readGrid("displacement"));
        auto density = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
        openvdb::Int32Grid::Ptr torn;
        if (file.hasGrid("torn"))
            torn = openvdb::gridPtrCast<openvdb::Int32Grid>(file.readGrid("torn"));
        file.close();
        if (!material || !disp || !density || !torn)
            throw std::runtime_error(path.string() + ": lacks a grid of the cache's types");
        const double voxel = material->voxelSize()[0];
        FrameLinks out;
        out.frame = int(frames.size());
        auto matAcc = material->getConstAccessor();
        auto dispAcc = disp->getConstAccessor();
        auto tornAcc = torn->getConstAccessor();
        for (auto it = material->cbeginValueOn(); it; ++it) {
            ++out.elements;
            const openvdb::Coord a = it.getCoord();
            const int ma = *it;
            const openvdb::Vec3d da = openvdb::Vec3d(dispAcc.getValue(a)) / voxel;
            const int tornA = tornAcc.getValue(a);
            if (ma == membrane) {
                ++out.membraneElements;
                out.membraneMeanDzMm += da[2] * voxel;
            }
            for (int axis = 0; axis < 3; ++axis) {
                openvdb::Coord b = a;
                b[axis] += 1;
                int mb;
                if (!matAcc.probeValue(b, mb)) continue;
                const int tornB = tornAcc.getValue(b);
                const bool ab = (tornA >> (2 * axis)) & 1, ba = (tornB >> (2 * axis + 1)) & 1;
                if (ab != ba) ++out.asymmetricTorn;
                if (ab || ba) {
                    ++out.tornPresent;
                    if (ma == membrane && mb == membrane) ++out.membraneTorn;
                    continue;
                }
                ++out.links;
                const Limits& la = limits.at(std::size_t(ma));
                const Limits& lb = limits.at(std::size_t(mb));
                const double lo = (la.lo + lb.lo) / 2, hi = (la.hi + lb.hi) / 2;
                const double shear = (la.shear + lb.shear) / 2;
                openvdb::Vec3d offset = openvdb::Vec3d(dispAcc.getValue(b)) / voxel - da;
                offset[axis] += 1.0;
                double excess = 0;
                for (int c = 0; c < 3; ++c) {
                    const double e = c == axis ? std::max(lo - offset[c], offset[c] - hi)
                                               : std::fabs(offset[c]) - shear;
                    excess = std::max(excess, e);
                }
                out.worst = std::max(out.worst, excess);
                if (excess > kTolerance) ++out.violated;
            }
        }
        for (auto it = torn->cbeginValueOn(); it; ++it)
            if (*it == 0 || !matAcc.isValueOn(it.getCoord())) ++out.asymmetricTorn;
        if (out.membraneElements) out.membraneMeanDzMm /= double(out.membraneElements);
        double sum = 0;
        for (auto it = density->cbeginValueOn(); it; ++it) sum += *it;
        out.mass = sum * voxel * voxel * voxel;
        out.metaViolated = metaLong(*meta, "vitreo_violated_links");
        out.metaTorn = metaLong(*meta, "vitreo_torn_links");
        out.metaTornTotal = metaLong(*meta, "vitreo_torn_links_total");
        out.metaCut = metaLong(*meta, "vitreo_cut");
        out.metaElements = metaLong(*meta, "vitreo_elements");
        frames.push_back(out);
    }
    return frames;
}

std::vector<std::string> linkFailures(const std::vector<FrameLinks>& frames) {
    std::vector<std::string> fails;
    char line[256];
    auto fail = [&](const FrameLinks& f, const char* what, double a, double b) {
        std::snprintf(line, sizeof line, "frame %d: %s (%g, %g)", f.frame, what, a, b);
        fails.push_back(line);
    };
    if (frames.empty()) fails.push_back("no frames");
    long cutsSoFar = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const FrameLinks& f = frames[i];
        if (f.violated)
            fail(f, "links outside their limits (count, worst voxels)", double(f.violated),
                 f.worst);
        if (f.metaViolated != 0)
            fail(f, "metadata violated_links not 0", double(f.metaViolated), 0);
        if (f.asymmetricTorn)
            fail(f, "torn masks not symmetric or not where non-zero", double(f.asymmetricTorn), 0);
        if (f.metaElements != f.elements)
            fail(f, "metadata elements against the material grid", double(f.metaElements),
                 double(f.elements));
        if (f.metaTornTotal < f.tornPresent)
            fail(f, "torn_links_total below the torn links in the masks", double(f.metaTornTotal),
                 double(f.tornPresent));
        if (i > 0) {
            const FrameLinks& p = frames[i - 1];
            const long cut = p.elements - f.elements;
            cutsSoFar += cut;
            if (f.metaCut != cut)
                fail(f, "metadata cut against the elements that went", double(f.metaCut),
                     double(cut));
            if (f.metaTorn != f.metaTornTotal - p.metaTornTotal)
                fail(f, "torn_links against the totals", double(f.metaTorn),
                     double(f.metaTornTotal - p.metaTornTotal));
            if (cut == 0 && std::fabs(f.mass - p.mass) > 1e-6 * p.mass)
                fail(f, "mass changed without a cut", f.mass, p.mass);
            if (f.mass > p.mass * (1 + 1e-6)) fail(f, "mass grew", f.mass, p.mass);
            // Without any cut so far every torn link is between present elements.
            if (cutsSoFar == 0 && f.metaTornTotal != f.tornPresent)
                fail(f, "torn_links_total against the masks", double(f.metaTornTotal),
                     double(f.tornPresent));
        } else if (f.metaTorn != f.metaTornTotal) {
            fail(f, "first frame's torn_links against its total", double(f.metaTorn),
                 double(f.metaTornTotal));
        }
    }
    return fails;
}

}  // namespace vitreo::test
