"""Effective joint inertia, truth beside nominal: a nominal model cannot silently be absurd.

diag H(q0) is what each joint "feels" (link inertia seen through the chain plus armature). A nominal
whose diagonal is off by more than a factor of 5 on some joint (typically armature dropped on a
wrist whose link is light) makes the controller's torques off by the same factor there; such a joint
is named in a warning at load and in ``gpnft describe``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

RATIO_RANGE = (0.2, 5.0)  # nominal / true diag H(q0) outside this is warned about


def diag_inertia(m: mujoco.MjModel, q: np.ndarray) -> np.ndarray:
    """diag H(q) (nv,) in kg m^2 (kg for slides), armature included, from MuJoCo's composite rigid body."""
    d = mujoco.MjData(m)
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    mujoco.mj_crb(m, d)
    H = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, H)
    return np.diag(H).copy()


@dataclass(frozen=True)
class InertiaCheck:
    """diag H(q0) of the truth and of the nominal model, per controlled joint."""

    joints: list[str]
    truth: np.ndarray
    nominal: np.ndarray

    @classmethod
    def of(cls, joints: list[str], truth: mujoco.MjModel, nominal: mujoco.MjModel, q0: np.ndarray) -> InertiaCheck:
        return cls(list(joints), diag_inertia(truth, q0), diag_inertia(nominal, q0))

    @property
    def ratio(self) -> np.ndarray:
        return self.nominal / self.truth

    def outliers(self) -> list[int]:
        lo, hi = RATIO_RANGE
        return [i for i, r in enumerate(self.ratio) if not lo <= r <= hi]

    def warnings(self) -> list[str]:
        """One line per joint whose nominal/true ratio lies outside :data:`RATIO_RANGE`."""
        return [
            f"joint '{self.joints[i]}': the nominal model's effective inertia diag H(q0) is {self.nominal[i]:.3g}, "
            f"the truth's {self.truth[i]:.3g} ({self.ratio[i]:.3g}x); the controller's torques there are off by "
            "that factor (armature dropped? see plant.nominal.keep_armature)"
            for i in self.outliers()
        ]

    def table(self) -> list[str]:
        """Markdown rows: joint | truth | nominal | ratio (flagged outside the range)."""
        lo, hi = RATIO_RANGE
        rows = ["| joint | diag H(q0) truth | nominal | nominal / truth |", "|---|---|---|---|"]
        for i, name in enumerate(self.joints):
            flag = "" if lo <= self.ratio[i] <= hi else f" **outside [{lo:g}, {hi:g}]**"
            rows.append(f"| {name} | {self.truth[i]:.4g} | {self.nominal[i]:.4g} | {self.ratio[i]:.3g}{flag} |")
        return rows
