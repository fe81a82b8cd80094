// The error family of Vitreo. Every library throws a type derived from vitreo::Error; the
// program catches them once, in main(), prints one line and maps the type to an exit code
// (UsageError 2, the rest 1); render/Error.h adds GlError. Header-only and free of
// dependencies, so that every layer (core, render, tools) throws the same family and no
// third-party exception crosses a library's edge.
#pragma once

#include <stdexcept>
#include <string>

namespace vitreo {

/// The base of every error Vitreo throws on purpose.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A malformed command line: an unknown subcommand or option, a value of the wrong form.
class UsageError : public Error {
public:
    using Error::Error;
};

/// Bad user input found in a file: the message names the file and the place (`scene.json:12:5`
/// or a JSON path such as `/instruments/1/gauge`) and what was expected.
class InputError : public Error {
public:
    using Error::Error;
};

/// A file that cannot be read or written (missing, unreadable, an unwritable folder).
class IoError : public Error {
public:
    using Error::Error;
};

/// An invalid argument to an algorithm (an empty grid, a material with min > max, a NaN
/// target). Thrown before anything is modified.
class ValueError : public Error {
public:
    using Error::Error;
};

}  // namespace vitreo
