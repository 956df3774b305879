"""Names, colours and limits every part of a recording shares."""

from __future__ import annotations

import mujoco
import numpy as np

from ..sim.loop import CHUNK_S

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
