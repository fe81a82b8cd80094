// The vitrectomy loop of a scene, frame by frame: move the instruments along their
// keyframed paths; the vitrector's knife cuts what is in its port at the cut rate; its
// suction draws the gel in the port inward and gel inside a shaft is pushed onto its surface
// (tools/scene/InstrumentContact.h): those elements sponsor an Enhanced ChainMail solve, and
// links the sponsors force past their tear limits break (core/Tearing.h); elastic relaxation,
// along which gel against an instrument slides; the deformed grid goes to the renderer.
//
// Suction: the port draws its gel in at kPortSpeedMmS * vacuum / kMaxVacuumMmHg. Flow through
// the port and shaft grows linearly with the vacuum (Poiseuille's law for a fluid; vitreous
// is not one, so the constant is a modelling choice, not a measurement): at the machines'
// largest vacuum, 650 mmHg (scenes/README.md), the gel in a port moves 20 mm/s, so that at
// the common 300 mmHg a 0.3 mm port fills within a frame at 24 frames/s.
#pragma once

#include "core/VdbGrids.h"

#include <memory>
#include <vector>

#include "tools/scene/Scene.h"

namespace vitreo {

inline constexpr double kMaxVacuumMmHg = 650;
inline constexpr double kPortSpeedMmS = 20;

struct FrameState {
    int frame = 0;
    double timeS = 0;
    std::vector<PoseKey> poses;      // one per scene instrument
    double simMs = 0;                // the frame's simulation: the four parts below and little else
    double contactMs = 0;            // instruments: pushes, suction and cuts gathered as sponsors
    double solveMs = 0;              // the Enhanced ChainMail solve
    double relaxMs = 0;              // elastic relaxation
    double exportMs = 0;             // the deformed density resampled, the links counted
    std::size_t violatedLinks = 0;   // links outside their hard limits after the frame
    std::size_t tornLinks = 0;       // links torn in this frame
    std::size_t tornLinksTotal = 0;  // links torn so far
    std::size_t elements = 0;        // live gel elements
    std::size_t cut = 0;             // removed in this frame
    std::size_t sponsors = 0;        // elements pushed or pulled by instruments
    std::size_t moved = 0;           // element-axis moves of the solve
};

class Vitrectomy {
public:
    explicit Vitrectomy(const Scene& scene);
    ~Vitrectomy();

    /// Advances the simulation to `frame` (frames are simulated in order; going back starts
    /// over). Returns the state after that frame.
    FrameState advanceTo(int frame);

    /// The deformed gel after the last frame: `density` (resampled from the deformed lattice,
    /// made once per frame), `displacement` (Vec3f, on the rest lattice, mm), `material` and
    /// `torn` (Int32, core::exportTorn) grids.
    openvdb::FloatGrid::Ptr density() const;
    openvdb::GridPtrVec grids() const;

private:
    struct State;
    std::unique_ptr<State> mState;
};

/// Instrument poses of every instrument at `timeS` (no simulation needed).
std::vector<PoseKey> posesAt(const Scene& scene, double timeS);

}  // namespace vitreo
