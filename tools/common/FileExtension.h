// A file name's extension in lower case ("frame.PNG" -> ".png"): formats are chosen by it.
#pragma once

#include <cctype>
#include <filesystem>
#include <string>

namespace vitreo {

inline std::string lowerExtension(const std::filesystem::path& file) {
    std::string ext = file.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

}  // namespace vitreo
