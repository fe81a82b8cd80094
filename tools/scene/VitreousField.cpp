#include "tools/scene/VitreousField.h"

#include <openvdb/io/File.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/Error.h"
#include "tools/common/MemoryBudget.h"
#include "tools/common/ReadFile.h"
#include "tools/imaging/ImageFile.h"
#include "tools/scene/VolumeFromGrid.h"

namespace vitreo {

namespace {

// Retina plus choroid under the sclera (0.1-0.25 mm and about 0.3 mm, scenes/README.md).
constexpr double kRetinaChoroidMm = 0.3;
// Posterior lens surface: 7.2 mm behind the corneal apex (scenes/README.md), measured from the
// centre.
constexpr double kLensBackBehindApexMm = 7.2;
constexpr double kLensRadiusMm = 4.75;
// Memory a lattice element costs through the whole pipeline (grids, lattice, render upload).
constexpr double kBytesPerElement = 200;

// A smooth deterministic pattern for the fibrous texture of the gel (collagen fibres run
// anterior-posterior): a few sines, no random state, so every run gives the same bytes.
double fibres(const Eigen::Vector3d& p) {
    return 0.5 +
           0.25 * std::sin(2.1 * p.x() + 0.7 * std::sin(0.9 * p.z())) *
               std::sin(1.7 * p.y() + 0.5 * std::sin(1.3 * p.z())) +
           0.25 * std::sin(0.8 * p.x() + 1.1 * p.y() + 0.4 * p.z());
}

// Refuses, before anything is voxelised, a lattice of `elements` that would not fit in the
// memory budget.
void checkLatticeFits(double elements, const std::string& where, const std::string& remedy) {
    char what[64];
    std::snprintf(what, sizeof what, "a lattice of %.3g elements", elements);
    checkMemoryNeed(elements * kBytesPerElement, where, what, remedy);
}

}  // namespace

double retinaRadiusMm(const EyeSpec& eye) {
    return eye.globeDiameterMm / 2 - eye.scleraThicknessMm - kRetinaChoroidMm;
}

VitreousGrids buildVitreous(const Scene& scene) {
    const VitreousSpec& v = scene.vitreous;
    const double h = v.spacingMm;
    const std::string where = scene.file.string() + ": /vitreous/spacing_mm";
    openvdb::initialize();
    VitreousGrids out;
    out.density = openvdb::FloatGrid::create(0.0f);
    out.density->setName("density");
    out.density->setGridClass(openvdb::GRID_FOG_VOLUME);
    out.density->setTransform(openvdb::math::Transform::createLinearTransform(h));
    out.material = openvdb::Int32Grid::create(-1);
    out.material->setName("material");
    out.material->setTransform(out.density->transform().copy());
    out.pinned = openvdb::BoolGrid::create(false);
    out.pinned->setName("pinned");
    out.pinned->setTransform(out.density->transform().copy());

    if (v.source == VitreousSpec::Source::Vdb) {
        try {
            out.density = readFloatGrid(v.file.string(), v.gridName);
        } catch (const Error& e) {
            throw InputError(scene.file.string() + ": /vitreous/file: " + e.what());
        }
        // Every active voxel becomes an element, those of tiles too: one tile can stand for
        // millions of them in a file of a few bytes.
        const std::string where =
            scene.file.string() + ": /vitreous/file (" + v.file.string() + ")";
        checkLatticeFits(double(out.density->activeVoxelCount()), where,
                         "use a grid with fewer active voxels");
        // The renderer copies the active bounding box densely: two voxels far apart are a
        // lattice of two elements and a box of any size.
        checkDenseCopyFits(out.density->evalActiveVoxelBoundingBox(), where);
        return out;
    }

    if (v.source == VitreousSpec::Source::Image) {
        // The paper's 2D demonstration: one element per pixel, gray = density (white soft).
        cv::Mat gray;
        try {
            gray = decodeImage8(readFileBytes(v.file), v.file.string(), 1);
        } catch (const IoError& e) {
            throw InputError(scene.file.string() + ": /vitreous/file: " + e.what());
        }
        auto acc = out.density->getAccessor();
        for (int y = 0; y < gray.rows; ++y)
            for (int x = 0; x < gray.cols; ++x)
                acc.setValue(openvdb::Coord(x - gray.cols / 2, gray.rows / 2 - y, 0),
                             std::max(1e-3f, gray.at<uint8_t>(y, x) / 255.0f));
        return out;
    }

    const double radius = retinaRadiusMm(scene.eye);
    const double apexZ = scene.eye.globeDiameterMm / 2;
    const double lensBackZ = apexZ - kLensBackBehindApexMm;
    const int n = static_cast<int>(std::ceil(radius / h)) + 1;
    // Refuse before allocating: a sphere of this radius holds about 4/3 pi n^3 elements.
    const double elements = 4.0 / 3.0 * M_PI * std::pow(radius / h, 3);
    checkLatticeFits(elements, where, "use a larger spacing");

    auto dAcc = out.density->getAccessor();
    auto mAcc = out.material->getAccessor();
    auto pAcc = out.pinned->getAccessor();
    const Eigen::Vector3d opticDisc =
        Eigen::Vector3d(std::sin(0.26), 0.0, -std::cos(0.26)) * radius;  // 15 deg nasal
    for (int k = -n; k <= n; ++k)
        for (int j = -n; j <= n; ++j)
            for (int i = -n; i <= n; ++i) {
                const Eigen::Vector3d p(i * h, j * h, k * h);
                const double r = p.norm();
                if (r > radius) continue;
                // The lens sits in the patellar fossa: a spherical dent in the anterior gel.
                const double rxy = std::hypot(p.x(), p.y());
                double front = lensBackZ;
                if (rxy < kLensRadiusMm)
                    front -= 1.2 * (1 - (rxy / kLensRadiusMm) * (rxy / kLensRadiusMm));
                if (p.z() > front) continue;
                const double depth = std::min(radius - r, front - p.z());  // below the surface
                double d = v.coreDensity;
                if (depth < v.cortexThicknessMm)
                    d = v.cortexDensity + (v.coreDensity - v.cortexDensity) *
                                              (depth / std::max(v.cortexThicknessMm, 1e-9));
                if (p.z() < 0 && radius - r < v.hyaloidThicknessMm) d = v.hyaloidDensity;
                d *= 0.8 + 0.4 * fibres(p);
                int material = -1;
                for (const GelRegion& g : v.regions) {
                    bool inside;
                    if (g.shape == GelRegion::Shape::Sphere) {
                        inside = (p - g.centerMm).norm() <= g.radiusMm;
                    } else {
                        const Eigen::Vector3d q = p - g.centerMm;
                        const double along = q.dot(g.normal);
                        inside = std::abs(along) <= g.thicknessMm / 2 &&
                                 (q - along * g.normal).norm() <= g.radiusMm;
                    }
                    if (!inside) continue;
                    d = g.density;
                    if (!g.material.empty())
                        for (std::size_t m = 0; m < v.materials.size(); ++m)
                            if (v.materials[m].name == g.material) material = int(m);
                }
                const openvdb::Coord c(i, j, k);
                dAcc.setValue(c, float(std::clamp(d, 1e-3, 1.0)));
                if (material >= 0) mAcc.setValue(c, material);
                // Anchors (scenes/README.md): the vitreous base around the ora serrata, and the
                // disc.
                const bool base =
                    radius - r < v.anchorBaseWidthMm && p.z() > front - 2.0 && p.z() > 0.3 * radius;
                const bool disc = (p - opticDisc).norm() < v.anchorDiscRadiusMm;
                if (base || disc) pAcc.setValue(c, true);
            }
    out.density->pruneGrid();
    return out;
}

}  // namespace vitreo
