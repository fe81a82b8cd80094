#include "tools/scene/Vitrectomy.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "core/ChainMail.h"
#include "core/Cutting.h"
#include "core/GridExport.h"
#include "core/GridImport.h"
#include "core/Relaxation.h"
#include "tools/scene/VitreousField.h"

namespace vitreo {

namespace {

constexpr int kRampLevels = 256;

core::Material toCore(const MaterialSpec& m) {
    core::Material c;
    for (int a = 0; a < 3; ++a) {
        c.minDist[a] = float(m.minDist);
        c.maxDist[a] = float(m.maxDist);
        c.maxShear[a] = float(m.maxShear);
        c.eqMinDist[a] = float(m.eqMinDist);
        c.eqMaxDist[a] = float(m.eqMaxDist);
        c.eqMaxShear[a] = float(m.eqMaxShear);
    }
    return c;
}

double msBetween(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
}

core::Vec3f toIndex(const Eigen::Vector3d& mm, double spacing) {
    return {float(mm.x() / spacing), float(mm.y() / spacing), float(mm.z() / spacing)};
}

Eigen::Vector3f toEigen(const core::Vec3f& v) {
    return {v[0], v[1], v[2]};
}

// The vitrector's port (index space): on the shaft's surface, port_offset_mm behind the tip,
// on the side facing the posterior pole (-z), where the surgeon turns it to cut gel.
Eigen::Vector3f portCentre(const InstrumentSpec& t, const PoseKey& pose, double spacing) {
    const Eigen::Vector3f tip = toEigen(toIndex(pose.tipMm, spacing));
    const Eigen::Vector3f axis = pose.direction.cast<float>().normalized();
    Eigen::Vector3f side = -Eigen::Vector3f::UnitZ() - axis * (-axis.z());
    if (side.norm() < 1e-3f) side = axis.unitOrthogonal();
    return tip - axis * float(t.portOffsetMm / spacing) +
           side.normalized() * float(t.gaugeMm / 2 / spacing);
}

}  // namespace

std::vector<PoseKey> posesAt(const Scene& scene, double timeS) {
    std::vector<PoseKey> poses;
    for (const InstrumentSpec& t : scene.instruments) poses.push_back(poseAt(t.keys, timeS));
    return poses;
}

struct Vitrectomy::State {
    const Scene& scene;
    VitreousGrids rest;
    core::Lattice lattice;
    core::ChainMailSolver solver;
    int frame = -1;
    std::vector<double> cutsDone;     // per instrument: vitrector cuts so far
    openvdb::FloatGrid::Ptr density;  // of the last frame

    explicit State(const Scene& s) : scene(s) {}

    void reset() {
        rest = buildVitreous(scene);
        // Materials: the density ramp (denser gel is stiffer: Fig. 6 with density as the gray
        // value) at [0, 256), then the scene's explicit materials.
        core::MaterialTable table = core::MaterialTable::linearRamp(
            toCore(scene.vitreous.rigid), toCore(scene.vitreous.soft), kRampLevels);
        for (const MaterialSpec& m : scene.vitreous.materials) table.add(toCore(m));
        // Explicit region materials follow the ramp in the table; elsewhere the density picks a
        // ramp level (denser is stiffer).
        openvdb::Int32Grid::Ptr explicitMaterial = rest.material->deepCopy();
        for (auto it = explicitMaterial->beginValueOn(); it; ++it) it.setValue(kRampLevels + *it);
        lattice = core::latticeFromGrid(*rest.density, table, explicitMaterial.get());
        // Anchors: the vitreous base and the optic disc hold the gel (scenes/README.md).
        auto pinnedAcc = rest.pinned->getConstAccessor();
        for (size_t e = 0; e < lattice.size(); ++e) {
            const core::Coord3& c = lattice.restCoord(e);
            if (pinnedAcc.isValueOn(openvdb::Coord(c[0], c[1], c[2]))) lattice.setPinned(e, true);
        }
        frame = -1;
        cutsDone.assign(scene.instruments.size(), 0.0);
        density = nullptr;
    }

    // One frame; with `exportState`, also its density and link count (frames only passed
    // through on the way to a later one skip them).
    FrameState step(int f, bool exportState) {
        const auto t0 = std::chrono::steady_clock::now();
        FrameState out;
        out.frame = f;
        out.timeS = f / scene.fps;
        out.poses = posesAt(scene, out.timeS);
        const double h = scene.vitreous.spacingMm;

        // 1. Instruments push the gel out of their shafts. Sponsors keyed by element so an
        //    element caught by two instruments gets one target (the first instrument's).
        std::map<uint32_t, core::Vec3f> sponsors;
        std::vector<uint32_t> toCut;
        for (std::size_t i = 0; i < scene.instruments.size(); ++i) {
            const InstrumentSpec& t = scene.instruments[i];
            if (t.kind != InstrumentKind::Vitrector) continue;
            // The knife cuts what sits in the port, a side opening on the shaft's surface
            // port_offset_mm behind the tip, facing the posterior pole. Cuts happen at the cut
            // rate, so a frame holds cutRate / 60 / fps of them; one is enough to clear the port.
            const PoseKey& pose = out.poses[i];
            const Eigen::Vector3f port = portCentre(t, pose, h);
            const double cuts = t.cutRateCpm / 60.0 * out.timeS;
            const bool cutNow = t.cutRateCpm > 0 && std::floor(cuts) > std::floor(cutsDone[i]);
            cutsDone[i] = cuts;
            if (!cutNow) continue;
            const float cutRadius = float(t.portSizeMm / 2 / h) + 1.0f;
            for (uint32_t e :
                 core::elementsInSphere(lattice, {port.x(), port.y(), port.z()}, cutRadius))
                toCut.push_back(e);
        }
        std::sort(toCut.begin(), toCut.end());
        toCut.erase(std::unique(toCut.begin(), toCut.end()), toCut.end());
        out.cut = core::cutElements(lattice, toCut);
        toCut.clear();

        for (std::size_t i = 0; i < scene.instruments.size(); ++i) {
            const InstrumentSpec& t = scene.instruments[i];
            const PoseKey& pose = out.poses[i];
            const Eigen::Vector3f tip = toEigen(toIndex(pose.tipMm, h));
            const Eigen::Vector3f axis = pose.direction.cast<float>().normalized();
            const Eigen::Vector3f handle = tip - axis * float(t.lengthMm / h);
            // Half a voxel of clearance so pushed elements end outside the shaft.
            const float radius = float(t.gaugeMm / 2 / h) + 0.5f;
            const core::Vec3f a{tip.x(), tip.y(), tip.z()}, b{handle.x(), handle.y(), handle.z()};
            for (uint32_t e : core::elementsInCapsule(lattice, a, b, radius)) {
                if (lattice.pinned(e)) {  // the trocar's channel through anchored gel
                    toCut.push_back(e);
                    continue;
                }
                const Eigen::Vector3f p = toEigen(lattice.position(e));
                const float s = std::clamp((p - tip).dot(-axis), 0.0f, float(t.lengthMm / h));
                const Eigen::Vector3f closest = tip - axis * s;
                Eigen::Vector3f away = p - closest;
                if (away.norm() < 1e-4f) {
                    // On the axis: push sideways, in a direction fixed by the element index.
                    Eigen::Vector3f side = axis.unitOrthogonal();
                    away = Eigen::AngleAxisf(float(e % 16) * 0.3927f, axis) * side;
                }
                const Eigen::Vector3f target = closest + away.normalized() * radius;
                sponsors.emplace(e, core::Vec3f{target.x(), target.y(), target.z()});
            }
            if (t.kind != InstrumentKind::Vitrector) continue;
            // Suction pulls the gel around the port toward it (the next cut takes it).
            const Eigen::Vector3f port = portCentre(t, pose, h);
            const float suction = float(t.suctionRadiusMm / h);
            if (suction <= 0 || t.suctionStrength <= 0) continue;
            for (uint32_t e :
                 core::elementsInSphere(lattice, {port.x(), port.y(), port.z()}, suction)) {
                if (lattice.pinned(e) || sponsors.count(e)) continue;
                const Eigen::Vector3f p = toEigen(lattice.position(e));
                const Eigen::Vector3f target = p + float(t.suctionStrength) * (port - p);
                sponsors.emplace(e, core::Vec3f{target.x(), target.y(), target.z()});
            }
        }
        std::sort(toCut.begin(), toCut.end());
        toCut.erase(std::unique(toCut.begin(), toCut.end()), toCut.end());
        for (uint32_t e : toCut) sponsors.erase(e);
        out.cut += core::cutElements(lattice, toCut);

        // 3. Enhanced ChainMail: the sponsors move, the rest follows within the limits.
        const auto tSolve = std::chrono::steady_clock::now();
        out.contactMs = msBetween(t0, tSolve);
        std::vector<core::Sponsor> list;
        std::vector<uint32_t> held;
        list.reserve(sponsors.size());
        for (const auto& [e, target] : sponsors) {
            list.push_back({e, target});
            held.push_back(e);
        }
        out.sponsors = list.size();
        if (!list.empty()) out.moved = solver.solve(lattice, list).totalMoves();

        // 4. Elastic relaxation toward equilibrium; instrument-held elements stay put.
        const auto tRelax = std::chrono::steady_clock::now();
        out.solveMs = msBetween(tSolve, tRelax);
        if (scene.vitreous.relaxIterations > 0) {
            core::RelaxOptions options;
            options.iterations = scene.vitreous.relaxIterations;
            options.measureEnergy = false;  // not reported per frame
            core::relax(lattice, options, held);
        }
        // 5. The state the frame leaves: its density for the renderer and the cache, its
        //    links against their hard limits.
        const auto tExport = std::chrono::steady_clock::now();
        out.relaxMs = msBetween(tRelax, tExport);
        density = exportState ? core::exportDensity(lattice) : nullptr;
        if (exportState) out.violatedLinks = std::size_t(core::checkLinks(lattice).violatedLinks);
        out.elements = lattice.activeCount();
        const auto tEnd = std::chrono::steady_clock::now();
        out.exportMs = msBetween(tExport, tEnd);
        out.simMs = msBetween(t0, tEnd);
        frame = f;
        return out;
    }
};

Vitrectomy::Vitrectomy(const Scene& scene) : mState(std::make_unique<State>(scene)) {
    mState->reset();
}

Vitrectomy::~Vitrectomy() = default;

FrameState Vitrectomy::advanceTo(int frame) {
    if (frame <= mState->frame) mState->reset();
    FrameState state;
    double simMs = 0, contactMs = 0, solveMs = 0, relaxMs = 0, exportMs = 0;
    while (mState->frame < frame) {
        state = mState->step(mState->frame + 1, mState->frame + 1 == frame);
        simMs += state.simMs;
        contactMs += state.contactMs;
        solveMs += state.solveMs;
        relaxMs += state.relaxMs;
        exportMs += state.exportMs;
    }
    // The frames simulated to get here count for this one.
    state.simMs = simMs;
    state.contactMs = contactMs;
    state.solveMs = solveMs;
    state.relaxMs = relaxMs;
    state.exportMs = exportMs;
    return state;
}

openvdb::FloatGrid::Ptr Vitrectomy::density() const {
    if (!mState->density) mState->density = core::exportDensity(mState->lattice);
    return mState->density;
}

openvdb::GridPtrVec Vitrectomy::grids() const {
    openvdb::GridPtrVec grids;
    grids.push_back(density());
    grids.push_back(core::exportDisplacement(mState->lattice));
    grids.push_back(core::exportMaterial(mState->lattice));
    return grids;
}

}  // namespace vitreo
