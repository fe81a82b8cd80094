#include "tools/scene/MeshProbe.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/Error.h"
#include "tools/common/FileExtension.h"
#include "tools/common/ReadFile.h"

namespace vitreo {

namespace {

// A PLY header is a few hundred bytes; one longer than this is not a header.
constexpr std::size_t kMaxPlyHeaderBytes = 64 << 10;

std::string readPrefix(const std::filesystem::path& file, std::size_t bytes) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw IoError(file.string() + ": cannot open the mesh file");
    std::string out(bytes, '\0');
    in.read(out.data(), std::streamsize(bytes));
    out.resize(std::size_t(in.gcount()));
    return out;
}

// Bytes of one PLY scalar type (PLY's own names and the sized aliases).
int plyScalarBytes(const std::string& type) {
    if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
    if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
    if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" ||
        type == "float32")
        return 4;
    if (type == "double" || type == "float64") return 8;
    return 0;
}

// The PLY header (Turk's format: "ply", "format", "element NAME COUNT", "property ...",
// "end_header"): the fewest bytes its elements can take, checked against the file's length.
void checkPly(const std::filesystem::path& file, std::uintmax_t size, const std::string& what) {
    const std::string head = readPrefix(file, kMaxPlyHeaderBytes);
    const std::size_t end = head.find("end_header");
    if (head.rfind("ply", 0) != 0 || end == std::string::npos)
        throw InputError(what + ": not a PLY mesh (expected a header from 'ply' to 'end_header')");
    std::istringstream lines(head.substr(0, end));
    std::string line, format;
    struct Element {
        std::string name;
        std::uint64_t count = 0;
        std::uint64_t minBytes = 0;
    };
    std::vector<Element> elements;
    while (std::getline(lines, line)) {
        std::istringstream words(line);
        std::string keyword;
        words >> keyword;
        if (keyword == "format") {
            words >> format;
        } else if (keyword == "element") {
            Element e;
            std::string count;
            words >> e.name >> count;
            const auto [end, error] =
                std::from_chars(count.data(), count.data() + count.size(), e.count);
            if (count.empty() || error != std::errc() || end != count.data() + count.size() ||
                e.count > kMaxMeshElements)
                throw InputError(what + ": PLY element '" + e.name + "' declares '" + count +
                                 "' entries (expected a count from 0 to " +
                                 std::to_string(kMaxMeshElements) + ")");
            elements.push_back(e);
        } else if (keyword == "property" && !elements.empty()) {
            std::string type, countType;
            words >> type;
            const bool ascii = format == "ascii";
            // A list may be empty: its count alone is the least it takes.
            if (type == "list") words >> countType;
            const int bytes = plyScalarBytes(type == "list" ? countType : type);
            if (bytes == 0)
                throw InputError(what + ": PLY property type '" +
                                 (type == "list" ? countType : type) + "' is not one of PLY's");
            // In ASCII every value takes a digit and a separator at least.
            elements.back().minBytes += ascii ? 2 : std::uint64_t(bytes);
        }
    }
    if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        throw InputError(what + ": PLY format '" + format +
                         "' (expected ascii, binary_little_endian or binary_big_endian)");
    const std::uint64_t body = size - std::min<std::uintmax_t>(size, end);
    std::uint64_t need = 0;
    for (Element& e : elements) {
        // An entry takes a byte at least, even without properties (an ASCII line's end); a
        // binary element without properties is not something a mesh has.
        if (e.minBytes == 0 && e.count > 0) {
            if (format != "ascii")
                throw InputError(what + ": PLY element '" + e.name +
                                 "' has entries but no properties");
            e.minBytes = 1;
        }
        need += e.count * e.minBytes;  // both at most 2^25 x 64 KiB: no overflow
        if (need > body)
            throw InputError(what + ": truncated PLY mesh: its header declares " +
                             std::to_string(e.count) + " " + e.name + " entries, which need at " +
                             "least " + std::to_string(need) + " bytes; the file has " +
                             std::to_string(body) + " after its header");
    }
}

// STL: binary is an 80-byte header, a triangle count and 50 bytes per triangle; ASCII starts
// with "solid". assimp tells them apart the same way.
void checkStl(const std::filesystem::path& file, std::uintmax_t size, const std::string& what) {
    const std::string head = readPrefix(file, 84);
    if (head.size() == 84) {
        std::uint32_t count = 0;
        std::memcpy(&count, head.data() + 80, 4);  // little-endian, as x86 and the format are
        // assimp computes 84 + 50 n in 32 bits and tests for binary first: a count that wraps
        // to the file's length would be read as that many triangles.
        if (std::uint32_t(84u + 50u * count) == std::uint32_t(size) &&
            std::uintmax_t(84) + 50 * std::uintmax_t(count) != size)
            throw InputError(what + ": an STL mesh whose triangle count (" + std::to_string(count) +
                             ") does not match its length (" + std::to_string(size) + " bytes)");
        if (std::uintmax_t(84) + 50 * std::uintmax_t(count) == size) {
            if (count > kMaxMeshElements)
                throw InputError(what + ": an STL mesh of " + std::to_string(count) +
                                 " triangles (expected at most " +
                                 std::to_string(kMaxMeshElements) + ")");
            return;
        }
    }
    if (head.rfind("solid", 0) == 0) return;
    throw InputError(what +
                     ": not an STL mesh: neither ASCII (starting with 'solid') nor binary (84 "
                     "bytes and 50 per triangle of the count in its header; the file has " +
                     std::to_string(size) + " bytes)");
}

}  // namespace

void checkMeshFile(const std::filesystem::path& file, const std::string& where) {
    std::uintmax_t size = 0;
    try {
        size = checkInputFile(file, kMaxMeshFileBytes);
    } catch (const IoError& e) {
        throw InputError(where + ": " + e.what());
    }
    const std::string what = where + " (" + file.string() + ")";
    if (size == 0) throw InputError(what + ": an empty file (expected a mesh)");
    const std::string ext = lowerExtension(file);
    if (ext == ".ply") checkPly(file, size, what);
    if (ext == ".stl") checkStl(file, size, what);
}

}  // namespace vitreo
