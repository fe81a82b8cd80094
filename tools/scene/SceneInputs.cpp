#include "tools/scene/SceneInputs.h"

#include "tools/scene/EyeModel.h"
#include "tools/scene/VitreousField.h"

namespace vitreo {

void checkSceneInputs(const Scene& scene, bool gel) {
    buildEyeMeshes(scene);  // decodes the fundus photograph too
    if (gel) buildVitreous(scene);
}

}  // namespace vitreo
