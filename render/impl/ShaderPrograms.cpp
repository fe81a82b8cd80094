// Compiling the renderer's programs from the embedded shaders/ files.
#include "render/impl/ShaderPrograms.h"

#include <string>
#include <utility>
#include <vector>

#include "render/impl/TextureUnits.h"

namespace vitreo::render::impl {

namespace {

std::string commonDefines() {
    return "#define MAX_LIGHTS " + std::to_string(kMaxLights) + "\n#define MAX_AREA_SAMPLES " +
           std::to_string(kMaxAreaSamples) + "\n#define TILE " + std::to_string(kShadowTile) +
           "\n#define DENSITY_RECORDS_UNIT " + std::to_string(kImageDensityRecords) + "\n";
}

using Stages = std::vector<std::pair<GLenum, std::string>>;

void bindSamplerUnits(ShaderProgram& p) {
    p.use();
    p.set("uOccupancy", kUnitOccupancy);
    p.set("uOpaqueColor", kUnitOpaqueColor);
    p.set("uOpaqueDepth", kUnitOpaqueDepth);
    p.set("uTexture", kUnitMaterial);
    p.set("uLinear", kUnitLinear);
    p.set("uInScatter", kUnitInScatter);
    p.set("uHighlight", kUnitHighlight);
    for (int i = 0; i < kMaxLights; ++i) {
        const std::string k = "[" + std::to_string(i) + "]";
        p.set("uShadowDepth" + k, kUnitShadowDepth + i);
        p.set("uShadowCompare" + k, kUnitShadowCompare + i);
        p.set("uLightVolume" + k, kUnitLightVolume + i);
        p.set("uAreaShadow" + k, kUnitAreaShadow + i);
        p.set("uAreaTiles" + k, kUnitAreaTiles + i);
    }
}

}  // namespace

ShaderPrograms::ShaderPrograms(const GlFunctions& gl) {
    const std::string defines = commonDefines();
    labels = std::make_unique<ShaderProgram>(
        gl, Stages{{GL_VERTEX_SHADER, "mesh.vert"}, {GL_FRAGMENT_SHADER, "labels.frag"}}, defines);
    shadow = std::make_unique<ShaderProgram>(
        gl, Stages{{GL_VERTEX_SHADER, "shadow.vert"}, {GL_FRAGMENT_SHADER, "shadow.frag"}},
        defines);
    encode = std::make_unique<ShaderProgram>(
        gl, Stages{{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "encode.frag"}},
        defines);
    shadowTiles = std::make_unique<ShaderProgram>(
        gl, Stages{{GL_COMPUTE_SHADER, "shadowtiles.comp"}}, defines);
    for (ShaderProgram* p : {labels.get(), encode.get()}) bindSamplerUnits(*p);
}

namespace {

// `slot` compiled with `extra` defines on first use, its samplers bound.
ShaderProgram& compiled(std::unique_ptr<ShaderProgram>& slot, const GlFunctions& gl,
                        const Stages& stages, const std::string& extra) {
    if (!slot) {
        slot = std::make_unique<ShaderProgram>(gl, stages, commonDefines() + extra);
        bindSamplerUnits(*slot);
    }
    return *slot;
}

std::string define(const char* name, int value) {
    return std::string("#define ") + name + " " + std::to_string(value) + "\n";
}

}  // namespace

ShaderProgram& ShaderPrograms::mesh(const GlFunctions& gl, int lights, bool visibility) {
    return compiled(
        mMesh[lights][visibility ? 1 : 0], gl,
        {{GL_VERTEX_SHADER, "mesh.vert"}, {GL_FRAGMENT_SHADER, "mesh.frag"}},
        define("LIGHT_COUNT", lights) + (visibility ? define("VISIBILITY_OUT", 1) : std::string()));
}

ShaderProgram& ShaderPrograms::lightVolume(const GlFunctions& gl, int slot) {
    return compiled(mLightVolume[slot], gl, {{GL_COMPUTE_SHADER, "lightvolume.comp"}},
                    define("LIGHT_SLOT", slot));
}

ShaderProgram& ShaderPrograms::inScatter(const GlFunctions& gl, int lights) {
    return compiled(mInScatter[lights], gl, {{GL_COMPUTE_SHADER, "inscatter.comp"}},
                    define("LIGHT_COUNT", lights));
}

ShaderProgram& ShaderPrograms::volume(const GlFunctions& gl, GelHighlights highlights) {
    const int h = static_cast<int>(highlights);
    return compiled(mVolume[h], gl,
                    {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "volume.frag"}},
                    define("GEL_HIGHLIGHTS", h));
}

}  // namespace vitreo::render::impl
