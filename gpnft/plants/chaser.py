"""``plant.kind: cw_chaser``'s hooks: the Clohessy-Wiltshire forces on the truth's chaser each step,
and the rendezvous' own part of a recording (the target at the origin, each run's thrust arrows and
path) with its camera. Its spec builder and CW terms are in :mod:`gpnft.plants.benchmarks`; the kind
is declared in :mod:`gpnft.plants.kinds`."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

from .scene import KindScene

BODY = "chaser"  # the truth's body the CW forces act on
THRUST_SCALE = 0.5  # m of arrow per N of thrust in the 3D view
# the chaser's approach seen from above the track
CAMERA = {"position": [150.0, -110.0, 110.0], "look_target": [40.0, 30.0, 25.0], "eye_up": [0.0, 0.0, 1.0]}


def cw_forces(plant: Any, t: np.ndarray, source: str) -> Callable[[int], None] | None:
    """``forces(k)``: xfrc_applied of the chaser = -(Cm e' + Gm e) (N) at step k's state (no allocation)."""
    cw = plant.extra_bias
    if cw is None:
        return None
    d = plant.data
    qpos, qvel = d.qpos, d.qvel
    xfrc = d.xfrc_applied[mujoco.mj_name2id(plant.model, mujoco.mjtObj.mjOBJ_BODY, BODY), :3]
    f_tmp = np.zeros(3)
    Cm_neg, Gm_neg = -cw.Cm, -cw.Gm

    def forces(k: int) -> None:
        np.dot(Cm_neg, qvel, out=xfrc)
        np.dot(Gm_neg, qpos, out=f_tmp)
        np.add(xfrc, f_tmp, out=xfrc)

    return forces


class RendezvousScene(KindScene):
    """The target (a red point at the origin), each run's thrust arrows and its path; no reference ghost."""

    ghost_reference = False

    def begin(self, out) -> None:
        import rerun as rr

        out.static("/world/target", rr.Points3D([[0, 0, 0]], radii=[1.0], colors=[(255, 60, 60)], labels=["target"]))

    def chunk(self, out, root: str, ro, idx) -> None:
        import rerun as rr

        out.columns(
            f"{root}/thrust",
            ro.scene_t,
            rr.Arrows3D.columns(origins=np.ascontiguousarray(ro.q[idx]), vectors=np.ascontiguousarray(THRUST_SCALE * ro.u[idx])),
        )

    def finish(self, out, root: str, ro, colour) -> None:
        import rerun as rr

        if len(ro.q):
            stride = max(1, len(ro.q) // 2000)
            out.static(f"{root}/path", rr.LineStrips3D([np.ascontiguousarray(ro.q[::stride])], colors=[colour], radii=[0.15]))
