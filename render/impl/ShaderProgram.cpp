// Building GLSL programs from the embedded shaders/ files.
#include "render/impl/ShaderProgram.h"

#include <algorithm>
#include <sstream>

#include "render/Error.h"
#include "render/impl/EmbeddedShaders.h"

namespace vitreo::render::impl {

namespace {

const char* findEmbedded(const std::string& name) {
    for (const EmbeddedShader& s : embeddedShaders())
        if (name == s.name) return s.source;
    return nullptr;
}

void expand(const std::string& name, std::ostringstream& out, std::vector<std::string>& files,
            int depth);

// Copies the lines of `text` (file `name`, number `fileIndex` in `files`; its first line is
// `firstLine`) into `out`, each #include replaced by the file it names and followed by a #line
// directive back to this file, so the driver's messages point at the right file and line.
void copyLines(const std::string& name, const std::string& text, int firstLine, int fileIndex,
               std::ostringstream& out, std::vector<std::string>& files, int depth) {
    std::istringstream in(text);
    std::string line;
    int lineNo = firstLine - 1;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.rfind("#include", 0) == 0) {
            const auto q0 = line.find('"'), q1 = line.rfind('"');
            if (q0 == std::string::npos || q1 <= q0)
                throw GlError("shaders/" + name + ":" + std::to_string(lineNo) +
                              ": malformed #include");
            expand(line.substr(q0 + 1, q1 - q0 - 1), out, files, depth + 1);
            out << "#line " << lineNo + 1 << " " << fileIndex << "\n";
        } else {
            out << line << "\n";
        }
    }
}

void expand(const std::string& name, std::ostringstream& out, std::vector<std::string>& files,
            int depth) {
    const char* text = findEmbedded(name);
    if (!text) throw GlError("shader file 'shaders/" + name + "' is not built into the program");
    if (depth > 8) throw GlError("shaders/" + name + ": #include nested too deeply");
    const int fileIndex = static_cast<int>(files.size());
    files.push_back("shaders/" + name);
    copyLines(name, text, 1, fileIndex, out, files, depth);
}

}  // namespace

std::string shaderSource(const std::string& name, const std::string& defines,
                         std::vector<std::string>& files) {
    const char* text = findEmbedded(name);
    if (!text) throw GlError("shader file 'shaders/" + name + "' is not built into the program");
    std::string src = text;
    // Keep #version first; defines and the shared light code follow it.
    const auto eol = src.find('\n');
    std::ostringstream out;
    out << src.substr(0, eol + 1) << defines;
    files.push_back("shaders/" + name);
    out << "#line 2 0\n";
    copyLines(name, src.substr(eol + 1), 2, 0, out, files, 0);
    return out.str();
}

ShaderProgram::ShaderProgram(const GlFunctions& gl,
                             std::vector<std::pair<GLenum, std::string>> stages,
                             const std::string& defines)
    : mGl(gl) {
    std::vector<ShaderStageSource> sources;
    std::vector<std::vector<std::string>> files;
    for (const auto& [type, file] : stages) {
        files.emplace_back();
        sources.push_back({type, "shaders/" + file, shaderSource(file, defines, files.back())});
    }
    build(sources, files);
}

ShaderProgram::ShaderProgram(const GlFunctions& gl, const std::vector<ShaderStageSource>& stages)
    : mGl(gl) {
    std::vector<std::vector<std::string>> files;
    for (const ShaderStageSource& s : stages) files.push_back({s.name});
    build(stages, files);
}

void ShaderProgram::build(const std::vector<ShaderStageSource>& stages,
                          const std::vector<std::vector<std::string>>& files) {
    std::vector<GLuint> shaders;
    auto cleanup = [&] {
        for (GLuint s : shaders) mGl.DeleteShader(s);
    };
    for (std::size_t k = 0; k < stages.size(); ++k) {
        const ShaderStageSource& stage = stages[k];
        mName += (mName.empty() ? "" : "+") + stage.name;
        GLuint s = mGl.CreateShader(stage.type);
        shaders.push_back(s);
        const char* ptr = stage.source.c_str();
        mGl.ShaderSource(s, 1, &ptr, nullptr);
        mGl.CompileShader(s);
        GLint ok = 0;
        mGl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
        if (!ok) {
            GLint len = 0;
            mGl.GetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
            std::string log(std::max(len, 1), '\0');
            mGl.GetShaderInfoLog(s, len, nullptr, log.data());
            std::string legend;
            for (std::size_t f = 0; f < files[k].size(); ++f)
                legend += (f ? ", " : "") + std::to_string(f) + " = " + files[k][f];
            cleanup();
            throw GlError("shader " + stage.name + " does not compile (source strings: " + legend +
                          "):\n" + log.c_str());
        }
    }
    mProgram = mGl.CreateProgram();
    for (GLuint s : shaders) mGl.AttachShader(mProgram, s);
    mGl.LinkProgram(mProgram);
    cleanup();
    GLint ok = 0;
    mGl.GetProgramiv(mProgram, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        mGl.GetProgramiv(mProgram, GL_INFO_LOG_LENGTH, &len);
        std::string log(std::max(len, 1), '\0');
        mGl.GetProgramInfoLog(mProgram, len, nullptr, log.data());
        mGl.DeleteProgram(mProgram);
        mProgram = 0;
        throw GlError("shader program " + mName + " does not link:\n" + log.c_str());
    }
}

ShaderProgram::~ShaderProgram() {
    mGl.DeleteProgram(mProgram);
}

GLint ShaderProgram::location(const std::string& name) {
    auto it = mLocations.find(name);
    if (it != mLocations.end()) return it->second;
    const GLint loc = mGl.GetUniformLocation(mProgram, name.c_str());
    mLocations.emplace(name, loc);  // -1 (optimised away) is fine: glUniform ignores it
    return loc;
}

void ShaderProgram::set(const std::string& name, const Eigen::Matrix3f& m) {
    mGl.UniformMatrix3fv(location(name), 1, GL_FALSE, m.data());
}

}  // namespace vitreo::render::impl
