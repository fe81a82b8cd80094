// `vitreo simulate` checked from the outside (ExportedLinks.h) on every example scene and on
// a stiffer, thicker membrane: every link still present holds its limits in every frame, the
// torn masks agree with the metadata, mass goes only with cuts, and no link of a membrane
// tears while the blunt tip carries it.
#include <gtest/gtest.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <cstdio>
#include <string>

#include "ExportedLinks.h"
#include "RunVitreo.h"
#include "tools/common/AtomicFile.h"
#include "tools/common/ReadFile.h"

namespace vitreo::test {
namespace {

const std::filesystem::path kSource = VITREO_SOURCE_DIR;

std::vector<FrameLinks> simulateAndCheck(const std::filesystem::path& sceneFile,
                                         const std::string& name) {
    const std::filesystem::path dir = testOutputDir("exported-links-" + name);
    const RunResult run =
        runVitreo({"simulate", sceneFile.string(), "-o", dir.string(), "--quiet"});
    EXPECT_EQ(run.exitCode, 0) << run.all();
    const Scene scene = loadScene(sceneFile);
    std::vector<FrameLinks> frames = checkExportedLinks(scene, dir);
    EXPECT_EQ(int(frames.size()), scene.frames);
    for (const std::string& failure : linkFailures(frames))
        ADD_FAILURE() << name << ": " << failure;
    long torn = 0;
    for (const FrameLinks& f : frames) {
        torn += f.metaTorn;
        EXPECT_EQ(f.membraneTorn, 0) << name << " frame " << f.frame;
    }
    std::printf(
        "%s: %zu frames, %ld links torn, last frame %ld elements, membrane moved %.3f mm in z\n",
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

// Whether grid `name` of both files has the same active voxels with the same values.
template <class Grid>
bool sameVoxels(openvdb::io::File& a, openvdb::io::File& b, const char* name) {
    const auto ga = openvdb::gridPtrCast<Grid>(a.readGrid(name));
    const auto gb = openvdb::gridPtrCast<Grid>(b.readGrid(name));
    if (!ga || !gb || ga->activeVoxelCount() != gb->activeVoxelCount()) return false;
    auto acc = gb->getConstAccessor();
    for (auto it = ga->cbeginValueOn(); it; ++it) {
        typename Grid::ValueType v;
        if (!acc.probeValue(it.getCoord(), v) || !(v == *it)) return false;
    }
    return true;
}

// Same scene, same grids, whatever the thread count: the default scene's first 9 frames on one
// worker thread and on all of them (the files differ only in their timing metadata).
TEST(ExportedLinks, SameGridsWhateverTheThreadCount) {
    const std::filesystem::path one = testOutputDir("threads-1"),
                                all = testOutputDir("threads-all");
    const std::string scene = (kSource / "scenes/default.json").string();
    for (const auto& [dir, env] :
         {std::pair{one, std::string("VITREO_THREADS=1")}, std::pair{all, std::string()}}) {
        const RunResult run =
            runVitreo({"simulate", scene, "-o", dir.string(), "--frames", "0:8", "--quiet"}, env);
        ASSERT_EQ(run.exitCode, 0) << run.all();
    }
    openvdb::initialize();
    for (int f = 0; f <= 8; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.vdb", f);
        openvdb::io::File a((one / name).string()), b((all / name).string());
        a.open();
        b.open();
        EXPECT_TRUE(sameVoxels<openvdb::FloatGrid>(a, b, "density")) << name;
        EXPECT_TRUE(sameVoxels<openvdb::Vec3fGrid>(a, b, "displacement")) << name;
        EXPECT_TRUE(sameVoxels<openvdb::Int32Grid>(a, b, "material")) << name;
        EXPECT_TRUE(sameVoxels<openvdb::Int32Grid>(a, b, "torn")) << name;
    }
}

// The vacuum sweep: the default scene's first 12 frames at three vacuums; the vitrector cuts
// more gel per frame with more vacuum (the suction draws it into the port through its links).
TEST(ExportedLinks, MoreVacuumCutsMore) {
    std::string text = readFileText(kSource / "scenes/default.json");
    // Written elsewhere: its meshes by absolute path.
    for (std::size_t at = 0; (at = text.find("\"meshes/", at)) != std::string::npos;) {
        const std::string absolute = "\"" + (kSource / "scenes/meshes/").string();
        text.replace(at, 8, absolute);
        at += absolute.size();
    }
    const std::string key = "\"vacuum_mmhg\": 300";
    ASSERT_NE(text.find(key), std::string::npos);
    long previous = -1;
    for (const int vacuum : {100, 300, 600}) {
        std::string variant = text;
        variant.replace(variant.find(key), key.size(),
                        "\"vacuum_mmhg\": " + std::to_string(vacuum));
        const std::filesystem::path dir = testOutputDir("vacuum-" + std::to_string(vacuum));
        std::filesystem::create_directories(dir);
        const std::filesystem::path scene = dir / "scene.json";
        writeTextAtomically(scene, variant);
        const RunResult run = runVitreo({"simulate", scene.string(), "-o", (dir / "cache").string(),
                                         "--frames", "0:11", "--quiet"});
        ASSERT_EQ(run.exitCode, 0) << run.all();
        const std::vector<FrameLinks> frames = checkExportedLinks(loadScene(scene), dir / "cache");
        for (const std::string& failure : linkFailures(frames))
            ADD_FAILURE() << vacuum << " mmHg: " << failure;
        long cut = 0;
        for (std::size_t i = 1; i < frames.size(); ++i) cut += frames[i].metaCut;
        std::printf("vacuum %d mmHg: %ld elements cut in frames 1-11\n", vacuum, cut);
        EXPECT_GT(cut, previous) << vacuum << " mmHg";
        previous = cut;
    }
}

}  // namespace
}  // namespace vitreo::test
