"""Writing rollouts to a Rerun recording: whole columns after the runs (the entity tree is in
:mod:`gpnft.recording`)."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import rerun as rr
import yaml

from ..config import Scenario
from ..files import atomic_path
from ..sim.loop import Rollout
from ..versions import versions
from .layout import blueprint
from .scene import _Shapes, geom_rgba, kind_scene, scene_eye
from .style import DECIDE_S, TIMELINE, VISIBLE_GROUPS, _name, _quat_xyzw, controller_colour

# ----------------------------------------------------------------------------- geometry


# ----------------------------------------------------------------------------- blueprint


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
        self.scene = kind_scene(scenario.plant.kind)  # what the plant kind adds to the 3D view
        self.bodies: dict[str, list[int]] = {}
        self.kinds: dict[str, list[tuple[bool, str | None]]] = {}

    # -- helpers (``static`` and ``columns`` are the stream a kind's scene hooks log through)
    def static(self, path: str, archetype) -> None:
        """A static entity."""
        rr.log(path, archetype, static=True, recording=self.rec)

    def columns(self, path: str, times: np.ndarray, columns) -> None:
        """Columns of an archetype at ``times`` (s) on the recording's timeline."""
        rr.send_columns(
            path, indexes=[rr.TimeColumn(TIMELINE, duration=np.ascontiguousarray(times))], columns=columns, recording=self.rec
        )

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
        self.scene.begin(self)
        if self.scene.ghost_reference:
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
        self.scene.chunk(self, root, ro, idx)
        if self.scene.ghost_reference and i == 0:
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
            self.scene.finish(self, f"/world/{c}", ro, colour)
            task = ro.extras.get("task")
            if task is not None and len(task["actual"]):  # the frame's target path and its actual path
                stride = max(1, len(task["actual"]) // 2000)
                if i == 0:
                    rr.log(
                        "/world/task_target",
                        rr.LineStrips3D([np.ascontiguousarray(task["target"][::stride])], colors=[(90, 90, 90)], radii=[0.002]),
                        static=True,
                        recording=self.rec,
                    )
                rr.log(
                    f"/world/{c}/task_path",
                    rr.LineStrips3D([np.ascontiguousarray(task["actual"][::stride])], colors=[colour], radii=[0.003]),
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
