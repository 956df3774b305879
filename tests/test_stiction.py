"""The stiction check (gpnft/plants/stiction.py) against the closed form of a one-hinge pendulum."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from gpnft.plants.stiction import StictionCheck

PENDULUM = """
<mujoco>
  <worldbody>
    <body name="link">
      <joint name="hinge" axis="0 0 1" frictionloss="{f}" armature="{a}"/>
      <inertial pos="{l} 0 0" mass="{m}" diaginertia="1e-4 1e-4 1e-4"/>
    </body>
  </worldbody>
</mujoco>
"""


def pendulum(f: float, m: float = 2.0, arm: float = 0.5, a: float = 0.0) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(PENDULUM.format(f=f, m=m, l=arm, a=a))


def test_breakaway_gain_is_the_missing_friction_over_the_nominal_inertia():
    truth, nominal = pendulum(1.0), pendulum(0.0, m=1.6)  # the nominal: mass x 0.8, no friction loss
    h0 = 1.6 * 0.5**2 + 1e-4  # m l^2 + the link's own inertia about z
    check = StictionCheck.of(["hinge"], truth, None, nominal, np.zeros(1), 20.0)
    assert check.breakaway[0] == pytest.approx(1.0 / h0, rel=1e-12)
    assert check.outliers() == []  # 2.5 rad/s^2 < K_max = 20
    light = StictionCheck.of(["hinge"], pendulum(1.0, m=0.01, arm=0.1), None, pendulum(0.0, m=0.008, arm=0.1), np.zeros(1), 20.0)
    a = 1.0 / (0.008 * 0.01 + 1e-4)
    assert light.breakaway[0] == pytest.approx(a, rel=1e-12)
    assert light.warnings() == [
        f"joint 'hinge': a friction loss of 1 the nominal model lacks needs {a:.3g} of switching gain to break away "
        f"(friction / nominal diag H(q0) {1 / a:.3g}), more than controllers.nfttsm.K_max = 20: once the joint sticks, "
        f"learning gives back the controller's own torque; raise K_c and K_max on this joint to at least {a:.3g} "
        '(docs/your-own-robot.md, "Friction loss")'
    ]


def test_friction_kept_in_the_nominal_and_armature_are_counted():
    truth = pendulum(1.0, m=0.01, arm=0.1)
    kept = StictionCheck.of(["hinge"], truth, np.array([1.0]), pendulum(1.0, m=0.008, arm=0.1), np.zeros(1), 20.0)
    assert kept.missing[0] == 0.0 and kept.outliers() == []
    rotor = StictionCheck.of(["hinge"], truth, None, pendulum(0.0, m=0.008, arm=0.1, a=0.1), np.zeros(1), [20.0])
    assert rotor.breakaway[0] == pytest.approx(1.0 / (0.008 * 0.01 + 1e-4 + 0.1), rel=1e-12) and rotor.outliers() == []
