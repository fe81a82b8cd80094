#include <stdexcept>

#include "tools/Cli.h"
#include "tools/Commands.h"

namespace vitreo {

int runRender(const Args& args) {
    ArgParser p("vitreo render", "Render a scene to a PNG sequence.");
    p.positional("SCENE", "scene file (default: the built-in vitrectomy scene)", false);
    if (!p.parse(args)) return 0;
    throw std::runtime_error("render: not built yet");
}

}  // namespace vitreo
