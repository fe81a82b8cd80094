// Typed errors of the vitreo program. Each is caught once, in main(), and printed as one line.
#pragma once

#include <stdexcept>
#include <string>

namespace vitreo {

/// A malformed command line: unknown subcommand or option, a value of the wrong form.
/// main() prints it with a hint to --help and exits with code 2.
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Bad user input found in a file: the message names the file and the place
/// (`scene.json:12:5` or a JSON path such as `/instruments/1/gauge`) and what was expected.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A file that cannot be read or written (missing, unreadable, unwritable folder).
class IoError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace vitreo
