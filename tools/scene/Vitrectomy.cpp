#include "tools/scene/Vitrectomy.h"

#include <tbb/parallel_invoke.h>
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
#include "core/Tearing.h"
#include "tools/scene/InstrumentContact.h"
#include "tools/scene/VitreousField.h"

namespace vitreo {

namespace {

constexpr int kRampLevels = 256;
// Contact clearance, voxels: pushed elements end this far outside the instrument.
constexpr float kClearance = 0.5f;
// Links are checked, and torn, beyond this excess (voxels): what the exported files promise.
constexpr float kLinkTolerance = 1e-4f;
// Solves per frame that may release contact holds before the remaining conflicts tear.
constexpr int kReleaseRounds = 3;
// Relaxation moves shorter than this (voxels; 0.25 um at the default spacing) are not made:
// gel that close to equilibrium is at rest, and stops costing work.
constexpr float kSettleVoxels = 1e-3f;
// How far the suction reaches, in mouth radii (port radius plus a voxel).
constexpr float kSuctionReach = 3.0f;

core::Material toCore(const MaterialSpec& m) {
    core::Material c;
    for (int a = 0; a < 3; ++a) {
        c.minDist[a] = float(m.minDist);
        c.maxDist[a] = float(m.maxDist);
        c.maxShear[a] = float(m.maxShear);
        c.eqMinDist[a] = float(m.eqMinDist);
        c.eqMaxDist[a] = float(m.eqMaxDist);
        c.eqMaxShear[a] = float(m.eqMaxShear);
        // Tear limits are stored as margins beyond the hard limits.
        c.tearStretch[a] = float(m.tearMax ? *m.tearMax - m.maxDist : 0.0);
        c.tearCompress[a] = float(m.tearMin ? m.minDist - *m.tearMin : 0.0);
        c.tearShear[a] = float(m.tearShear ? *m.tearShear - m.maxShear : 0.0);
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
    std::vector<double> cutsDone;    // per instrument: vitrector cuts so far
    std::vector<PoseKey> prevPoses;  // the instruments in the last frame (empty before it)
    // What the next relaxation must look at (core::RelaxOptions::unsettled): the last one's
    // unsettled gel and held elements, and what changed since (solve moves, cuts, tears).
    std::vector<uint32_t> unsettled, heldBefore, changed;
    openvdb::FloatGrid::Ptr density;                  // of the last frame
    std::unique_ptr<core::DensityExporter> exporter;  // recomputes what changed since its last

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
        exporter = std::make_unique<core::DensityExporter>();
        frame = -1;
        cutsDone.assign(scene.instruments.size(), 0.0);
        prevPoses.clear();
        unsettled.clear();
        heldBefore.clear();
        changed.clear();
        density = nullptr;
    }

    // The shaft of instrument i in index space at a pose.
    Shaft shaftOf(const InstrumentSpec& t, const PoseKey& pose) const {
        const double h = scene.vitreous.spacingMm;
        Shaft s;
        s.tip = toEigen(toIndex(pose.tipMm, h));
        s.axis = pose.direction.cast<float>().normalized();
        s.length = float(t.lengthMm / h);
        // Half a voxel of clearance, so pushed elements end outside the shaft.
        s.radius = float(t.gaugeMm / 2 / h) + kClearance;
        s.face = kClearance;
        return s;
    }

    // The elements whose position differs from `before` (a copy of the three position arrays).
    std::vector<uint32_t> movedSince(const std::array<std::vector<float>, 3>& before) const {
        std::vector<uint32_t> moved;
        const float* x[3] = {lattice.positions(0), lattice.positions(1), lattice.positions(2)};
        for (size_t e = 0; e < lattice.size(); ++e)
            if (x[0][e] != before[0][e] || x[1][e] != before[1][e] || x[2][e] != before[2][e])
                moved.push_back(uint32_t(e));
        return moved;
    }

    // One frame; with `exportState`, also its density and link count (frames only passed
    // through on the way to a later one skip them).
    FrameState step(int f, bool exportState) {
        const auto t0 = std::chrono::steady_clock::now();
        FrameState out;
        out.frame = f;
        out.timeS = f / scene.fps;
        out.poses = posesAt(scene, out.timeS);
        if (prevPoses.empty()) prevPoses = out.poses;
        const double h = scene.vitreous.spacingMm;
        const std::size_t tornBefore = lattice.tornLinks();

        // 1. The vitrector's knife cuts what sits in its port: a side opening on the shaft's
        //    surface port_offset_mm behind the tip, facing the posterior pole. Cuts happen at
        //    the cut rate, so a frame holds cutRate / 60 / fps of them; one clears the port.
        std::vector<uint32_t> toCut;
        for (std::size_t i = 0; i < scene.instruments.size(); ++i) {
            const InstrumentSpec& t = scene.instruments[i];
            if (t.kind != InstrumentKind::Vitrector) continue;
            const Eigen::Vector3f port = portCentre(t, out.poses[i], h);
            const double cuts = t.cutRateCpm / 60.0 * out.timeS;
            const bool cutNow = t.cutRateCpm > 0 && std::floor(cuts) > std::floor(cutsDone[i]);
            cutsDone[i] = cuts;
            if (!cutNow) continue;
            const float cutRadius = float(t.portSizeMm / 2 / h) + 1.0f;
            for (uint32_t e :
                 core::elementsInSphere(lattice, {port.x(), port.y(), port.z()}, cutRadius))
                toCut.push_back(e);
        }

        // 2. Suction: the gel at the port is drawn into it at the speed the vacuum gives,
        //    falling off away from it; those elements are sponsors, so the gel around follows
        //    through its links, as a tongue. 3. Contact: every other element inside a shaft is
        //    pushed onto its surface (InstrumentContact.h). Each element gets one target: the
        //    first instrument's, suction before contact. An element inside a shaft where it
        //    crosses anchored gel (the trocar's channel through the vitreous base) is removed.
        std::map<uint32_t, core::Vec3f> suction;
        std::map<uint32_t, ContactPush> contact;
        for (std::size_t i = 0; i < scene.instruments.size(); ++i) {
            const InstrumentSpec& t = scene.instruments[i];
            if (t.kind != InstrumentKind::Vitrector || t.vacuumMmHg <= 0) continue;
            const PoseKey& pose = out.poses[i];
            const Eigen::Vector3f port = portCentre(t, pose, h);
            const Eigen::Vector3f tip = toEigen(toIndex(pose.tipMm, h));
            const Eigen::Vector3f axis = pose.direction.cast<float>().normalized();
            const Eigen::Vector3f onAxis = tip + axis * (port - tip).dot(axis);
            const Eigen::Vector3f inward = (onAxis - port).normalized();  // into the port
            const float pull = float(kPortSpeedMmS * t.vacuumMmHg / kMaxVacuumMmHg / scene.fps / h);
            // The flow converges on the port like a sink's: its speed falls as 1/r^2 from the
            // port's mouth (the flux through every half-sphere around it is the same), so it
            // is felt out to kSuctionReach port radii (a ninth of the mouth's speed at 3).
            const float mouth = float(t.portSizeMm / 2 / h) + 1.0f;
            const Eigen::Vector3f sink = port + inward * float(t.portSizeMm / 2 / h);
            for (uint32_t e : core::elementsInSphere(lattice, {sink.x(), sink.y(), sink.z()},
                                                     mouth * kSuctionReach)) {
                if (lattice.pinned(e)) continue;
                const Eigen::Vector3f p = toEigen(lattice.position(e));
                const float r = (sink - p).norm();
                if (r < 1e-4f) continue;  // at the sink already
                const float speed = r <= mouth ? 1.0f : (mouth / r) * (mouth / r);
                const Eigen::Vector3f target = p + (sink - p) * (std::min(pull * speed, r) / r);
                suction.emplace(e, core::Vec3f{target.x(), target.y(), target.z()});
            }
        }
        for (std::size_t i = 0; i < scene.instruments.size(); ++i) {
            const InstrumentSpec& t = scene.instruments[i];
            const Shaft now = shaftOf(t, out.poses[i]);
            const Shaft before = shaftOf(t, prevPoses[i]);
            const Eigen::Vector3f handle = now.tip - now.axis * now.length;
            const core::Vec3f a{now.tip.x(), now.tip.y(), now.tip.z()};
            const core::Vec3f b{handle.x(), handle.y(), handle.z()};
            for (uint32_t e : core::elementsInCapsule(lattice, a, b, now.radius)) {
                const Eigen::Vector3f p = toEigen(lattice.position(e));
                if (!insideShaft(now, p) || suction.count(e) || contact.count(e)) continue;
                if (lattice.pinned(e)) {
                    toCut.push_back(e);
                    continue;
                }
                contact.emplace(e, contactPush(now, before, p, e));
            }
        }
        std::sort(toCut.begin(), toCut.end());
        toCut.erase(std::unique(toCut.begin(), toCut.end()), toCut.end());
        for (uint32_t e : toCut) {
            suction.erase(e);
            contact.erase(e);
        }
        // The cut elements' neighbours lose links: the relaxation looks at them again.
        for (const uint32_t e : toCut)
            for (int d = 0; d < core::kDirections; ++d)
                if (const int32_t n = lattice.neighbour(e, d); n >= 0)
                    changed.push_back(uint32_t(n));
        out.cut = core::cutElements(lattice, toCut);
        prevPoses = out.poses;

        // 4. Enhanced ChainMail: the sponsors move, the rest follows within the limits. Links
        //    that conflicting sponsors (or pinned gel) force past their tear limits break
        //    (core/Tearing.h); one forced within its margin makes the instrument let go of its
        //    contact element instead, and the frame is solved again without that hold.
        const auto tSolve = std::chrono::steady_clock::now();
        out.contactMs = msBetween(t0, tSolve);
        std::array<std::vector<float>, 3> before;
        for (int c = 0; c < 3; ++c)
            before[c].assign(lattice.positions(c), lattice.positions(c) + lattice.size());
        std::vector<core::Sponsor> list;
        std::vector<uint32_t> moved;
        for (int round = 0;; ++round) {
            list.clear();
            for (const auto& [e, target] : suction) list.push_back({e, target});
            for (const auto& [e, push] : contact)
                list.push_back({e, {push.target.x(), push.target.y(), push.target.z()}});
            std::sort(list.begin(), list.end(), [](const core::Sponsor& x, const core::Sponsor& y) {
                return x.element < y.element;
            });
            if (round > 0) {  // back to the frame's start
                for (const uint32_t e : moved) {
                    for (int c = 0; c < 3; ++c) lattice.positions(c)[e] = before[c][e];
                }
            }
            out.moved = list.empty() ? 0 : solver.solve(lattice, list).totalMoves();
            moved = movedSince(before);
            // Only links of elements that moved can have changed; the rest held before.
            std::vector<core::ViolatedLink> violated =
                moved.empty() ? std::vector<core::ViolatedLink>{}
                              : core::violatedLinks(lattice, kLinkTolerance, moved);
            std::vector<core::ViolatedLink> breaking;
            bool released = false;
            for (const core::ViolatedLink& v : violated) {
                const uint32_t ends[2] = {v.element, uint32_t(lattice.neighbour(v.element, v.dir))};
                bool freed = false;
                if (!v.pastTear && round < kReleaseRounds)
                    for (const uint32_t e : ends) freed |= contact.erase(e) > 0;
                released |= freed;
                if (!freed) breaking.push_back(v);
            }
            for (const core::ViolatedLink& v : breaking) {  // both ends lose a link
                changed.push_back(v.element);
                changed.push_back(uint32_t(lattice.neighbour(v.element, v.dir)));
            }
            core::tearLinks(lattice, breaking);
            if (!released) break;
        }
        out.sponsors = list.size();
        out.tornLinks = lattice.tornLinks() - tornBefore;
        out.tornLinksTotal = lattice.tornLinks();

        // 5. Elastic relaxation toward equilibrium: the port's gel stays where suction put
        //    it, elements against an instrument may slide along it (core/Relaxation.h).
        const auto tRelax = std::chrono::steady_clock::now();
        out.solveMs = msBetween(tSolve, tRelax);
        if (scene.vitreous.relaxIterations > 0) {
            std::vector<uint32_t> held;
            for (const auto& [e, target] : suction) held.push_back(e);
            std::vector<core::SlidingContact> sliding;
            for (const auto& [e, push] : contact)
                sliding.push_back({e, {push.normal.x(), push.normal.y(), push.normal.z()}});
            // Only gel out of equilibrium moves: what the last relaxation left unsettled or
            // held, what moved or lost links since, and their neighbours; each sweep can move
            // the next ring of neighbours, so a ring per further sweep is added.
            std::vector<uint8_t> candidate(lattice.size(), 0);
            std::vector<uint32_t> ring;
            auto add = [&](uint32_t e) {
                if (!candidate[e]) {
                    candidate[e] = 1;
                    ring.push_back(e);
                }
            };
            auto addWithNeighbours = [&](uint32_t e) {
                add(e);
                for (int d = 0; d < core::kDirections; ++d)
                    if (const int32_t n = lattice.neighbour(e, d); n >= 0) add(uint32_t(n));
            };
            for (const uint32_t e : unsettled) add(e);
            for (const uint32_t e : heldBefore) add(e);
            for (const uint32_t e : changed) addWithNeighbours(e);
            for (const uint32_t e : moved) addWithNeighbours(e);
            std::vector<uint32_t> next;
            for (int sweep = 1; sweep < scene.vitreous.relaxIterations; ++sweep) {
                next.clear();
                ring.swap(next);
                for (const uint32_t e : next)
                    for (int d = 0; d < core::kDirections; ++d)
                        if (const int32_t n = lattice.neighbour(e, d); n >= 0) add(uint32_t(n));
            }
            std::vector<uint32_t> candidates;
            for (std::size_t e = 0; e < candidate.size(); ++e)
                if (candidate[e]) candidates.push_back(uint32_t(e));
            core::RelaxOptions options;
            options.iterations = scene.vitreous.relaxIterations;
            options.measureEnergy = false;  // not reported per frame
            options.candidates = candidates;
            options.settle = kSettleVoxels;
            options.unsettled = &unsettled;
            core::relax(lattice, options, held, sliding);
            heldBefore = held;
            for (const core::SlidingContact& c : sliding) heldBefore.push_back(c.element);
        }
        changed.clear();
        // Every element this frame moved (the solve's and the relaxation's).
        moved = movedSince(before);
        // 6. The state the frame leaves: its density for the renderer and the cache, its
        //    links against their hard limits.
        const auto tExport = std::chrono::steady_clock::now();
        out.relaxMs = msBetween(tRelax, tExport);
        density = nullptr;
        // Links whose elements did not move this frame are as they were, inside their limits
        // (or gone), so the links of the moved elements are the ones to count. Both only read
        // the lattice: the count runs beside the export's serial parts.
        if (exportState)
            tbb::parallel_invoke([&] { density = exporter->exportDensity(lattice); },
                                 [&] {
                                     out.violatedLinks =
                                         core::violatedLinks(lattice, kLinkTolerance, moved).size();
                                 });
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
    if (!mState->density) mState->density = mState->exporter->exportDensity(mState->lattice);
    return mState->density;
}

openvdb::GridPtrVec Vitrectomy::grids() const {
    openvdb::GridPtrVec grids;
    grids.push_back(density());
    grids.push_back(core::exportDisplacement(mState->lattice));
    grids.push_back(core::exportMaterial(mState->lattice));
    grids.push_back(core::exportTorn(mState->lattice));
    return grids;
}

}  // namespace vitreo
