// vitreo: the command-line program. The error family of core/Error.h is caught here, once,
// and printed as one line: exit code 2 for a malformed command line, 1 for bad input, an
// unreadable or unwritable file, a GL failure; 130 after an interrupt (the commands return it).
#include <tbb/global_control.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <memory>
#include <string>

#include "core/Error.h"
#include "tools/Version.h"
#include "tools/commands/Commands.h"
#include "tools/common/Cli.h"

namespace {

void printHelp() {
    std::cout << "usage: vitreo COMMAND [options]\n\n"
                 "Simulates the vitreous humor during a vitrectomy (Enhanced ChainMail on a\n"
                 "sparse OpenVDB grid) and renders it off-screen with the lamp's shadows.\n\n"
                 "commands:\n";
    for (const vitreo::Command& c : vitreo::commands()) {
        std::string name = c.name;
        std::cout << "  " << name << std::string(name.size() < 14 ? 14 - name.size() : 1, ' ')
                  << c.summary << "\n";
    }
    std::cout
        << "\noptions:\n"
           "  -h, --help    show this help; `vitreo COMMAND --help` shows a command's options\n"
           "  --version     print the version and exit\n";
}

}  // namespace

int main(int argc, char** argv) {
    const vitreo::Args all(argv + 1, argv + argc);
    try {
        // VITREO_THREADS caps the worker threads (TBB); results are the same bytes for any
        // count, which the tests check.
        std::unique_ptr<tbb::global_control> threads;
        if (const char* n = std::getenv("VITREO_THREADS"); n && *n)
            threads = std::make_unique<tbb::global_control>(
                tbb::global_control::max_allowed_parallelism,
                std::size_t(vitreo::ArgParser::toInt(n, "VITREO_THREADS", 1, 1024)));
        if (all.empty()) {
            printHelp();
            return 2;
        }
        const std::string& name = all.front();
        if (name == "-h" || name == "--help" || name == "help") {
            printHelp();
            return 0;
        }
        if (name == "--version") {
            std::cout << "vitreo " << vitreo::kVersion << "\n";
            return 0;
        }
        for (const vitreo::Command& c : vitreo::commands())
            if (name == c.name) return c.run(vitreo::Args(all.begin() + 1, all.end()));
        throw vitreo::UsageError("unknown command '" + name + "'");
    } catch (const vitreo::UsageError& e) {
        std::cerr << "vitreo: error: " << e.what() << " (see vitreo --help)\n";
        return 2;
    } catch (const vitreo::Error& e) {
        std::cerr << "vitreo: error: " << e.what() << "\n";
        return 1;
    } catch (const std::bad_alloc&) {
        std::cerr << "vitreo: error: out of memory\n";
        return 1;
    } catch (const std::exception& e) {
        // Not one of ours: a library let an exception through untranslated.
        std::cerr << "vitreo: internal error: " << e.what() << "\n";
        return 1;
    }
}
