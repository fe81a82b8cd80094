// The vitrectomy loop of a scene, frame by frame: move the instruments along their
// keyframed paths; gel inside a shaft is pushed out to its surface (those elements sponsor an
// Enhanced ChainMail solve); the vitrector's suction pulls gel toward its port and cuts away
// what reaches it; elastic relaxation; the deformed grid goes to the renderer.
#pragma once

#include "core/VdbGrids.h"

#include <memory>
#include <vector>

#include "tools/scene/Scene.h"

namespace vitreo {

struct FrameState {
    int frame = 0;
    double timeS = 0;
    std::vector<PoseKey> poses;     // one per scene instrument
    double simMs = 0;               // the frame's simulation: the four parts below and little else
    double contactMs = 0;           // instruments: pushes, suction and cuts gathered as sponsors
    double solveMs = 0;             // the Enhanced ChainMail solve
    double relaxMs = 0;             // elastic relaxation
    double exportMs = 0;            // the deformed density resampled, the links counted
    std::size_t violatedLinks = 0;  // links outside their hard limits after the frame
    std::size_t elements = 0;       // live gel elements
    std::size_t cut = 0;            // removed in this frame
    std::size_t sponsors = 0;       // elements pushed or pulled by instruments
    std::size_t moved = 0;          // element-axis moves of the solve
};

class Vitrectomy {
public:
    explicit Vitrectomy(const Scene& scene);
    ~Vitrectomy();

    /// Advances the simulation to `frame` (frames are simulated in order; going back starts
    /// over). Returns the state after that frame.
    FrameState advanceTo(int frame);

    /// The deformed gel after the last frame: `density` (resampled from the deformed lattice,
    /// made once per frame), `displacement` (Vec3f, on the rest lattice, mm) and `material`
    /// grids.
    openvdb::FloatGrid::Ptr density() const;
    openvdb::GridPtrVec grids() const;

private:
    struct State;
    std::unique_ptr<State> mState;
};

/// Instrument poses of every instrument at `timeS` (no simulation needed).
std::vector<PoseKey> posesAt(const Scene& scene, double timeS);

}  // namespace vitreo
