#include "tools/common/AtomicFile.h"

#include <unistd.h>

#include <fstream>

#include "core/Error.h"

namespace vitreo {

namespace fs = std::filesystem;

fs::path temporaryPathFor(const fs::path& target) {
    return target.parent_path() /
           ("." + target.filename().string() + ".tmp" + std::to_string(getpid()));
}

void writeAtomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
    const fs::path tmp = temporaryPathFor(target);
    try {
        write(tmp);
        fs::rename(tmp, target);
    } catch (const fs::filesystem_error& e) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw IoError(target.string() + ": cannot write: " + e.code().message());
    } catch (...) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw;
    }
}

void writeTextAtomically(const fs::path& target, const std::string& text) {
    writeAtomically(target, [&](const fs::path& tmp) {
        std::ofstream out(tmp, std::ios::binary);
        out << text;
        out.close();
        if (!out) throw IoError(target.string() + ": cannot write");
    });
}

void writeBytesAtomically(const fs::path& target, std::span<const unsigned char> bytes) {
    writeAtomically(target, [&](const fs::path& tmp) {
        std::ofstream out(tmp, std::ios::binary);
        out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
        out.close();
        if (!out) throw IoError(target.string() + ": cannot write");
    });
}

void prepareOutputFolder(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
        throw IoError(dir.string() + ": cannot create output folder" +
                      (ec ? ": " + ec.message() : std::string()));
    if (access(dir.c_str(), W_OK) != 0)
        throw IoError(dir.string() + ": output folder is not writable");
}

void removeStaleTemporaries(const fs::path& dir) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.size() > 1 && name[0] == '.' && name.find(".tmp") != std::string::npos)
            fs::remove(entry.path(), ec);
    }
}

}  // namespace vitreo
