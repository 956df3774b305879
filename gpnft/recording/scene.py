"""The 3D scene: MuJoCo geoms (primitives and meshes) as Rerun archetypes, where the camera looks and
what the plant kind adds (its ``camera`` and ``scene``, gpnft/plants/kinds.py)."""

from __future__ import annotations

import mujoco
import numpy as np
import rerun as rr

from ..plants.kinds import PLANT_KINDS
from ..plants.scene import DEFAULT_SCENE, KindScene
from .style import _MJ_DEFAULT_RGBA


def mesh_arrays(model: mujoco.MjModel, mesh: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices (V, 3) in the mesh frame (m), triangles (F, 3) indexing them, unit vertex normals (V, 3).

    The normals are the area-weighted mean of the adjacent faces' normals (MuJoCo orients faces
    outwards); a vertex without faces gets a zero normal.
    """
    va, nv = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
    fa, nf = int(model.mesh_faceadr[mesh]), int(model.mesh_facenum[mesh])
    verts = np.array(model.mesh_vert[va : va + nv], dtype=np.float64)
    faces = np.array(model.mesh_face[fa : fa + nf], dtype=np.int64)
    tri = verts[faces]
    face_n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])  # length = 2 x area
    normals = np.zeros_like(verts)
    for corner in range(3):
        np.add.at(normals, faces[:, corner], face_n)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    np.divide(normals, length, out=normals, where=length > 0)
    return verts, faces.astype(np.uint32), normals


def geom_rgba(model: mujoco.MjModel, g: int) -> np.ndarray:
    """The colour MuJoCo draws a geom in: its material's, unless the geom sets its own rgba."""
    rgba = np.array(model.geom_rgba[g], dtype=np.float32)
    mat = int(model.geom_matid[g])
    if mat >= 0 and np.array_equal(rgba, _MJ_DEFAULT_RGBA):
        rgba = np.array(model.mat_rgba[mat], dtype=np.float32)
    return rgba


class _Shapes:
    """Rerun archetypes for MuJoCo geoms; mesh arrays are extracted once per mesh."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self._meshes: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def of(self, g: int, colour: list[int]):
        m = self.model
        size = m.geom_size[g]
        gtype = m.geom_type[g]
        if gtype == mujoco.mjtGeom.mjGEOM_CAPSULE:
            return rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]], translations=[[0, 0, -size[1]]], colors=[colour])
        if gtype == mujoco.mjtGeom.mjGEOM_BOX:
            return rr.Boxes3D(half_sizes=[size], colors=[colour], fill_mode="solid")
        if gtype == mujoco.mjtGeom.mjGEOM_SPHERE:
            return rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], colors=[colour], fill_mode="solid")
        if gtype == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
            return rr.Ellipsoids3D(half_sizes=[size], colors=[colour], fill_mode="solid")
        if gtype == mujoco.mjtGeom.mjGEOM_CYLINDER:
            return rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], colors=[colour])
        if gtype == mujoco.mjtGeom.mjGEOM_PLANE and size[0] > 0 and size[1] > 0:  # size 0 = infinite: not drawn
            thin = 1e-3
            return rr.Boxes3D(half_sizes=[[size[0], size[1], thin]], centers=[[0, 0, -thin]], colors=[colour], fill_mode="solid")
        if gtype == mujoco.mjtGeom.mjGEOM_MESH and m.geom_dataid[g] >= 0:
            mesh = int(m.geom_dataid[g])
            if mesh not in self._meshes:
                self._meshes[mesh] = mesh_arrays(m, mesh)
            verts, faces, normals = self._meshes[mesh]
            return rr.Mesh3D(vertex_positions=verts, triangle_indices=faces, vertex_normals=normals, albedo_factor=colour)
        return None  # height fields, SDFs, plane of infinite size


def kind_camera(kind: str) -> dict | None:
    """The camera a plant kind declares (``PlantKind.camera``), or None (an unknown kind, too)."""
    declared = PLANT_KINDS.get(kind)
    return None if declared is None else declared.camera


def kind_scene(kind: str) -> KindScene:
    """What a plant kind adds to the 3D scene (``PlantKind.scene``; the default: the reference ghost)."""
    declared = PLANT_KINDS.get(kind)
    return DEFAULT_SCENE if declared is None else declared.scene


def scene_eye(kind: str, model: mujoco.MjModel | None) -> dict | None:
    """The 3D view's camera: the plant kind's own, else from MuJoCo's model extent."""
    eye = kind_camera(kind)
    if eye is not None:
        return eye
    if model is None:
        return None
    c = np.asarray(model.stat.center, dtype=float)
    e = float(model.stat.extent)
    return {"position": list(c + e * np.array([0.7, -1.0, 0.3])), "look_target": list(c), "eye_up": [0.0, 0.0, 1.0]}
