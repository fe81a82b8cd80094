// libFuzzer target for the scene reader: any bytes as a scene file's text. The contract is the
// program's: a scene is either read or refused with one of the error family; anything else (a
// crash, another exception, a sanitizer report, a runaway allocation) is a finding.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "core/Error.h"
#include "tools/scene/Scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // Named as if in scenes/, so that the example scenes' relative mesh paths resolve; the
    // file itself is never written.
    static const std::filesystem::path file =
        std::filesystem::path(VITREO_SCENES_DIR) / "fuzz-input.json";
    try {
        const vitreo::Scene scene =
            vitreo::loadSceneText(std::string(reinterpret_cast<const char*>(data), size), file);
        // What every command computes from a scene before its first frame: the frame files'
        // names and the camera and poses at the first and last frame.
        (void)scene.outputPattern.fileName(0);
        (void)scene.outputPattern.fileName(scene.frames - 1);
        for (const double t : {0.0, double(scene.frames - 1) / scene.fps}) {
            (void)vitreo::cameraAt(scene.camera, t);
            for (const vitreo::InstrumentSpec& instrument : scene.instruments)
                (void)vitreo::poseAt(instrument.keys, t);
        }
    } catch (const vitreo::Error&) {
        // Refused with a message: the contract holds.
    }
    return 0;
}
