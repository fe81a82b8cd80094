// The simulation cache of `vitreo simulate`: CACHE/frame_0000.vdb ... holding the `density`,
// `displacement` and `material` grids of each frame plus the instrument poses (file metadata),
// and CACHE/cache.json naming the scene, so `vitreo render --cache` can render any range of
// frames in any process.
#pragma once

#include "core/VdbGrids.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tools/scene/Vitrectomy.h"

namespace vitreo {

struct CacheInfo {
    std::filesystem::path scene;  // absolute path of the scene file
    int frames = 0;
};

std::filesystem::path cacheFramePath(const std::filesystem::path& cache, int frame);

/// Writes one frame atomically (temporary name, then rename).
void writeCacheFrame(const std::filesystem::path& cache, const FrameState& state,
                     const openvdb::GridPtrVec& grids);
/// Throws IoError naming the first frame of first..last that the cache lacks: a render from it
/// finds a short cache before it writes anything.
void checkCacheFrames(const std::filesystem::path& cache, int first, int last);
/// Reads the density grid and the poses of one frame. Throws IoError/InputError naming the file.
openvdb::FloatGrid::Ptr readCacheFrame(const std::filesystem::path& cache, int frame,
                                       std::size_t instrumentCount, FrameState& state);

/// A frame's simulation figures as they appear per frame in `summary.json` (render and
/// simulate): frame, sim_ms and its parts, violated_links, torn_links, torn_links_total,
/// elements, cut, sponsors.
nlohmann::json frameSummaryJson(const FrameState& state);

void writeCacheInfo(const std::filesystem::path& cache, const CacheInfo& info);
CacheInfo readCacheInfo(const std::filesystem::path& cache);

}  // namespace vitreo
