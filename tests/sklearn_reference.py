"""scikit-learn as the reference GP: the same hyperparameters in GaussianProcessRegressor (tests
compare gpnft's predictors against it) and the naive per-step predictor the loop benchmark times."""

from __future__ import annotations

import numpy as np

from gpnft.controllers.base import StepInput
from gpnft.controllers.estimators import StepGP
from gpnft.gp.exact import GPModel
from gpnft.gp.features import FeatureWriter


def to_sklearn(model: GPModel):
    """Equivalent fitted scikit-learn regressors (fixed hyperparameters), one per output."""
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    regs = []
    for j, o in enumerate(model.outputs):
        ls = o.length_scale if model.meta.get("ard") else float(o.length_scale[0])
        kern = ConstantKernel(o.constant, "fixed") * RBF(ls, "fixed") + WhiteKernel(o.noise, "fixed")
        regs.append(GaussianProcessRegressor(kernel=kern, optimizer=None, normalize_y=False).fit(model.Xn, model.Yn[:, j]))
    return regs


class SklearnStepGP(StepGP):
    """The naive per-step predictor: scikit-learn ``predict(return_std=True)`` every step (a StepGP)."""

    method = "sklearn"

    def __init__(self, model: GPModel):
        self.model = model
        self.regs = to_sklearn(model)

    def prepare(self, n: int) -> None:
        self._writer = FeatureWriter(self.model.meta["features"], n, self.model.meta.get("phase_periods"))
        self._feat = np.zeros((1, self._writer.size))

    def predict_step(self, x: StepInput, mean_out: np.ndarray, var_out: np.ndarray) -> None:
        m = self.model
        self._writer.write(x, self._feat[0])
        xn = (self._feat - m.x_mean) / m.x_std
        for j, reg in enumerate(self.regs):
            mu, sd = reg.predict(xn, return_std=True)
            mean_out[j] = mu[0] * m.y_std[j] + m.y_mean[j]
            var_out[j] = sd[0] ** 2 * m.y_std[j] ** 2
