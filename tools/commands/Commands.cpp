#include "tools/commands/Commands.h"

#include <array>

namespace vitreo {

std::span<const Command> commands() {
    // Keep one line per command; each file adds its own line.
    static const std::array table{
        Command{"render", "render a scene (default: the built-in vitrectomy) to a PNG sequence",
                runRender},
        Command{"render-vdb", "render one .vdb file, with vdb_render's options", runRenderVdb},
        Command{"simulate", "simulate a scene into a .vdb cache for `render --cache`", runSimulate},
        Command{"farm", "run a sequence or a shadow-study sweep on a Slurm cluster", runFarm},
        Command{"make-meshes", "generate the instrument meshes the example scenes load",
                runMakeMeshes},
        Command{"diff",
                "compare two images or two PNG sequences (idiff-style thresholds, HTML report)",
                runDiff},
        Command{"deform2d",
                "the paper's 2D demo: drag an element of a gray image (black rigid, white soft)",
                runDeform2d},
        Command{"shadow-study",
                "sweep scene parameters and measure the shadow depth cue in the renders",
                runShadowStudy},
        Command{"dataset",
                "render a seeded randomised dataset of labelled frames (COCO annotations)",
                runDataset},
    };
    return table;
}

}  // namespace vitreo
