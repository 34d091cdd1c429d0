#pragma once
/// \file mesh_io.h
/// \brief Reading meshes from OFF, OBJ and PLY files (SPEC 1). Polygons are fan-triangulated
/// and each triangle remembers the polygon it came from.

#include "meshseg/mesh.h"

#include <string>

namespace meshseg {

struct LoadedMesh {
  MatrixX3d V;           ///< #V by 3 positions as in the file
  MatrixX3i F;           ///< #F by 3 triangles
  VectorXi face_source;  ///< #F index of the file's polygon each triangle comes from
};

/// \brief Read an OFF, OBJ or PLY (ASCII or binary) file; the format is taken from the
/// extension (case-insensitive).
/// \throw InvalidInput when the file is missing, of an unknown extension, malformed, or holds
///   a polygon with fewer than 3 vertices or an index out of range. The arrays are not
///   validated as a mesh here: Mesh::from_arrays does that.
LoadedMesh load_mesh_file(const std::string& path);

}  // namespace meshseg
