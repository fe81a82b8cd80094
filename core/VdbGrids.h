// OpenVDB, with the grid types Vitreo stores (float density, Vec3f displacement, int32
// material index, bool pin mask) declared as explicitly instantiated: their Grid and Tree
// classes are compiled once, in VdbGridsFloatBool.cpp and VdbGridsVec3fInt32.cpp, instead of in
// every translation unit that uses them. Include this header instead of <openvdb/openvdb.h>.
//
// Why: a Grid's and a Tree's members are templates that each user would otherwise instantiate
// and optimise again, virtual functions and I/O included: with these declarations a unit that
// uses the grids mostly pays for parsing openvdb.h.
// Only Grid and Tree are declared: OpenVDB's node classes do not compile as whole explicit
// instantiations (LeafNode::str, RootNode's const NodeStruct), and they are what the users'
// inlined accessors need anyway.
#pragma once

#include <openvdb/openvdb.h>

/// `prefix`: `extern template` for the declaration, `template` for the definition.
#define VITREO_VDB_GRID_INSTANTIATION(prefix, GridT)                          \
    prefix class openvdb::tree::Tree<openvdb::GridT::TreeType::RootNodeType>; \
    prefix class openvdb::Grid<openvdb::GridT::TreeType>

VITREO_VDB_GRID_INSTANTIATION(extern template, FloatGrid);
VITREO_VDB_GRID_INSTANTIATION(extern template, BoolGrid);
VITREO_VDB_GRID_INSTANTIATION(extern template, Int32Grid);
VITREO_VDB_GRID_INSTANTIATION(extern template, Vec3fGrid);
