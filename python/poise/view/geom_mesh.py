"""A MuJoCo geom as a triangle mesh in its own frame (vertices [m], faces as vertex indices) and its colour,
for viewers that draw triangles (web). Mesh geoms take the model's mesh (model.mesh_vert / mesh_face, already
in the geom's frame); boxes, spheres, capsules, cylinders and ellipsoids are tessellated with trimesh
(z the long axis, as MuJoCo's). Planes are the floor (drawn as a grid), height fields and SDFs are not drawn."""
from __future__ import annotations

import numpy as np

# MuJoCo's default geom rgba: a geom still at it takes its material's colour (as MuJoCo's own renderer does).
_DEFAULT_RGBA = (0.5, 0.5, 0.5, 1.0)
# MuJoCo's viewers show geom groups 0–2 by default; higher groups hold hidden (e.g. collision-only) shapes.
VISIBLE_GROUPS = (0, 1, 2)


def geom_triangles(model, g: int):
    """(vertices (V × 3) [m], faces (F × 3)) of geom g in its own frame, or None for a type drawn otherwise
    (plane) or not at all (height field, SDF)."""
    import mujoco
    import trimesh

    T = mujoco.mjtGeom
    kind, size = int(model.geom_type[g]), np.asarray(model.geom_size[g], float)
    if kind == T.mjGEOM_MESH:
        mesh = int(model.geom_dataid[g])
        v0, nv = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
        f0, nf = int(model.mesh_faceadr[mesh]), int(model.mesh_facenum[mesh])
        return np.array(model.mesh_vert[v0:v0 + nv], float), np.array(model.mesh_face[f0:f0 + nf], np.uint32)
    if kind == T.mjGEOM_BOX:
        shape = trimesh.creation.box(extents=2 * size)  # size: half extents
    elif kind == T.mjGEOM_SPHERE:
        shape = trimesh.creation.icosphere(subdivisions=2, radius=size[0])
    elif kind == T.mjGEOM_ELLIPSOID:
        shape = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        shape.vertices *= size  # size: the three semi-axes
    elif kind == T.mjGEOM_CAPSULE:
        shape = trimesh.creation.capsule(height=2 * size[1], radius=size[0], count=[16, 16])  # size: r, half length
    elif kind == T.mjGEOM_CYLINDER:
        shape = trimesh.creation.cylinder(radius=size[0], height=2 * size[1], sections=24)
    else:
        return None
    return np.asarray(shape.vertices, float), np.asarray(shape.faces, np.uint32)


def geom_rgba(model, g: int) -> np.ndarray:
    """Geom g's colour, RGBA in 0–1: its own rgba, or its material's when the geom's is MuJoCo's default."""
    rgba = np.asarray(model.geom_rgba[g], float)
    mat = int(model.geom_matid[g])
    if mat >= 0 and np.allclose(rgba, _DEFAULT_RGBA):
        return np.asarray(model.mat_rgba[mat], float)
    return rgba


def is_visible(model, g: int) -> bool:
    """Whether MuJoCo's viewer shows geom g by default (its group is shown and it is not fully transparent)."""
    return int(model.geom_group[g]) in VISIBLE_GROUPS and geom_rgba(model, g)[3] > 0
