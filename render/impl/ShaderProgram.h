// A linked GLSL program built from embedded shader files, with `#include "x.glsl"` expanded
// and defines inserted after #version. Errors throw GlError naming the file and the log.
#pragma once

#include <Eigen/Core>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "render/impl/GlFunctions.h"

namespace vitreo::render::impl {

/// The source of shaders/`name` with its includes expanded; throws GlError if unknown.
/// `files` receives the file name of each GLSL source-string number used in #line.
std::string shaderSource(const std::string& name, const std::string& defines,
                         std::vector<std::string>& files);

/// One stage given as source text; `name` appears in errors.
struct ShaderStageSource {
    GLenum type;
    std::string name;
    std::string source;
};

class ShaderProgram {
public:
    /// From source text (tests; generated code).
    ShaderProgram(const GlFunctions& gl, const std::vector<ShaderStageSource>& stages);
    /// stages: (GL_VERTEX_SHADER / GL_FRAGMENT_SHADER / GL_COMPUTE_SHADER, file name)
    ShaderProgram(const GlFunctions& gl, std::vector<std::pair<GLenum, std::string>> stages,
                  const std::string& defines = "");
    ~ShaderProgram();
    ShaderProgram(const ShaderProgram&) = delete;
    ShaderProgram& operator=(const ShaderProgram&) = delete;

    void use() const { mGl.UseProgram(mProgram); }
    GLint location(const std::string& name);

    void set(const std::string& name, int v) { mGl.Uniform1i(location(name), v); }
    void set(const std::string& name, float v) { mGl.Uniform1f(location(name), v); }
    void set(const std::string& name, const Eigen::Vector2f& v) {
        mGl.Uniform2f(location(name), v.x(), v.y());
    }
    void set(const std::string& name, const Eigen::Vector3f& v) {
        mGl.Uniform3f(location(name), v.x(), v.y(), v.z());
    }
    void set(const std::string& name, const Eigen::Matrix4f& m) {
        mGl.UniformMatrix4fv(location(name), 1, GL_FALSE, m.data());  // column-major
    }
    void set(const std::string& name, const Eigen::Matrix3f& m);

private:
    void build(const std::vector<ShaderStageSource>& stages,
               const std::vector<std::vector<std::string>>& files);

    const GlFunctions& mGl;
    GLuint mProgram = 0;
    std::string mName;
    std::unordered_map<std::string, GLint> mLocations;
};

}  // namespace vitreo::render::impl
