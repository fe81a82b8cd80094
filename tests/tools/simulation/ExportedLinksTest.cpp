// `vitreo simulate` checked from the outside (ExportedLinks.h) on every example scene and on
// a stiffer, thicker membrane: every link still present holds its limits in every frame, the
// torn masks agree with the metadata, mass goes only with cuts, and no link of a membrane
// tears while the blunt tip carries it.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "ExportedLinks.h"
#include "RunVitreo.h"

namespace vitreo::test {
namespace {

const std::filesystem::path kSource = VITREO_SOURCE_DIR;

std::vector<FrameLinks> simulateAndCheck(const std::filesystem::path& sceneFile,
                                         const std::string& name) {
    const std::filesystem::path dir = testOutputDir("exported-links-" + name);
    const RunResult run = runVitreo({"simulate", sceneFile.string(), "-o", dir.string(), "--quiet"});
    EXPECT_EQ(run.exitCode, 0) << run.all();
    const Scene scene = loadScene(sceneFile);
    std::vector<FrameLinks> frames = checkExportedLinks(scene, dir);
    EXPECT_EQ(int(frames.size()), scene.frames);
    for (const std::string& failure : linkFailures(frames)) ADD_FAILURE() << name << ": " << failure;
    long torn = 0;
    for (const FrameLinks& f : frames) {
        torn += f.metaTorn;
        EXPECT_EQ(f.membraneTorn, 0) << name << " frame " << f.frame;
    }
    std::printf("%s: %zu frames, %ld links torn, last frame %ld elements, membrane moved %.3f mm in z\n",
                name.c_str(), frames.size(), torn, frames.empty() ? 0L : frames.back().elements,
                frames.empty() ? 0.0 : frames.back().membraneMeanDzMm);
    return frames;
}

TEST(ExportedLinks, DefaultScene) {
    const auto frames = simulateAndCheck(kSource / "scenes/default.json", "default");
    ASSERT_FALSE(frames.empty());
    EXPECT_LT(frames.back().elements, frames.front().elements) << "the vitrector cut nothing";
}

TEST(ExportedLinks, SideCutaway) {
    simulateAndCheck(kSource / "scenes/side_cutaway.json", "side_cutaway");
}

TEST(ExportedLinks, Membrane) {
    simulateAndCheck(kSource / "scenes/membrane.json", "membrane");
}

TEST(ExportedLinks, StiffMembrane) {
    simulateAndCheck(kSource / "tests/tools/data/stiff_membrane.json", "stiff_membrane");
}

}  // namespace
}  // namespace vitreo::test
