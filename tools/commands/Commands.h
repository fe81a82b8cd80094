// The table of vitreo subcommands. Each command lives in its own file (tools/XxxCommand.cpp)
// and is one function from its arguments (after the subcommand name) to an exit code.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace vitreo {

using Args = std::vector<std::string>;

struct Command {
    const char* name;
    const char* summary;
    int (*run)(const Args& args);
};

std::span<const Command> commands();

// One declaration per command file.
int runRender(const Args& args);
int runDataset(const Args& args);
int runSimulate(const Args& args);
int runRenderVdb(const Args& args);
int runDiff(const Args& args);
int runDeform2d(const Args& args);
int runShadowStudy(const Args& args);
int runFarm(const Args& args);
int runMakeMeshes(const Args& args);

}  // namespace vitreo
