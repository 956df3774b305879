"""Rerun recordings of one or several rollouts: time series, a 3D scene, a blueprint, docs.

Entity tree (the same for every scenario; ``<c>`` is the controller name, ``<axis>`` the
joint or axis name, e.g. ``j1`` or ``x``)::

    /plant/q/<axis>/<c>            measured position (rad or m)
    /plant/qd/<axis>/<c>           measured velocity
    /reference/q/<axis>            q_d(t)
    /reference/qd/<axis>           q_d'(t)
    /error/position/<axis>/<c>     δ1 = q - q_d
    /error/velocity/<axis>/<c>     δ2 = q' - q_d'
    /control/u/<axis>/<c>          applied generalised force (N m or N)
    /disturbance/u_d/<axis>        u_d(t)
    /sliding/s/<axis>/<c>          sliding variable (sliding-mode controllers)
    /disturbance/d/<axis>/<c>      true lumped disturbance d = q'' - H0^-1 u (every controller)
    /observer/d_hat/<axis>/<c>     a non-GP estimate of d (ESO-NTSM's z3, the oracle)
    /gp/truth/<axis>/<c>           true d, beside the GP of the same run
    /gp/mean/<axis>/<c>            GP mean μ
    /gp/upper|lower/<axis>/<c>     μ ± 2σ
    /<entity>/<label>/<c>          extra series of a run: ``Rollout.extras["series"]``, a dict
                                   {entity: (labels, values (steps, len(labels)))}
    /world/<c>/bodies/<body>/<geom>   MuJoCo geoms (primitives and meshes), animated by the body poses
    /world/reference/bodies/...    the desired configuration as a translucent ghost (arms)
    /world/<c>/path, /world/<c>/thrust, /world/target   (rendezvous)
    /docs/scenario, /docs/controllers/<c>, /docs/gp, /docs/metrics   static text

Geoms of MuJoCo's visible groups 0-2 are drawn (3 and above hold collision and helper geoms,
hidden by MuJoCo's own viewer too): capsules, boxes, spheres, ellipsoids, cylinders, finite
planes, and meshes from the compiled arrays (``mesh_vert``/``mesh_face``, area-weighted vertex
normals). Which series a controller has (sliding variable, GP band, another estimate of d) is
decided from its first ``DECIDE_S`` seconds, so a recording made after the run and one streamed
while it runs have the same entities.

Two writers share the code: :func:`write_recording` sends whole columns after the runs;
:class:`LiveRecording` sends the same columns in chunks while simulating, to a Rerun viewer
(gRPC) and to the ``.rrd`` file at once. Everything time-varying is on the ``time`` timeline
(seconds). Files are written to a temporary name and renamed when complete.
"""

from __future__ import annotations

import json
import math
import os
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import urlparse

import mujoco
import numpy as np
import rerun as rr
import rerun.blueprint as rrb
import yaml

from .config import Scenario
from .errors import GpnftError
from .files import atomic_path
from .sim.loop import CHUNK_S, TIMING_SERIES, Rollout
from .versions import versions

TIMELINE = "time"
PALETTE = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (255, 127, 14),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
]
THRUST_SCALE = 0.5  # m of arrow per N of thrust in the 3D view
VISIBLE_GROUPS = 3  # geom groups 0..2 are drawn, as in MuJoCo's viewer
DECIDE_S = 0.1  # s of a run that decide which optional series a controller has (<= a live chunk)
LIVE_CHUNK_S = CHUNK_S  # s of simulated time per live chunk (simulate's default)
LIVE_MIN_INTERVAL_S = 0.05  # s of wall time between live sends at least: a fast run sends larger chunks
DEFAULT_URL = "rerun+http://127.0.0.1:9876/proxy"  # where a default Rerun viewer listens
_MJ_DEFAULT_RGBA = np.array([0.5, 0.5, 0.5, 1.0], dtype=np.float32)  # MuJoCo's geom rgba default
_GP_ROOTS = ("/gp/mean", "/gp/upper", "/gp/lower", "/gp/truth")


def controller_colour(i: int) -> tuple[int, int, int]:
    return PALETTE[i % len(PALETTE)]


def _quat_xyzw(wxyz: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(wxyz[..., [1, 2, 3, 0]])


def _name(model: mujoco.MjModel, obj: mujoco.mjtObj, i: int, prefix: str) -> str:
    return mujoco.mj_id2name(model, obj, i) or f"{prefix}{i}"


# ----------------------------------------------------------------------------- geometry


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


# ----------------------------------------------------------------------------- blueprint

# default cameras: the arm's x-z plane seen from -y; the chaser's approach seen from above the track
_EYES = {
    "two_link_arm": {"position": [0.25, -1.0, 0.35], "look_target": [0.25, 0.0, 0.25], "eye_up": [0.0, 0.0, 1.0]},
    "cw_chaser": {"position": [150.0, -110.0, 110.0], "look_target": [40.0, 30.0, 25.0], "eye_up": [0.0, 0.0, 1.0]},
}


def scene_eye(kind: str, model: mujoco.MjModel | None) -> dict | None:
    """The 3D view's camera: tuned for the two benchmarks, else from MuJoCo's model extent."""
    if kind in _EYES:
        return _EYES[kind]
    if model is None:
        return None
    c = np.asarray(model.stat.center, dtype=float)
    e = float(model.stat.extent)
    return {"position": list(c + e * np.array([0.7, -1.0, 0.3])), "look_target": list(c), "eye_up": [0.0, 0.0, 1.0]}


def grid_columns(n: int) -> int | None:
    """Columns of a per-axis grid of n plots: Rerun's own layout up to 3, then at most 4 rows."""
    return None if n <= 3 else max(2, math.ceil(n / 4))


def blueprint(
    axes: list[str],
    controllers: list[str],
    kind: str,
    with_gp: bool,
    eye: dict | None = None,
    extra_entities: list[str] = (),
    active_tab: str | None = None,
) -> rrb.Blueprint:
    """Views reproducing the paper's figures, one tab each, one plot per axis in a grid.

    ``eye`` overrides the default camera of the 3D scene; ``extra_entities`` (from
    ``Rollout.extras["series"]``) get one plot each in an "Extra series" tab. ``active_tab``
    names the tab shown first (default the first).
    """
    cols = grid_columns(len(axes))

    def per_axis(prefixes: list[str], tab: str, view: str | None = None, extra: str | None = None) -> rrb.Grid:
        views = []
        for a in axes:
            contents = [f"{p}/{a}/**" for p in prefixes]
            if extra:
                contents.append(f"{extra}/{a}")
            views.append(rrb.TimeSeriesView(name=f"{view or tab} {a}", origin="/", contents=contents))
        return rrb.Grid(*views, name=tab, grid_columns=cols)

    tabs = [
        per_axis(["/error/position"], "Position error"),
        per_axis(["/error/velocity"], "Velocity error"),
        per_axis(["/plant/q"], "Tracking", extra="/reference/q"),
        per_axis(["/control/u"], "Control input"),
        per_axis(["/sliding/s"], "Sliding variable"),
    ]
    if with_gp:
        tabs.append(per_axis(list(_GP_ROOTS), "GP vs true d", "GP prediction"))
    tabs.append(per_axis(["/disturbance/d", "/observer/d_hat"], "Lumped disturbance d", "Lumped disturbance"))
    if extra_entities:
        tabs.append(
            rrb.Grid(
                *(rrb.TimeSeriesView(name=p.strip("/"), origin="/", contents=[f"{p}/**"]) for p in extra_entities),
                name="Extra series",
            )
        )
    eye = eye or _EYES.get(kind)
    tabs.append(rrb.Spatial3DView(name="3D scene", origin="/world", eye_controls=rrb.EyeControls3D(**eye) if eye else None))
    docs = [
        rrb.TextDocumentView(name="Metrics", origin="/docs/metrics"),
        rrb.TextDocumentView(name="Scenario", origin="/docs/scenario"),
    ]
    docs += [rrb.TextDocumentView(name=f"{c} parameters", origin=f"/docs/controllers/{c}") for c in controllers]
    if with_gp:
        docs.append(rrb.TextDocumentView(name="GP model", origin="/docs/gp"))
    tabs.append(rrb.Tabs(*docs, name="Docs"))
    names = [t.name for t in tabs]
    if active_tab is not None and active_tab not in names:
        raise ValueError(f"no tab '{active_tab}' (tabs: {', '.join(names)})")
    active = None if active_tab is None else names.index(active_tab)  # Rerun matches containers by index
    return rrb.Blueprint(rrb.Tabs(*tabs, active_tab=active), collapse_panels=False)


# ----------------------------------------------------------------------------- writing


def _has_gp(ro: Rollout, j: int, rows: slice) -> bool:
    return bool(np.all(np.isfinite(ro.mu[rows, j])) and np.any(ro.var[rows, j] > 0))


def _has_estimate(ro: Rollout, j: int, rows: slice) -> bool:
    return bool(np.all(np.isfinite(ro.mu[rows, j])) and np.any(ro.mu[rows, j] != 0))


def _extra_series(ro: Rollout) -> dict[str, tuple[list[str], np.ndarray]]:
    """``ro.extras["series"]`` checked: entity paths with a leading '/', values (rows >= steps, labels)."""
    out = {}
    for entity, item in (ro.extras.get("series") or {}).items():
        labels, values = item
        values = np.asarray(values, dtype=np.float64)
        if values.ndim == 1:
            values = values[:, None]
        if values.ndim != 2 or values.shape[1] != len(labels) or values.shape[0] < ro.steps:
            raise ValueError(
                f"extras series '{entity}' of {ro.controller}: values must be (steps, len(labels)) = "
                f"({ro.steps}, {len(labels)}), got {values.shape}"
            )
        out["/" + str(entity).strip("/")] = ([str(x) for x in labels], values[: ro.steps])
    return out


def extra_entities(rollouts: list[Rollout]) -> list[str]:
    """Entity paths of every extra series the rollouts carry, in first-seen order."""
    seen: dict[str, None] = {}
    for ro in rollouts:
        for p in _extra_series(ro):
            seen[p] = None
    return list(seen)


class _Writer:
    """Logs rollouts of one scenario into a recording stream, chunk by chunk.

    ``begin`` logs what is known before any run (scenario text, every controller's geoms);
    ``chunk`` the rows [k0, k0 + len(chunk.t)) of controller i's run (a whole run is one chunk);
    ``finish`` what is known only after the runs (status, metrics, GP info, extra series).
    """

    def __init__(self, rec: rr.RecordingStream, scenario: Scenario, model: mujoco.MjModel, controllers: list[str]):
        self.rec = rec
        self.sc = scenario
        self.model = model
        self.controllers = controllers
        sim = scenario.simulation
        self.stride = max(1, int(round(1.0 / (sim.record_hz * sim.dt)))) if sim.record_hz else 1
        self.decide_rows = max(1, int(round(DECIDE_S / sim.dt)))
        self.shapes = _Shapes(model)
        self.bodies: dict[str, list[int]] = {}
        self.kinds: dict[str, list[tuple[bool, str | None]]] = {}

    # -- helpers
    def _style(self, path: str, name: str, colour, width: float = 1.5) -> None:
        rr.log(path, rr.SeriesLines(colors=[colour], names=[name], widths=[width]), static=True, recording=self.rec)

    def _send(self, path: str, t: np.ndarray, values: np.ndarray, k0: int) -> None:
        """Rows of global index k0 + i with (k0 + i) % stride == 0."""
        first = (-k0) % self.stride
        if first >= len(t):
            return
        rr.send_columns(
            path,
            indexes=[rr.TimeColumn(TIMELINE, duration=np.ascontiguousarray(t[first :: self.stride]))],
            columns=rr.Scalars.columns(scalars=np.ascontiguousarray(values[first :: self.stride], dtype=np.float64)),
            recording=self.rec,
        )

    def _log_geoms(self, root: str, alpha: float | None = None) -> list[int]:
        """Every visible geom as a static shape under root/bodies/<body>/<geom>; returns animated bodies."""
        m = self.model
        bodies = set()
        for g in range(m.ngeom):
            if m.geom_group[g] >= VISIBLE_GROUPS:
                continue
            rgba = geom_rgba(m, g)
            if alpha is not None:
                rgba[3] = alpha * rgba[3]
            if rgba[3] <= 0:
                continue
            shape = self.shapes.of(g, [int(round(255 * c)) for c in rgba])
            if shape is None:
                continue
            b = int(m.geom_bodyid[g])
            path = (
                f"{root}/bodies/{_name(m, mujoco.mjtObj.mjOBJ_BODY, b, 'body')}/{_name(m, mujoco.mjtObj.mjOBJ_GEOM, g, 'geom')}"
            )
            rr.log(
                path,
                rr.Transform3D(translation=m.geom_pos[g], quaternion=_quat_xyzw(m.geom_quat[g])),
                static=True,
                recording=self.rec,
            )
            rr.log(path, shape, static=True, recording=self.rec)
            if b != 0:
                bodies.add(b)
        return sorted(bodies)

    def _animate(self, root: str, t: np.ndarray, xpos: np.ndarray, xquat: np.ndarray) -> None:
        if not len(t):
            return
        for b in self.bodies[root]:
            rr.send_columns(
                f"{root}/bodies/{_name(self.model, mujoco.mjtObj.mjOBJ_BODY, b, 'body')}",
                indexes=[rr.TimeColumn(TIMELINE, duration=np.ascontiguousarray(t))],
                columns=rr.Transform3D.columns(translation=np.ascontiguousarray(xpos[:, b]), quaternion=_quat_xyzw(xquat[:, b])),
                recording=self.rec,
            )

    def _ghost_poses(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        m = self.model
        data = mujoco.MjData(m)
        xpos = np.zeros((len(q), m.nbody, 3))
        xquat = np.zeros((len(q), m.nbody, 4))
        for i, qi in enumerate(q):
            data.qpos[:] = qi
            mujoco.mj_kinematics(m, data)
            xpos[i] = data.xpos
            xquat[i] = data.xquat
        return xpos, xquat

    def _doc(self, path: str, text: str) -> None:
        rr.log(path, rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN), static=True, recording=self.rec)

    # -- the three phases
    def begin(self) -> None:
        sc = self.sc
        self._doc(
            "/docs/scenario",
            f"# Scenario `{sc.name}`\n\n{sc.description}\n\nSource: `{sc.source}`\n\n"
            f"Versions: {', '.join(f'{k} {v}' for k, v in versions().items())}\n\n"
            f"```yaml\n{yaml.safe_dump(sc.raw, sort_keys=False)}```\n",
        )
        if sc.plant.kind == "cw_chaser":
            rr.log(
                "/world/target",
                rr.Points3D([[0, 0, 0]], radii=[1.0], colors=[(255, 60, 60)], labels=["target"]),
                static=True,
                recording=self.rec,
            )
        else:
            self.bodies["/world/reference"] = self._log_geoms("/world/reference", alpha=0.25)
        for c in self.controllers:
            self.bodies[f"/world/{c}"] = self._log_geoms(f"/world/{c}")

    def _decide(self, ro: Rollout, colour) -> list[tuple[bool, str | None]]:
        """Per axis: (has a sliding variable, 'gp' | 'estimate' | None), from the first rows; styles the lines."""
        c = ro.controller
        rows = slice(0, min(len(ro.t), self.decide_rows))
        kinds = []
        for j, a in enumerate(ro.axes):
            surface = bool(np.all(np.isfinite(ro.s[rows, j])))
            est = "gp" if _has_gp(ro, j, rows) else "estimate" if _has_estimate(ro, j, rows) else None
            kinds.append((surface, est))
            for path in (f"/plant/q/{a}/{c}", f"/plant/qd/{a}/{c}", f"/error/position/{a}/{c}", f"/error/velocity/{a}/{c}"):
                self._style(path, c, colour)
            self._style(f"/control/u/{a}/{c}", c, colour)
            self._style(f"/disturbance/d/{a}/{c}", f"{c} true d", colour)
            if surface:
                self._style(f"/sliding/s/{a}/{c}", c, colour)
            light = tuple(int(0.5 * x + 127) for x in colour)
            if est == "gp":
                self._style(f"/gp/truth/{a}/{c}", f"{c} true d", (40, 40, 40), 1.0)
                self._style(f"/gp/mean/{a}/{c}", f"{c} mean", colour, 2.0)
                self._style(f"/gp/upper/{a}/{c}", f"{c} upper 2σ", light, 0.8)
                self._style(f"/gp/lower/{a}/{c}", f"{c} lower 2σ", light, 0.8)
            elif est == "estimate":
                self._style(f"/observer/d_hat/{a}/{c}", f"{c} estimate of d", light)  # lighter than its true d
        return kinds

    def chunk(self, i: int, ro: Rollout, k0: int) -> None:
        """Rows [k0, k0 + len(ro.t)) of the i-th controller's run (ro holds just those rows)."""
        c = ro.controller
        colour = controller_colour(i)
        if c not in self.kinds:
            self.kinds[c] = self._decide(ro, colour)
            if i == 0:
                for a in ro.axes:
                    for path in (f"/reference/q/{a}", f"/reference/qd/{a}"):
                        self._style(path, "reference", (90, 90, 90), 1.0)
                    self._style(f"/disturbance/u_d/{a}", "u_d", (90, 90, 90), 1.0)
        t = ro.t
        for j, a in enumerate(ro.axes):
            surface, est = self.kinds[c][j]
            items = [
                (f"/plant/q/{a}/{c}", ro.q[:, j]),
                (f"/plant/qd/{a}/{c}", ro.qd[:, j]),
                (f"/error/position/{a}/{c}", ro.pos_error[:, j]),
                (f"/error/velocity/{a}/{c}", ro.vel_error[:, j]),
                (f"/control/u/{a}/{c}", ro.u[:, j]),
                (f"/disturbance/d/{a}/{c}", ro.d_true[:, j]),
            ]
            if surface:
                items.append((f"/sliding/s/{a}/{c}", ro.s[:, j]))
            if est == "gp":
                two_sd = 2.0 * np.sqrt(np.maximum(ro.var[:, j], 0.0))
                items += [
                    (f"/gp/truth/{a}/{c}", ro.d_true[:, j]),
                    (f"/gp/mean/{a}/{c}", ro.mu[:, j]),
                    (f"/gp/upper/{a}/{c}", ro.mu[:, j] + two_sd),
                    (f"/gp/lower/{a}/{c}", ro.mu[:, j] - two_sd),
                ]
            elif est == "estimate":
                items.append((f"/observer/d_hat/{a}/{c}", ro.mu[:, j]))
            if i == 0:
                items += [
                    (f"/reference/q/{a}", ro.qr[:, j]),
                    (f"/reference/qd/{a}", ro.qrd[:, j]),
                    (f"/disturbance/u_d/{a}", ro.ud[:, j]),
                ]
            for path, values in items:
                self._send(path, t, values, k0)
        self._scene_chunk(i, ro, k0)

    def _scene_chunk(self, i: int, ro: Rollout, k0: int) -> None:
        root = f"/world/{ro.controller}"
        self._animate(root, ro.scene_t, ro.scene_xpos, ro.scene_xquat)
        if not len(ro.scene_t):
            return
        # scene rows are control steps: their index among the chunk's rows
        idx = np.minimum(np.rint(ro.scene_t / ro.dt).astype(np.int64) - k0, len(ro.t) - 1)
        if self.sc.plant.kind == "cw_chaser":
            rr.send_columns(
                f"{root}/thrust",
                indexes=[rr.TimeColumn(TIMELINE, duration=np.ascontiguousarray(ro.scene_t))],
                columns=rr.Arrows3D.columns(
                    origins=np.ascontiguousarray(ro.q[idx]), vectors=np.ascontiguousarray(THRUST_SCALE * ro.u[idx])
                ),
                recording=self.rec,
            )
        elif i == 0:
            xpos, xquat = self._ghost_poses(ro.qr[idx])
            self._animate("/world/reference", ro.scene_t, xpos, xquat)

    def finish(self, rollouts: list[Rollout], metrics_markdown: str, gp_info: dict | None) -> None:
        for i, ro in enumerate(rollouts):
            c = ro.controller
            self._doc(
                f"/docs/controllers/{c}",
                f"# {c}\n\nstatus: {ro.status}\n\n```json\n{json.dumps(ro.controller_params, indent=2, default=str)}\n```\n",
            )
            colour = controller_colour(i)
            if self.sc.plant.kind == "cw_chaser" and len(ro.q):
                stride = max(1, len(ro.q) // 2000)
                rr.log(
                    f"/world/{c}/path",
                    rr.LineStrips3D([np.ascontiguousarray(ro.q[::stride])], colors=[colour], radii=[0.15]),
                    static=True,
                    recording=self.rec,
                )
            for entity, (labels, values) in _extra_series(ro).items():
                for col, label in enumerate(labels):
                    path = f"{entity}/{label}/{c}"
                    self._style(path, f"{c} {label}", colour)
                    self._send(path, ro.t, values[:, col], 0)
        if gp_info:
            self._doc("/docs/gp", f"# GP model\n\n```json\n{json.dumps(gp_info, indent=2, default=str)}\n```\n")
        self._doc("/docs/metrics", metrics_markdown or "(no metrics)")


def _recording_id(scenario: Scenario, controllers: list[str]) -> str:
    return f"{scenario.name}-{'-'.join(controllers)}"


def _with_gp(rollouts: list[Rollout], decide_rows: int) -> bool:
    return any(_has_gp(ro, j, slice(0, decide_rows)) for ro in rollouts for j in range(len(ro.axes)))


def write_recording(
    path: str | Path,
    rollouts: list[Rollout],
    model: mujoco.MjModel,
    metrics_markdown: str = "",
    gp_info: dict | None = None,
    application_id: str = "gpnft",
) -> Path:
    """Write one ``.rrd`` with every rollout (same scenario) on shared plots, after the runs."""
    path = Path(path)
    first = rollouts[0]
    sc = first.scenario
    controllers = [ro.controller for ro in rollouts]
    decide_rows = max(1, int(round(DECIDE_S / sc.simulation.dt)))
    bp = blueprint(
        first.axes,
        controllers,
        sc.plant.kind,
        _with_gp(rollouts, decide_rows),
        scene_eye(sc.plant.kind, model),
        extra_entities(rollouts),
    )
    rec = rr.RecordingStream(application_id, recording_id=_recording_id(sc, controllers))
    with atomic_path(path) as tmp:
        rec.save(str(tmp), default_blueprint=bp)
        w = _Writer(rec, sc, model, controllers)
        w.begin()
        for i, ro in enumerate(rollouts):
            w.chunk(i, ro, 0)
        w.finish(rollouts, metrics_markdown, gp_info)
        rec.flush()
        rec.disconnect()
    return path


def _check_reachable(url: str, spawned: bool = False) -> None:
    """A one-line error unless something listens at the gRPC URL's host and port."""
    parsed = urlparse(url)
    if parsed.scheme not in ("rerun", "rerun+http", "rerun+https") or not parsed.hostname:
        raise GpnftError(f"--connect: '{url}' is not a Rerun gRPC URL (e.g. {DEFAULT_URL})")
    port = parsed.port or (443 if parsed.scheme == "rerun+https" else 80)
    try:
        socket.create_connection((parsed.hostname, port), timeout=2.0).close()
    except OSError:
        if spawned:
            raise GpnftError(
                f"--spawn: the Rerun viewer did not start listening at {url} (it needs a display; "
                "elsewhere run `rerun --serve-web` and use --connect)"
            ) from None
        raise GpnftError(f"--connect: no Rerun viewer listens at {url} (start one with `rerun`, or use --spawn)") from None


class LiveRecording:
    """Stream runs to a Rerun viewer while they simulate, and write the same ``.rrd`` beside.

    Both sinks get the same chunks (``rr.set_sinks(GrpcSink, FileSink)``); the file is written
    under a temporary name and renamed by :meth:`finish`, removed if the block fails::

        with LiveRecording(path, scenario, model, ["nfttsm"], with_gp=False, url=URL) as live:
            ro = simulate(scenario, ctrl, on_chunk=live.on_chunk(0), chunk_s=LIVE_CHUNK_S)
            live.finish([ro], metrics_markdown)

    ``path=None`` streams without a file. ``url`` is a viewer's gRPC endpoint (default :data:`DEFAULT_URL`); ``spawn`` starts a
    viewer there first. ``with_gp`` decides the blueprint's GP tab before any data exists;
    if the finished runs disagree, or carry extra series, the final blueprint is sent again.
    """

    def __init__(
        self,
        path: str | Path | None,
        scenario: Scenario,
        model: mujoco.MjModel,
        controllers: list[str],
        with_gp: bool,
        url: str | None = None,
        spawn: bool = False,
        application_id: str = "gpnft",
    ):
        self.url = url or DEFAULT_URL
        self.scenario, self.model, self.controllers = scenario, model, controllers
        self._bp_args = (with_gp, [TIMING_SERIES])  # every run simulate makes carries its controller time
        self.rec = rr.RecordingStream(application_id, recording_id=_recording_id(scenario, controllers))
        if spawn:
            port = urlparse(self.url).port or 9876
            try:
                rr.spawn(port=port, connect=False, recording=self.rec)
            except Exception as exc:  # noqa: BLE001 - the SDK raises several kinds; one line for the user
                raise GpnftError(f"--spawn: could not start the Rerun viewer ({exc})") from None
        _check_reachable(self.url, spawned=spawn)
        self.path = None if path is None else Path(path)
        self.tmp = None
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.tmp = self.path.with_name(self.path.name + ".part")
        sinks = [rr.GrpcSink(self.url)] + ([rr.FileSink(str(self.tmp))] if self.tmp else [])
        self.rec.set_sinks(*sinks, default_blueprint=self._blueprint(*self._bp_args))
        self.writer = _Writer(self.rec, scenario, model, controllers)
        self.writer.begin()
        self._pending: dict[int, tuple[Rollout, int]] = {}
        self._last_send = -math.inf
        self._done = False

    def _blueprint(self, with_gp: bool, extras: list[str]) -> rrb.Blueprint:
        sc = self.scenario
        return blueprint(list(sc.axes), self.controllers, sc.plant.kind, with_gp, scene_eye(sc.plant.kind, self.model), extras)

    def on_chunk(self, i: int) -> Callable[[Rollout, int], bool]:
        """The ``simulate(on_chunk=...)`` callback for the i-th controller.

        Rows offered less than ``LIVE_MIN_INTERVAL_S`` (wall) after the last send are declined
        (simulate offers them again with the next rows) and kept, so the last offer of a run is
        sent by the next send or by :meth:`finish`: the cost of streaming is bounded by the wall
        time, not by the simulated time.
        """

        def send(chunk: Rollout, k0: int) -> bool:
            if time.perf_counter() - self._last_send < LIVE_MIN_INTERVAL_S:
                self._pending[i] = (chunk, k0)
                return False
            self._send_pending(keep=i)
            self.writer.chunk(i, chunk, k0)
            self._pending.pop(i, None)
            self._last_send = time.perf_counter()
            return True

        return send

    def _send_pending(self, keep: int | None = None) -> None:
        for j in [j for j in self._pending if j != keep]:
            chunk, k0 = self._pending.pop(j)
            self.writer.chunk(j, chunk, k0)

    def finish(self, rollouts: list[Rollout], metrics_markdown: str = "", gp_info: dict | None = None) -> Path | None:
        """Log what is known after the runs, complete the file (if any) and stop streaming."""
        self._send_pending()
        self.writer.finish(rollouts, metrics_markdown, gp_info)
        final = (_with_gp(rollouts, self.writer.decide_rows), extra_entities(rollouts))
        if final != self._bp_args:
            self.rec.send_blueprint(self._blueprint(*final))
        self._close()
        if self.tmp is not None:
            os.replace(self.tmp, self.path)
        self._done = True
        return self.path

    def _close(self) -> None:
        try:
            self.rec.flush(timeout_sec=10.0)
        except RuntimeError:
            pass  # the viewer went away: the file sink still has everything
        self.rec.disconnect()

    def __enter__(self) -> LiveRecording:
        return self

    def __exit__(self, *exc) -> None:
        if not self._done:
            self._close()
            if self.tmp is not None:
                self.tmp.unlink(missing_ok=True)


def expects_gp(controller) -> bool:
    """Whether a controller's run will carry a GP band (a model of d that describes itself)."""
    return controller.info() is not None


@dataclass(frozen=True)
class LiveTarget:
    """Where to stream runs while they simulate: a viewer's gRPC URL, started first if ``spawn``."""

    url: str | None = None
    spawn: bool = False

    def open(self, path, scenario: Scenario, model: mujoco.MjModel, controllers: list) -> LiveRecording:
        """A :class:`LiveRecording` for built controller objects (names and GP tab taken from them)."""
        names = [c.name for c in controllers]
        return LiveRecording(path, scenario, model, names, any(expects_gp(c) for c in controllers), self.url, self.spawn)
