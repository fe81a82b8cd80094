// Worker processes for commands whose items are independent (shadow-study's configurations,
// dataset's frames): this program re-executed through /proc/self/exe with the command's own
// arguments and a hidden option naming the worker's items ("3,5,7"). Each worker writes only
// complete files, so the parent counts what is done from the files.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tools/commands/Commands.h"

namespace vitreo {

/// Takes `option` and its list out of `allArgs`: the rest goes to `args` (what workers are
/// given again); the list is returned when present.
std::optional<std::string> takeWorkerOption(const Args& allArgs, const char* option, Args& args);

/// Parses a worker's list of item numbers, each in [0, count).
std::vector<int> parseWorkerList(const std::string& list, const char* option, int count);

/// Runs `count` workers of `vitreo COMMAND ARGS... OPTION LIST` over `items` (round robin) and
/// waits for them, showing progress as `done()` (the items finished so far) grows, stopping
/// them on an interrupt. Throws IoError when a worker cannot start or fails.
void runWorkers(const std::string& command, const Args& args, const char* option,
                const std::vector<int>& items, int count, const std::function<int()>& done,
                bool quiet);

}  // namespace vitreo
