#include "tools/scene/SceneInputs.h"

#include "core/Error.h"
#include "tools/common/ReadFile.h"
#include "tools/imaging/ImageFile.h"
#include "tools/scene/EyeModel.h"
#include "tools/scene/VitreousField.h"

namespace vitreo {

void checkSceneInputs(const Scene& scene, bool gel) {
    buildEyeMeshes(scene);
    if (scene.eye.fundus != "procedural") {
        try {
            decodeImageBytes(readFileBytes(scene.eye.fundus), scene.eye.fundus);
        } catch (const Error& e) {
            throw InputError(scene.file.string() + ": /eye/fundus_image: " + e.what());
        }
    }
    if (gel) buildVitreous(scene);
}

}  // namespace vitreo
