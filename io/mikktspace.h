// Tangent frames for normal maps where a glTF file gives none: the specification asks for
// MikkTSpace (Mikkelsen 2008, "Simulation of wrinkled surfaces revisited", §4.2), so that
// normal maps baked by the tools that use it come out as they were baked.
#pragma once

#include "renderer/scene.h"

namespace durer {

// Fills `mesh.tangents` (four per vertex: the unit tangent and the bitangent sign) from the
// positions, the vertex normals (face normals where the mesh has none) and texture-coordinate
// set `set`, by MikkTSpace's construction:
//  - vertices with the same position, normal and coordinates are one vertex;
//  - each triangle has a tangent, the direction of ∂p/∂s, and an orientation, whether
//    (∂p/∂s, ∂p/∂v, n) is right-handed with v = −t pointing up the image (glTF's t runs
//    down), which is the bitangent sign;
//  - at each vertex the triangles that share an edge through it and have the same
//    orientation form a group, whose tangent is the sum of its triangles' tangents, each
//    projected into the plane of the vertex normal and weighted by the triangle's angle at the
//    vertex (no split by angle, as MikkTSpace's default);
//  - a vertex used by several groups is split, one copy per group, so that a mirrored seam
//    (NormalTangentMirrorTest) keeps both of its frames.
// Triangles with degenerate coordinates take their vertex's group tangent or, alone, any
// tangent perpendicular to the normal.
void generate_mikktspace_tangents(TriangleMesh& mesh, int set);

}  // namespace durer
