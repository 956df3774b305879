import numpy as np

from gpnft.controllers import PID, StepInput
from gpnft.controllers.pid import PIDConfig


def test_pid_law_and_conditional_integration():
    ctrl = PID(PIDConfig(kp=[2.0], ki=[1.0], kd=[0.5]))
    ctrl.reset(1, 0.1, np.array([-1.0]), np.array([1.0]))
    x = StepInput(1)
    u = np.zeros(1)
    x.q[:], x.qd[:] = 0.1, 0.2
    ctrl.compute(x, u)
    assert u[0] == -(2.0 * 0.1 + 0.5 * 0.2)
    assert ctrl.integral[0] == 0.1 * 0.1
    # saturated: a large error does not wind the integral up
    ctrl.reset(1, 0.1, np.array([-1.0]), np.array([1.0]))
    x.q[:], x.qd[:] = 10.0, 0.0
    for _ in range(100):
        ctrl.compute(x, u)
    assert u[0] == -1.0 and ctrl.integral[0] == 0.0
