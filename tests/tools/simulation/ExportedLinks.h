// An outside check of a `vitreo simulate` cache: every frame's .vdb read through OpenVDB and
// every face link still present tested against the link rule of core/Material.h with limits
// rebuilt from the scene's material settings here, not with the solver's code: the density
// ramp has 256 levels from `rigid` (level 0) to `soft` (level 255), explicit materials follow
// it; each element contributes half of a link's limits. Also the `torn` masks (symmetric,
// only where non-zero), mass against cuts, and the frames' metadata counts.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tools/scene/Scene.h"

namespace vitreo::test {

struct FrameLinks {
    int frame = 0;
    long elements = 0;
    long links = 0;           // present links (not torn)
    long violated = 0;        // present links outside their hard limits by more than 1e-4
    double worst = 0;         // largest excess, voxels
    long tornPresent = 0;     // torn links between two present elements, from the masks
    long asymmetricTorn = 0;  // torn bits set on one element of a present pair only
    long membraneTorn = 0;    // torn links between two elements of material `membrane`
    double mass = 0;          // density sum times voxel volume
    long membraneElements = 0;
    double membraneMeanDzMm = 0;  // mean z displacement of the membrane's elements
    // From the frame's metadata (-1 when absent).
    long metaViolated = -1, metaTorn = -1, metaTornTotal = -1, metaCut = -1, metaElements = -1;
};

/// Reads every frame_NNNN.vdb of `cache` in order. Throws std::runtime_error on a file that
/// lacks the grids.
std::vector<FrameLinks> checkExportedLinks(const Scene& scene, const std::filesystem::path& cache);

/// Failures of the frames against what `simulate` promises (one line each; none: all hold).
std::vector<std::string> linkFailures(const std::vector<FrameLinks>& frames);

}  // namespace vitreo::test
