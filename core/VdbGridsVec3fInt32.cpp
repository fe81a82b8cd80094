// The explicit instantiations declared in VdbGrids.h (see VdbGridsFloatBool.cpp): here the Vec3f
// displacement and int32 material index grids.
#include "core/VdbGrids.h"

VITREO_VDB_GRID_INSTANTIATION(template, Vec3fGrid);
VITREO_VDB_GRID_INSTANTIATION(template, Int32Grid);
