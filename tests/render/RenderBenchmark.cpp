// vitreo_bench_render: the full frame (gel, eyeball, two instruments, lamp with shadows),
// its growth with grid and image size, and the renderer's volume samples per second against
// a bare llvmpipe 3D-texture sampling loop on the same context.
//
//   vitreo_bench_render --benchmark_filter=FullFrame     # median of 5 frames at 640x480
//   tests/render/bench_table.sh build-render              # one process per row: peak RSS
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdlib>
#include <memory>

#include "render/impl/GlFunctions.h"
#include "render/impl/ShaderProgram.h"
#include "tests/render/RenderTestScene.h"

namespace vitreo::render {
namespace {

GlContext& context() {
    static std::unique_ptr<GlContext> ctx = [] {
        const char* backend = std::getenv("VITREO_BENCH_GL");
        return createGlContext(backend ? parseGlBackend(backend) : GlBackend::OSMesa);
    }();
    return *ctx;
}

double peakRssMb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;
}

void runFrames(benchmark::State& state, int grid, int width, int height, bool countSamples) {
    test::FullScene scene(grid);
    RenderSettings rs;
    rs.width = width;
    rs.height = height;
    rs.countSamples = countSamples;
    if (const char* lv = std::getenv("VITREO_BENCH_LIGHT_RES"))
        rs.lightVolumeMaxDim = std::atoi(lv);
    if (const char* st = std::getenv("VITREO_BENCH_STEP")) rs.stepVoxels = float(std::atof(st));
    if (const char* a = std::getenv("VITREO_BENCH_AREA_SAMPLES"))
        rs.areaLightSamples = std::atoi(a);
    if (std::getenv("VITREO_BENCH_NO_SPECULAR")) scene.transfer.specular = 0.0f;
    if (std::getenv("VITREO_BENCH_NO_MESHES")) scene.meshes.clear();
    Renderer r(context(), rs);
    scene.load(r);
    r.render(scene.camera, scene.lights);  // warm-up: shader variants, texture residency
    double samples = 0, marchMs = 0, lightMs = 0, shadowMs = 0, meshMs = 0, readbackMs = 0;
    // The lamp moves by a micrometre from frame to frame, so that every frame makes its shadow
    // maps and light volumes anew, as when the instruments move (the renderer keeps them for
    // a frame whose lights, casters and gel are the last one's).
    Lights lights = scene.lights;
    int frame = 0;
    for (auto _ : state) {
        if (!lights.spots.empty()) lights.spots[0].position.x() += (frame++ % 2 ? -1e-3f : 1e-3f);
        Image img = r.render(scene.camera, lights);
        benchmark::DoNotOptimize(img.data);
        const FrameStats& s = r.lastFrameStats();
        samples += s.volumeSamples;
        marchMs += s.volumeMs;
        lightMs += s.lightVolumeMs;
        shadowMs += s.shadowMapMs;
        meshMs += s.meshMs;
        readbackMs += s.readbackMs;
    }
    const double n = double(state.iterations());
    state.counters["shadow_ms"] = shadowMs / n;
    state.counters["light_ms"] = lightMs / n;
    state.counters["mesh_ms"] = meshMs / n;
    state.counters["march_ms"] = marchMs / n;
    state.counters["readback_ms"] = readbackMs / n;
    state.counters["peak_rss_MB"] = peakRssMb();
    if (countSamples) state.counters["samples_per_s"] = samples / (marchMs / 1e3);
}

void FullFrame(benchmark::State& state) {
    runFrames(state, 128, 640, 480, false);
}
BENCHMARK(FullFrame)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(5)->UseRealTime();

void GridSize(benchmark::State& state) {
    runFrames(state, static_cast<int>(state.range(0)), 640, 480, false);
}
BENCHMARK(GridSize)
    ->Arg(64)
    ->Arg(96)
    ->Arg(128)
    ->Arg(192)
    ->Arg(256)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

void ImageSize(benchmark::State& state) {
    runFrames(state, 128, static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
              false);
}
BENCHMARK(ImageSize)
    ->Args({320, 240})
    ->Args({640, 480})
    ->Args({1280, 720})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

void VolumeSamples(benchmark::State& state) {
    runFrames(state, 128, 640, 480, true);
}
BENCHMARK(VolumeSamples)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// The gel changing under a still lamp and still instruments (a cut, suction at the tip): a
// block of 8^3 voxels at the middle of the 128^3 grid (local, Arg 0) or every voxel (Arg 1)
// made denser and lighter by turns. Each iteration uploads the gel and renders the frame; a
// local change makes only the light voxels whose rays towards the lamp cross it again.
void GelChange(benchmark::State& state) {
    test::FullScene scene(128);
    RenderSettings rs;
    Renderer r(context(), rs);
    scene.load(r);
    r.render(scene.camera, scene.lights);
    VolumeData gel = scene.gel;
    const bool whole = state.range(0) != 0;
    double lightMs = 0, frameMs = 0;
    int frame = 0;
    for (auto _ : state) {
        const float f = (frame++ % 2) ? 1.0f / 1.25f : 1.25f;
        if (whole) {
            for (float& v : gel.density) v *= f;
        } else {
            for (int z = 60; z < 68; ++z)
                for (int y = 60; y < 68; ++y)
                    for (int x = 60; x < 68; ++x) gel.at(x, y, z) *= f;
        }
        const auto t0 = std::chrono::steady_clock::now();
        r.setVolume(&gel);
        Image img = r.render(scene.camera, scene.lights);
        frameMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                       .count();
        benchmark::DoNotOptimize(img.data);
        lightMs += r.lastFrameStats().lightVolumeMs;
    }
    const double n = double(state.iterations());
    state.counters["light_ms"] = lightMs / n;
    state.counters["upload_and_frame_ms"] = frameMs / n;
}
BENCHMARK(GelChange)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

// The ceiling: every pixel takes 256 trilinear samples of a 128^3 R16F texture along a
// fixed ray and sums them; nothing else.
void BareTextureLoop(benchmark::State& state) {
    GlContext& ctx = context();
    ctx.makeCurrent();
    const impl::GlFunctions& gl = ctx.gl();
    const int w = 640, h = 480, n = 128, steps = 256;
    impl::ShaderProgram program(
        gl, {{GL_VERTEX_SHADER, "bare.vert",
              "#version 450 core\nvoid main() { vec2 p = vec2(float((gl_VertexID & 1) << 2) - "
              "1.0, float((gl_VertexID & 2) << 1) - 1.0); gl_Position = vec4(p, 0.0, 1.0); }\n"},
             {GL_FRAGMENT_SHADER, "bare.frag",
              "#version 450 core\nuniform sampler3D uTex; uniform vec2 uSize; uniform int "
              "uSteps;\nout vec4 outColor;\nvoid main() {\n vec2 uv = gl_FragCoord.xy / uSize;\n"
              " vec3 p = vec3(uv, 0.0), d = vec3(0.1 * (uv - 0.5), 1.0) / float(uSteps);\n"
              " float sum = 0.0;\n for (int i = 0; i < uSteps; ++i) { sum += texture(uTex, p).r; "
              "p += d; }\n outColor = vec4(sum / float(uSteps));\n}\n"}});
    std::vector<float> data(std::size_t(n) * n * n);
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = float(i % 97) / 97.0f;
    GLuint tex = 0, color = 0, fbo = 0, vao = 0;
    gl.GenTextures(1, &tex);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_3D, tex);
    gl.TexImage3D(GL_TEXTURE_3D, 0, GL_R16F, n, n, n, 0, GL_RED, GL_FLOAT, data.data());
    gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.GenTextures(1, &color);
    gl.BindTexture(GL_TEXTURE_2D, color);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    gl.GenFramebuffers(1, &fbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color, 0);
    gl.GenVertexArrays(1, &vao);
    gl.BindVertexArray(vao);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_3D, tex);
    program.use();
    program.set("uTex", 0);
    program.set("uSize", Eigen::Vector2f(float(w), float(h)));
    program.set("uSteps", steps);
    gl.Viewport(0, 0, w, h);
    gl.Disable(GL_DEPTH_TEST);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    gl.Finish();
    double seconds = 0;
    for (auto _ : state) {
        const auto t0 = std::chrono::steady_clock::now();
        gl.DrawArrays(GL_TRIANGLES, 0, 3);
        gl.Finish();
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    state.counters["samples_per_s"] = double(w) * h * steps * double(state.iterations()) / seconds;
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl.DeleteFramebuffers(1, &fbo);
    gl.DeleteTextures(1, &tex);
    gl.DeleteTextures(1, &color);
    gl.DeleteVertexArrays(1, &vao);
}
BENCHMARK(BareTextureLoop)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace
}  // namespace vitreo::render

BENCHMARK_MAIN();
