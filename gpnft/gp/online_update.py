"""The online GP's per-step work (gpnft/gp/online.py): prediction, the label, forgetting and the update.

Learning (a Kalman filter on the weights, as in incremental sparse-spectrum GP regression,
Gijsberts & Metta 2013, with forgetting): at step k + 1 the exact label of step k,
d_k = q''_k - H0(q_k)^-1 u_k, is formed from StepInput only (q''_k is ``x.qdd_last`` at step
k + 1; H0_k and u_k are copied after step k), paired with step k's input (its q'' slot set to
q''_k, as in the offline data), and used for every prediction from step k + 1 on. Before each
update the weights relax towards their prior, W <- W0 + sqrt(lam)(W - W0), P <- lam P + (1 - lam) P0
(lam = ``gp.forgetting``; an Ornstein-Uhlenbeck weight process whose stationary law is the prior,
so P stays bounded by max(P, P0)), then the rank-one Bayesian update with the label, one for
every output (same features and noise).

Per step: one matrix-vector product gives the offline kernel vectors and the Fourier arguments
together; the state is stored as P = P0 + alpha Dh and W = W0 + b Wh with scalars alpha, b
carrying the forgetting, so forgetting costs two float multiplications and the update is one
symmetric rank-one BLAS update of Dh (D, D) and one rank-one update of Wh (D, n). O(D^2 + D n)
per step whatever n, plus two evaluations of the offline predictor's mean (O(n M F)) and its
variance (O(n M^2)) every ``variance_every`` steps.

The NumPy step below runs where numba is missing; otherwise one compiled call per step does the same
(gpnft/kernels/online_gp.py; tests/test_kernels.py checks the two agree). :class:`OnlineStep` is
OnlineGP's base class: the arrays it uses are built by ``OnlineGP.prepare``.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.linalg.blas import dgemv, dger, dsymv, dsyr
from scipy.linalg.lapack import dposv

from ..controllers.base import StepInput
from ..kernels import gp_inputs as kern
from ..kernels import online_gp

_clock = time.perf_counter_ns
RESCALE_BELOW = 1e-100  # fold the forgetting scalars into the arrays before they underflow


class OnlineStep:
    """The per-step methods of :class:`gpnft.gp.online.OnlineGP` (the state and buffers are its own)."""

    def _compiled_step(self, rows: int) -> tuple | None:
        """What the compiled step needs (gpnft/kernels/online_gp.py), its kernels compiled and run once on
        copies of the state (so no step pays for compilation), or None when kernels are off."""
        remember, predict = online_gp.remember.get(), online_gp.predict.get()
        if remember is None:
            return None
        n, F, D, S = self.n, self.F, self.D, self._S
        S[kern.LAM], S[kern.SQRT_LAM], S[kern.NOISE2], S[kern.AMP2] = self.forgetting, self._sqrt_lam, self._noise2, self.amp2
        S[kern.PLAIN], S[kern.CALIBRATE], S[kern.RESCALE] = float(self._plain), float(self.calibrate), RESCALE_BELOW
        S[kern.ROWS], S[kern.NAXES] = rows, n
        S[kern.UNIT_FROM_LABELS] = float(self.unit_from_labels)
        p = self.prior
        if p is not None:
            S[kern.M1] = p.M + 1
            P = np.asarray(p._P, float)
            PT, Pmean, n_out = np.ascontiguousarray(P.transpose(0, 2, 1)), np.ascontiguousarray(P[:, 0, :]), n
            prior_s = np.asarray(p._prior_s, float)
        else:
            S[kern.M1] = 1
            PT, Pmean, prior_s, n_out = np.zeros((n, 1, 1)), np.zeros((n, 1)), np.zeros(n), 0
        gather, freq = kern.gather_plan(self._writer, n)
        Wc, bsq, const = kern.split_matrix(self._Wu, n_out, int(S[kern.M1]), rows)
        WcT = np.ascontiguousarray(Wc.T)
        S[kern.FEATS], S[kern.NOUT], S[kern.WIDTH], S[kern.FOURIER] = F, n_out, self._V.shape[1], D
        E = rows + D
        P0, W0T = np.asarray(self.P0, float), np.asarray(self.W0, float).T
        consts = online_gp.pack((freq, self.x_mean, const, prior_s[:n_out], WcT, bsq, PT, Pmean, W0T, P0))[0]
        shapes = ((2, F), (2, F), (2, E), self._V.shape, (2, D), (2, D), (2, n), (2, n), (2, D))
        work, views = online_gp.pack([np.zeros(s) for s in shapes])
        views[3][...] = self._V  # the work rows (calibration state) live in the packed buffer from now on
        self._V = views[3]
        self._innov2 = self._V[kern.INNOV2, :n]
        self._unit2 = self._V[kern.UNIT2, :n]
        # the state too: S, [H0 | u] of the pending label, W - W0 and P - P0 (views keep their Python names)
        state, (self._S, Hu, WhT, Dh) = online_gp.pack((S, np.zeros((n, n + 1)), self._Wh.T, self._Dh))
        self._Wh, self._Dh = WhT.T, Dh
        ints = np.concatenate([gather, np.zeros(rows, dtype=np.int64)])
        before = (ints, consts, work, state)
        x = StepInput(n)  # a first call on copies of everything (the same memory layouts: no recompilation)
        x.H0[:] = np.eye(n)
        c = [a.copy() for a in before]
        remember(x.data, np.zeros(n), Hu.copy(), c[3][: kern.STATE_SIZE])
        predict(x.data, 0.0, *c, True, np.zeros(n), np.zeros(n), self._series, 1 << 62)
        return remember, predict, before, Hu

    def _features(self, raw: np.ndarray, variance: bool) -> None:
        """phi, the offline mean mu_off (n,) and (if ``variance``) v_off (n,) at a raw input (F,)."""
        c = self._centred
        np.subtract(raw, self.x_mean, out=c)
        np.multiply(c, c, out=self._centred_sq)
        np.matmul(self._Wu, self._u, out=self._args)
        np.cos(self._phi, out=self._phi)
        if self.prior is None:
            return
        np.exp(self._logk, out=self._logk)
        if variance:
            np.matmul(self._P_sp, self._kfull3, out=self._out3)
            np.matmul(self._wrow3, self._w3, out=self._v11)
            np.subtract(self._prior_s, self._v1, out=self._v_off)
            np.maximum(self._v_off, 0.0, out=self._v_off)
        else:
            np.matmul(self._P_mean, self._kfull3, out=self._mean_row3)

    def predict_step(self, x: StepInput, mean_out: np.ndarray, var_out: np.ndarray) -> None:
        if self._compiled is not None:
            self._predict_step_compiled(x, mean_out, var_out)
            return
        t0 = time.perf_counter()
        if self._pending:
            self._update(x)
        t1 = time.perf_counter()
        self._writer.write(x, self._feat)
        every = self.variance_every
        self._features(self._feat, every == 1 or self._step % every == 0)
        self._predict(mean_out, var_out)
        k = self._step
        if k < len(self._series):
            self._series[k, 0] = self.D
            self._series[k, 1] = self.labels
            self._series[k, 2] = (t1 - t0) * 1e6
        self._step += 1

    def _predict_step_compiled(self, x: StepInput, mean_out: np.ndarray, var_out: np.ndarray) -> None:
        """The update with the pending label and the prediction at step k in one compiled call, whose time
        is the series' update_us."""
        k, every = self._step, self.variance_every
        t0 = _clock()
        self._predict_kernel(x.data, x.t, *self._packed, every == 1 or k % every == 0, mean_out, var_out, self._series, k)
        if k < self.capacity:
            self._series[k, 2] = (_clock() - t0) * 1e-3
        self._step = k + 1

    def _gain(self, mean_out: np.ndarray) -> float:
        """At the current phi: mean_out = mu_off + phi . W, g = P phi; returns phi^T P phi."""
        phi, g, on = self._phi, self._g, self._on
        if self._plain:  # W0 = 0, P0 = a^2 I (the prior before any adopt_posterior)
            dgemv(self._b, self._Wh, phi, beta=0.0, y=on, trans=1, overwrite_y=1)
            np.multiply(phi, self.amp2, out=g)
        else:
            np.dot(phi, self.W0, out=on)
            dgemv(self._b, self._Wh, phi, beta=1.0, y=on, trans=1, overwrite_y=1)
            dsymv(1.0, self._P0f, phi, beta=0.0, y=g, overwrite_y=1)
        dsymv(self._alpha, self._Dh, phi, beta=1.0, y=g, overwrite_y=1)
        if self.prior is not None:
            np.add(self._mu_off, on, out=mean_out)
        else:
            mean_out[:] = on
        return float(np.dot(phi, g))

    def _predict(self, mean_out: np.ndarray, var_out: np.ndarray) -> None:
        q = self._gain(mean_out)
        np.multiply(self._unit2, q + self._noise2, out=var_out)
        var_out += self._v_off
        if self.calibrate:
            var_out += self._innov2

    def _update(self, x: StepInput) -> None:
        """Label of the previous step from StepInput, forgetting, then the rank-one update at that step's input."""
        # d_k = q''_k - H0_k^-1 u_k (H0_k, u_k copied by after_step; q''_k is this step's qdd_last)
        dposv(self._H, self._ub, lower=0, overwrite_a=1, overwrite_b=1)
        res = self._res
        np.subtract(x.qdd_last, self._ub[:, 0], out=res)
        if self.unit_from_labels:  # running mean square of the labels (weight 1/k, at least 1 - lam)
            w_unit = max(1.0 - self.forgetting, 1.0 / (self.labels + 1.0))
            self._unit2 += (res * res - self._unit2) * w_unit
        # forgetting: W - W0 and P - P0 scale by sqrt(lam) and lam (two floats)
        lam = self.forgetting
        self._alpha *= lam
        self._b *= self._sqrt_lam
        # step k's input with its q'' slot set to q''_k, as in the offline data
        for sl in self._qdd_slices:
            self._feat[sl] = x.qdd_last
        self._features(self._feat, False)
        s = self._gain(self._mean_lab) + self._noise2  # innovation variance phi^T P phi + noise^2
        res -= self._mean_lab
        # calibration: running mean of the squared error of the model's own prediction of this label
        np.multiply(res, res, out=self._e2)
        self._innov2 *= lam
        self._e2 *= 1.0 - lam
        self._innov2 += self._e2
        # W += g res^T / s, P -= g g^T / s (g = P phi), shared by every output
        dger(1.0 / (s * self._b), self._g, res, a=self._Wh, overwrite_a=1)
        dsyr(-1.0 / (s * self._alpha), self._g, lower=0, a=self._Dh, overwrite_a=1)
        self.labels += 1
        if self._alpha < RESCALE_BELOW:
            self._Dh *= self._alpha
            self._alpha = 1.0
        if self._b < RESCALE_BELOW:
            self._Wh *= self._b
            self._b = 1.0

    def after_step(self, x: StepInput, u: np.ndarray) -> None:
        if self._compiled is not None:
            self._compiled[0](x.data, u, self._compiled[-1], self._S)
            return
        self._H[:] = x.H0
        self._ub[:, 0] = u
        self._pending = True
