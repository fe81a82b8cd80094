#include "tools/common/ReadFile.h"

#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/Error.h"

namespace vitreo {

namespace fs = std::filesystem;

std::uintmax_t checkInputFile(const fs::path& file, std::uintmax_t maxBytes) {
    std::error_code ec;
    const fs::file_status status = fs::status(file, ec);
    if (ec || !fs::exists(status)) throw IoError(file.string() + ": no such file");
    if (fs::is_directory(status)) throw IoError(file.string() + ": is a folder, not a file");
    if (!fs::is_regular_file(status))
        throw IoError(file.string() + ": not a regular file (a device, pipe or socket)");
    const std::uintmax_t size = fs::file_size(file, ec);
    if (ec) throw IoError(file.string() + ": cannot read: " + ec.message());
    if (size > maxBytes)
        throw IoError(file.string() + ": too large (" + std::to_string(size) + " bytes; at most " +
                      std::to_string(maxBytes) + " expected)");
    return size;
}

namespace {

template <class Container>
Container readWhole(const fs::path& file, std::uintmax_t maxBytes) {
    const std::uintmax_t size = checkInputFile(file, maxBytes);
    std::ifstream in(file, std::ios::binary);
    if (!in) throw IoError(file.string() + ": cannot open: " + std::strerror(errno));
    Container bytes(static_cast<std::size_t>(size), 0);
    if (size > 0) in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size));
    // A file that shrank while being read is as unreadable as one that failed.
    if (std::uintmax_t(in.gcount()) != size || in.bad())
        throw IoError(file.string() + ": read error");
    return bytes;
}

}  // namespace

std::vector<unsigned char> readFileBytes(const fs::path& file, std::uintmax_t maxBytes) {
    return readWhole<std::vector<unsigned char>>(file, maxBytes);
}

std::string readFileText(const fs::path& file, std::uintmax_t maxBytes) {
    return readWhole<std::string>(file, maxBytes);
}

}  // namespace vitreo
