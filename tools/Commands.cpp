#include "tools/Commands.h"

#include <array>

namespace vitreo {

std::span<const Command> commands() {
    // Keep one line per command; each file adds its own line.
    static const std::array table{
        Command{"render", "render a scene (default: the built-in vitrectomy) to a PNG sequence",
                runRender},
        Command{"render-vdb", "render one .vdb file, with vdb_render's options", runRenderVdb},
        Command{"make-meshes", "generate the instrument meshes the example scenes load",
                runMakeMeshes},
        Command{"diff", "compare two images or two PNG sequences (idiff-style thresholds, HTML report)", runDiff},
        Command{"deform2d", "the paper's 2D demo: drag an element of a gray image (black rigid, white soft)", runDeform2d},
    };
    return table;
}

}  // namespace vitreo
