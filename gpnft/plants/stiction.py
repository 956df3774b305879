"""Static friction the nominal model lacks, against the switching gain that has to break it.

When a joint sticks (q' = 0, q'' = 0) the label of the lumped disturbance is d = -H0^-1 u: the
controller's own torque, not a property of the plant. A GP (offline or online) trained on such labels
gives back what the controller applied, so compensation cannot break the joint free; only the robust
term can, with at most K_max,jj H0,jj of torque beyond it (law (25), docs/theory.md#gain). A friction
loss F_j of the truth that the nominal does not carry needs

    a_j = (F_j - F_nominal,j) / H0,jj(q0)    (rad/s², m/s² for a slide)

of switching gain to break away. A joint whose a_j exceeds ``controllers.nfttsm.K_max`` is named in
a warning at load and in ``gpnft describe`` (docs/your-own-robot.md, "Friction loss": measured on a
published 7-DoF arm, the last wrist's error fell from 2.4e-2 to 4.8e-5 rad with K_c = K_max = 2e4 on
that joint alone).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from .inertia import diag_inertia


@dataclass(frozen=True)
class StictionCheck:
    """Per controlled joint: the friction loss the nominal lacks (N m or N) and the gain it needs to break away."""

    joints: list[str]
    missing: np.ndarray  # (n,) truth's friction loss minus the nominal's, >= 0
    h0: np.ndarray  # (n,) the nominal's diag H(q0)
    k_max: np.ndarray  # (n,) law (25)'s K_max

    @classmethod
    def of(cls, joints: list[str], truth: mujoco.MjModel, nominal_frictionloss: np.ndarray | None, nominal: mujoco.MjModel,
           q0: np.ndarray, k_max) -> StictionCheck:  # fmt: skip
        n = len(joints)
        f_n = np.zeros(n) if nominal_frictionloss is None else np.asarray(nominal_frictionloss, float)
        missing = np.maximum(np.asarray(truth.dof_frictionloss[:n], float) - f_n, 0.0)
        return cls(list(joints), missing, diag_inertia(nominal, q0)[:n], np.broadcast_to(np.asarray(k_max, float), (n,)))

    @property
    def breakaway(self) -> np.ndarray:
        """a_j (n,): the switching gain that breaks the missing friction loss, rad/s² (m/s²)."""
        return self.missing / self.h0

    def outliers(self) -> list[int]:
        return [i for i, a in enumerate(self.breakaway) if a > self.k_max[i]]

    def warnings(self) -> list[str]:
        return [
            f"joint '{self.joints[i]}': a friction loss of {self.missing[i]:.3g} the nominal model lacks needs "
            f"{self.breakaway[i]:.3g} of switching gain to break away (friction / nominal diag H(q0) {self.h0[i]:.3g}), "
            f"more than controllers.nfttsm.K_max = {self.k_max[i]:.3g}: once the joint sticks, learning gives back the "
            f"controller's own torque; raise K_c and K_max on this joint to at least {self.breakaway[i]:.3g} "
            "(docs/your-own-robot.md, \"Friction loss\")"
            for i in self.outliers()
        ]
