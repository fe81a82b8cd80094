#include "tools/scene/FrameCache.h"

#include <openvdb/io/File.h>

#include <algorithm>
#include <cstdio>

#include "core/Error.h"
#include "tools/common/AtomicFile.h"
#include "tools/scene/SceneJson.h"

namespace vitreo {

namespace fs = std::filesystem;

fs::path cacheFramePath(const fs::path& cache, int frame) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.vdb", frame);
    return cache / name;
}

void writeCacheFrame(const fs::path& cache, const FrameState& state,
                     const openvdb::GridPtrVec& grids) {
    openvdb::MetaMap meta;
    meta.insertMeta("vitreo_frame", openvdb::Int32Metadata(state.frame));
    meta.insertMeta("vitreo_time_s", openvdb::DoubleMetadata(state.timeS));
    meta.insertMeta("vitreo_sim_ms", openvdb::DoubleMetadata(state.simMs));
    meta.insertMeta("vitreo_elements", openvdb::Int64Metadata(int64_t(state.elements)));
    meta.insertMeta("vitreo_cut", openvdb::Int64Metadata(int64_t(state.cut)));
    meta.insertMeta("vitreo_sponsors", openvdb::Int64Metadata(int64_t(state.sponsors)));
    meta.insertMeta("vitreo_violated_links", openvdb::Int64Metadata(int64_t(state.violatedLinks)));
    meta.insertMeta("vitreo_torn_links", openvdb::Int64Metadata(int64_t(state.tornLinks)));
    meta.insertMeta("vitreo_torn_links_total",
                    openvdb::Int64Metadata(int64_t(state.tornLinksTotal)));
    meta.insertMeta("vitreo_contact_ms", openvdb::DoubleMetadata(state.contactMs));
    meta.insertMeta("vitreo_solve_ms", openvdb::DoubleMetadata(state.solveMs));
    meta.insertMeta("vitreo_relax_ms", openvdb::DoubleMetadata(state.relaxMs));
    meta.insertMeta("vitreo_export_ms", openvdb::DoubleMetadata(state.exportMs));
    for (std::size_t i = 0; i < state.poses.size(); ++i) {
        const PoseKey& p = state.poses[i];
        meta.insertMeta(
            "instrument_" + std::to_string(i) + "_tip_mm",
            openvdb::Vec3DMetadata(openvdb::Vec3d(p.tipMm.x(), p.tipMm.y(), p.tipMm.z())));
        meta.insertMeta("instrument_" + std::to_string(i) + "_direction",
                        openvdb::Vec3DMetadata(
                            openvdb::Vec3d(p.direction.x(), p.direction.y(), p.direction.z())));
    }
    const fs::path target = cacheFramePath(cache, state.frame);
    writeAtomically(target, [&](const fs::path& tmp) {
        try {
            openvdb::io::File file(tmp.string());
            file.write(grids, meta);
            file.close();
        } catch (const openvdb::Exception& e) {
            throw IoError(target.string() + ": cannot write the cache frame: " + e.what());
        } catch (const std::ios_base::failure& e) {
            throw IoError(target.string() + ": cannot write the cache frame: " + e.what());
        }
    });
}

void checkCacheFrames(const fs::path& cache, int first, int last) {
    std::error_code ec;
    for (int f = first; f <= last; ++f)
        if (!fs::is_regular_file(cacheFramePath(cache, f), ec))
            throw IoError(cacheFramePath(cache, f).string() +
                          ": cached frame missing (run vitreo simulate first)");
}

openvdb::FloatGrid::Ptr readCacheFrame(const fs::path& cache, int frame,
                                       std::size_t instrumentCount, FrameState& state) {
    checkCacheFrames(cache, frame, frame);
    const fs::path path = cacheFramePath(cache, frame);
    openvdb::initialize();
    try {
        openvdb::io::File file(path.string());
        file.open();
        openvdb::MetaMap::Ptr meta = file.getMetadata();
        auto density = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
        file.close();
        if (!density) throw InputError(path.string() + ": grid 'density' is not a float grid");
        state.frame = frame;
        state.timeS = meta->metaValue<double>("vitreo_time_s");
        state.simMs = meta->metaValue<double>("vitreo_sim_ms");
        state.elements = std::size_t(meta->metaValue<int64_t>("vitreo_elements"));
        state.cut = std::size_t(meta->metaValue<int64_t>("vitreo_cut"));
        state.sponsors = std::size_t(meta->metaValue<int64_t>("vitreo_sponsors"));
        // A cache without these keys reads them as zero.
        const auto number = [&](const char* key) {
            const auto m = (*meta)[key];
            if (auto d = openvdb::DynamicPtrCast<openvdb::DoubleMetadata>(m)) return d->value();
            if (auto i = openvdb::DynamicPtrCast<openvdb::Int64Metadata>(m))
                return double(i->value());
            return 0.0;
        };
        state.violatedLinks = std::size_t(std::clamp(number("vitreo_violated_links"), 0.0, 1e15));
        state.tornLinks = std::size_t(std::clamp(number("vitreo_torn_links"), 0.0, 1e15));
        state.tornLinksTotal =
            std::size_t(std::clamp(number("vitreo_torn_links_total"), 0.0, 1e15));
        state.contactMs = number("vitreo_contact_ms");
        state.solveMs = number("vitreo_solve_ms");
        state.relaxMs = number("vitreo_relax_ms");
        state.exportMs = number("vitreo_export_ms");
        state.poses.assign(instrumentCount, PoseKey{});
        for (std::size_t i = 0; i < instrumentCount; ++i) {
            const auto tip =
                meta->metaValue<openvdb::Vec3d>("instrument_" + std::to_string(i) + "_tip_mm");
            const auto dir =
                meta->metaValue<openvdb::Vec3d>("instrument_" + std::to_string(i) + "_direction");
            state.poses[i].timeS = state.timeS;
            state.poses[i].tipMm = Eigen::Vector3d(tip.x(), tip.y(), tip.z());
            state.poses[i].direction = Eigen::Vector3d(dir.x(), dir.y(), dir.z());
        }
        return density;
    } catch (const openvdb::Exception& e) {
        throw InputError(path.string() + ": corrupt cache frame: " + e.what());
    }
}

nlohmann::json frameSummaryJson(const FrameState& state) {
    return {{"frame", state.frame},
            {"sim_ms", state.simMs},
            {"contact_ms", state.contactMs},
            {"solve_ms", state.solveMs},
            {"relax_ms", state.relaxMs},
            {"export_ms", state.exportMs},
            {"violated_links", state.violatedLinks},
            {"torn_links", state.tornLinks},
            {"torn_links_total", state.tornLinksTotal},
            {"elements", state.elements},
            {"cut", state.cut},
            {"sponsors", state.sponsors}};
}

void writeCacheInfo(const fs::path& cache, const CacheInfo& info) {
    nlohmann::json j{{"format", "vitreo-cache"},
                     {"version", 1},
                     {"scene", fs::absolute(info.scene).lexically_normal().string()},
                     {"frames", info.frames}};
    writeTextAtomically(cache / "cache.json", j.dump(2) + "\n");
}

CacheInfo readCacheInfo(const fs::path& cache) {
    const fs::path file = cache / "cache.json";
    if (!fs::exists(file))
        throw IoError(file.string() + ": not a vitreo cache (run vitreo simulate SCENE -o " +
                      cache.string() + ")");
    const nlohmann::json doc = parseJsonFile(file);
    JsonObject root(doc, file.string(), "");
    root.string("format", std::nullopt, {"vitreo-cache"});
    root.integer("version", std::nullopt, 1, 1);
    CacheInfo info;
    info.scene = root.string("scene", std::nullopt);
    info.frames = root.integer("frames", std::nullopt, 1, 1 << 24);
    root.finish();
    return info;
}

}  // namespace vitreo
