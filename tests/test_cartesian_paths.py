"""Cartesian paths, piece by piece, against independent truth: frame lookup against MuJoCo's names and
ids, the task Jacobian against finite differences of forward kinematics, the damped pseudo-inverse
against its SVD closed form, the CLIK error dynamics and the null-space posture task against the
closed-form solutions of their linear ODEs, the planar 2-link arm's closed-form IK, and the checks of
``joint_reference`` on the fine grid (residuals, joint ranges, sampling grid) against closed forms of
paths built to probe them."""

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from gpnft.plants import cartesian as ct
from gpnft.plants.cartesian import Frame, IKError, TaskPath, initial_solve, joint_reference, solve

MODELS = Path(__file__).resolve().parents[1] / "models"
OMEGA, POSTURE_OMEGA, GAIN = ct.TASK_OMEGA, ct.POSTURE_OMEGA, ct.LIMIT_GAIN


def _arm7():
    m = mujoco.MjModel.from_xml_path(str(MODELS / "arm7.xml"))
    home = m.key_qpos[0].copy()
    d = mujoco.MjData(m)
    d.qpos[:] = home
    mujoco.mj_kinematics(m, d)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, d.site_xmat[m.site("flange").id])
    return m, home, d.site_xpos[m.site("flange").id].copy(), quat


def _planar(elbow="-3 3", shoulder='range="-3 3"'):
    """Planar 2-link arm (unit links, hinges about z) with three spare hinges on bodies of their own,
    so the tip's Jacobian has zero columns for them: two limited, one unlimited."""
    xml = f"""<mujoco><compiler angle="radian"/><option gravity="0 0 0"/><worldbody>
      <body name="upper"><joint name="shoulder" axis="0 0 1" {shoulder}/>
        <geom type="capsule" fromto="0 0 0 1 0 0" size="0.05"/>
        <body name="fore" pos="1 0 0"><joint name="elbow" axis="0 0 1" range="{elbow}"/>
          <geom type="capsule" fromto="0 0 0 1 0 0" size="0.05"/><site name="tip" pos="1 0 0"/></body></body>
      <body name="spare_lo" pos="0 0 -2"><joint name="spare_lo" axis="1 0 0" range="-0.8 1.2"/><geom size="0.1"/></body>
      <body name="spare_hi" pos="0 0 -3"><joint name="spare_hi" axis="1 0 0" range="-0.6 1.4"/><geom size="0.1"/></body>
      <body name="spare_free" pos="0 0 -4"><joint name="spare_free" axis="1 0 0"/><geom size="0.1"/></body>
    </worldbody></mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def _slide():
    """One slide joint along world x carrying the site 'pen' at its origin: the pen's x is q itself."""
    xml = """<mujoco><worldbody><body name="carriage"><joint name="rail" type="slide" axis="1 0 0" range="-0.5 0.5"/>
      <geom size="0.05"/><site name="pen"/></body></worldbody></mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def _fk(m, frame, q):
    d = mujoco.MjData(m)
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    return frame.pose(d)


def _half_grid(K, h=0.005, t0=0.0):
    return t0 + 0.5 * h * np.arange(2 * K - 1)


def _still(t, p, quat=None):
    """A task path holding position p (and orientation quat) on the times t."""
    z = np.zeros((len(t), 3))
    if quat is None:
        return TaskPath(t, np.tile(p, (len(t), 1)), z, z)
    return TaskPath(t, np.tile(p, (len(t), 1)), z, z, np.tile(quat, (len(t), 1)), z, z)


def _rotvec_quat(r):
    """Unit quaternion of the rotation vector r (3,)."""
    th = float(np.linalg.norm(r))
    return np.concatenate([[math.cos(th / 2)], np.sin(th / 2) * np.asarray(r) / th])


# ---------------------------------------------------------------------------------- Frame lookup


def test_frame_find_returns_sites_and_bodies_with_mujocos_ids():
    m, *_ = _arm7()
    assert Frame.find(m, "flange") == Frame("flange", "site", m.site("flange").id)
    assert Frame.find(m, "link1") == Frame("link1", "body", 1)  # the first body after the world
    assert Frame.find(m, "link7") == Frame("link7", "body", m.body("link7").id)


def test_the_world_body_is_no_frame():
    m, *_ = _arm7()
    allowed = "flange, link1, link2, link3, link4, link5, link6, link7"  # the world body is not among them
    with pytest.raises(IKError, match=rf"^no site or body 'world' \(allowed: {allowed}\)$"):
        Frame.find(m, "world")


def test_a_body_frames_jacobian_and_jdot_are_the_derivatives_of_its_forward_kinematics():
    """_Kinematics.at for a body frame: J = d x / d q (position rows) and the rotation rows from the
    change of orientation, J' q' = d/dt (J) q', all by central differences of MuJoCo's forward kinematics."""
    m, home, _, _ = _arm7()
    frame = Frame.find(m, "link6")
    kin = ct._Kinematics(m, frame, True)
    rng = np.random.default_rng(3)
    q, v = home + 0.1 * rng.normal(size=7), rng.normal(size=7)
    x, quat, J, jdv = kin.at(q, v)
    x_fk, quat_fk = _fk(m, frame, q)
    np.testing.assert_array_equal(x, x_fk)
    np.testing.assert_array_equal(quat, quat_fk)
    assert J.shape == (6, 7)
    eps = 1e-6
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = eps
        (xp, qp), (xm, qm) = _fk(m, frame, q + dq), _fk(m, frame, q - dq)
        np.testing.assert_allclose(J[:3, i], (xp - xm) / (2 * eps), atol=1e-8)
        turn = ct._orientation_error(qp, quat_fk) - ct._orientation_error(qm, quat_fk)
        np.testing.assert_allclose(J[3:, i], turn / (2 * eps), atol=1e-8)
    J = J.copy()
    jp = ct._Kinematics(m, frame, True).at(q + eps * v, v)[2].copy()
    jm = ct._Kinematics(m, frame, True).at(q - eps * v, v)[2].copy()
    np.testing.assert_allclose(jdv, (jp - jm) @ v / (2 * eps), atol=1e-6)


# ------------------------------------------------------------------------ small closed forms


def test_orientation_error_is_the_world_rotation_vector_between_the_two():
    rng = np.random.default_rng(5)
    for _ in range(5):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        r = rng.normal(size=3)
        r *= rng.uniform(0.1, 3.0) / np.linalg.norm(r)
        target = np.zeros(4)
        mujoco.mju_mulQuat(target, _rotvec_quat(r), quat)  # r applied in the world frame after quat
        np.testing.assert_allclose(ct._orientation_error(target, quat), r, atol=1e-12)


def test_orientation_error_keeps_its_relative_precision_for_tiny_rotations_of_either_quaternion_sign():
    """The Newton solve compares this error with 1e-12. From the world-aligned orientation (the quaternion
    product is then exact) a rotation of 1e-10 rad comes out to rounding, relative, whichever of the
    two quaternions of the target is given and whatever the signs of the axis: no detour through
    2 pi - angle, which would leave ~4e-16 rad absolute (4e-6 of it)."""
    identity = np.array([1.0, 0.0, 0.0, 0.0])
    for sign in (1.0, -1.0):
        for axis in ([-1.0, 0.3, 0.2], [0.5, -1.0, 0.4], [-0.2, -0.3, -1.0], [1.0, 0.5, 0.5]):
            r = 1e-10 * np.array(axis) / np.linalg.norm(axis)
            np.testing.assert_allclose(ct._orientation_error(sign * _rotvec_quat(r), identity), r, rtol=1e-12, atol=0)


def test_damped_pseudo_inverse_is_its_svd_closed_form():
    """J# = V diag(s / (s^2 + lambda^2)) U^T, with a singular value at 2 lambda where the damping matters."""
    lam = ct.DAMPING
    rng = np.random.default_rng(7)
    for rows in (3, 6):
        U, _ = np.linalg.qr(rng.normal(size=(rows, rows)))
        V, _ = np.linalg.qr(rng.normal(size=(7, 7)))
        s = np.concatenate([[1.3, 2 * lam], np.linspace(0.4, 0.9, rows - 2)])
        J = U @ np.diag(s) @ V[:, :rows].T
        want = V[:, :rows] @ np.diag(s / (s**2 + lam**2)) @ U.T
        np.testing.assert_allclose(ct._dls(J), want, rtol=1e-6, atol=1e-6 * np.abs(want).max())


# --------------------------------------------------------------------- ODE against closed forms


def test_clik_error_decays_as_the_critically_damped_task_feedback_predicts():
    """Started off a still target by (delta, rot) with q_d'(0) the minimum-norm solution (zero), the task
    error obeys e'' + 2 w e' + w^2 e = 0, so |e(t)| = |e0| (1 + w t) exp(-w t), w = TASK_OMEGA: exactly for
    the position (x'' = J q'' + J' q' = a), to first order in |e0| (5e-5 rad) for the rotation vector."""
    m, home, x0, quat0 = _arm7()
    delta, rot = np.array([3e-6, -2e-6, 2e-6]), np.array([4e-5, 2e-5, -1e-5])
    target = np.zeros(4)
    mujoco.mju_mulQuat(target, _rotvec_quat(rot), quat0)
    t = _half_grid(121)
    jp = solve(m, Frame.find(m, "flange"), _still(t, x0 + delta, target), home, home)
    tk = t[::2]
    decay = (1 + OMEGA * tk) * np.exp(-OMEGA * tk)
    np.testing.assert_allclose(jp.position_residual, np.linalg.norm(delta) * decay, rtol=0, atol=1e-4 * np.linalg.norm(delta))
    np.testing.assert_allclose(jp.orientation_residual, np.linalg.norm(rot) * decay, rtol=0, atol=1e-3 * np.linalg.norm(rot))
    np.testing.assert_array_equal(jp.q[0], home)
    # the returned q, q' are the task's: MuJoCo's forward kinematics and Jacobian of them
    frame = Frame.find(m, "flange")
    for k in (0, 30, 120):
        x, _ = _fk(m, frame, jp.q[k])
        np.testing.assert_allclose(x0 + delta - x, delta * decay[k], atol=1e-4 * np.linalg.norm(delta))


def _spare_run():
    m = _planar()
    frame = Frame.find(m, "tip")
    q0 = np.array([0.4, 1.1, -0.75, 1.35, 0.3])
    posture = np.array([0.0, 0.0, -0.75, 1.35, -0.2])
    x0, _ = _fk(m, frame, q0)
    K = 801  # 4 s at 5 ms
    t = _half_grid(K)
    return m, q0, posture, t, solve(m, frame, _still(t, x0), q0, posture)


def test_a_joint_the_task_does_not_see_follows_the_posture_task_in_closed_form():
    """spare_free (no range) is in the null space: q'' = Kn (p - q) - Dn q', Kn = w^2, Dn = 2 w,
    w = POSTURE_OMEGA, from q'(0) = 0: q - p = (q0 - p)(1 + w t) exp(-w t) (RK4 at h = 5 ms: error
    O((w h)^4) ~ 4e-7 of the offset). The arm's own joints hold still on the still target."""
    m, q0, posture, t, jp = _spare_run()
    tk = t[::2]
    d0 = q0[4] - posture[4]
    want = posture[4] + d0 * (1 + POSTURE_OMEGA * tk) * np.exp(-POSTURE_OMEGA * tk)
    np.testing.assert_allclose(jp.q[:, 4], want, rtol=0, atol=1e-6 * abs(d0))
    wantv = -d0 * POSTURE_OMEGA**2 * tk * np.exp(-POSTURE_OMEGA * tk)
    np.testing.assert_allclose(jp.qd[:, 4], wantv, rtol=0, atol=1e-6 * abs(d0) * POSTURE_OMEGA)
    np.testing.assert_allclose(jp.q[:, :2], np.tile(q0[:2], (len(tk), 1)), atol=1e-12)
    assert np.all(jp.orientation_residual == 0.0)  # a position-only task has no orientation residual
    assert jp.position_residual.shape == (len(tk),) and jp.position_residual.max() <= 1e-12


def test_the_null_space_pushes_a_joint_out_of_the_margin_at_its_range_ends():
    """A posture inside the 5 % margin at a range end: there q'' = Kn (p - q) + G (soft - q) - Dn q',
    soft = lo + 0.05 span (or hi - 0.05 span), so q settles at (Kn p + G soft) / (Kn + G). The transient
    decays as exp(-Dn t / 2) = exp(-5 t) in and out of the margin: after 4 s, 2e-9 of the 0.05 start offset."""
    m, q0, posture, t, jp = _spare_run()
    kn = POSTURE_OMEGA**2
    for i, soft in ((2, -0.8 + 0.05 * 2.0), (3, 1.4 - 0.05 * 2.0)):  # spare_lo [-0.8, 1.2], spare_hi [-0.6, 1.4]
        assert m.jnt_range[i, 1] - m.jnt_range[i, 0] == 2.0
        want = (kn * posture[i] + GAIN * soft) / (kn + GAIN)
        assert abs(jp.q[-1, i] - want) <= 1e-8, (i, jp.q[-1, i], want)
        assert abs(jp.qd[-1, i]) <= 1e-6


def test_planar_two_link_ik_is_the_closed_form_elbow_solution():
    m = _planar()
    frame = Frame.find(m, "tip")
    x, y = 1.2, 0.7
    c2 = (x * x + y * y - 2.0) / 2.0
    q2 = math.acos(c2)  # elbow-up branch, the guess's
    q1 = math.atan2(y, x) - math.atan2(math.sin(q2), 1.0 + c2)
    guess = np.array([0.2, 0.9, 0.1, 0.2, 0.3])
    t = _half_grid(3)
    q = initial_solve(m, frame, _still(t, np.array([x, y, 0.0])), guess, guess)
    np.testing.assert_allclose(q[:2], [q1, q2], atol=1e-10)
    np.testing.assert_array_equal(q[2:], guess[2:])  # the spare joints are at their posture already


@pytest.mark.parametrize("guess_elbow", [0.5, -0.5])
def test_a_target_reachable_only_beyond_the_elbows_range_is_refused_not_solved_outside_it(guess_elbow):
    """Elbow range [-0.6, 0.6]: the tip's distance from the shoulder is at least |1 + e^{0.6 i}| = 1.911,
    and the target at 1.755 needs the elbow at +-1 rad. The Newton iterate is kept in the range, so the
    start is refused with its residual rather than returned outside the range."""
    m = _planar(elbow="-0.6 0.6", shoulder="")
    frame = Frame.find(m, "tip")
    r = math.sqrt(2 + 2 * math.cos(1.0))
    guess = np.array([0.0, guess_elbow, 0.0, 0.0, 0.0])
    with pytest.raises(IKError, match=r"^the path is unreachable or singular: position residual [0-9.e+]+ mm at t = 0 s"):
        initial_solve(m, frame, _still(_half_grid(2), np.array([r, 0.0, 0.0])), guess, guess)


def test_initial_solve_turns_the_flange_in_place_to_the_target_orientation():
    """The guess has the position exactly, the orientation off by 0.1 rad about world x: the solve has
    to move, and MuJoCo's forward kinematics of its q has both."""
    m, home, x0, quat0 = _arm7()
    target = np.zeros(4)
    mujoco.mju_mulQuat(target, _rotvec_quat([0.1, 0.0, 0.0]), quat0)
    frame = Frame.find(m, "flange")
    q = initial_solve(m, frame, _still(_half_grid(2), x0, target), home, home)
    x, quat = _fk(m, frame, q)
    np.testing.assert_allclose(x, x0, atol=1e-10)
    assert 2 * math.acos(min(1.0, abs(float(quat @ target)))) <= 1e-7


def test_initial_solve_returns_a_float_joint_vector_from_an_integer_guess_on_the_path():
    m = _slide()
    q = initial_solve(m, Frame.find(m, "pen"), _still(_half_grid(2), np.zeros(3)), [0], [0])
    assert q.dtype == np.float64 and q.tolist() == [0.0]


# ------------------------------------------------------------------ refusals with exact messages


def _ramp(t, p0, rate):
    z = np.zeros((len(t), 3))
    p = z.copy()
    p[:, 0] = p0 + rate * t
    pd = z.copy()
    pd[:, 0] = rate
    return TaskPath(t, p, pd, z)


def test_solve_names_the_joint_its_value_and_range_at_the_first_node_outside():
    """The pen (x = q) on x = 0.2987 + 0.5 t leaves the rail's range [-0.5, 0.5] at t = 0.4026 s: the first
    node after it is t = 0.405 s, q = 0.5012."""
    m = _slide()
    t = _half_grid(121)
    with pytest.raises(IKError) as err:
        solve(m, Frame.find(m, "pen"), _ramp(t, 0.2987, 0.5), np.array([0.2987]), np.zeros(1))
    assert str(err.value) == "the path drives joint 'rail' to 0.5012, outside its range [-0.5, 0.5], at t = 0.405 s"


def test_solve_refuses_a_solution_that_stops_being_finite_at_the_first_such_node():
    """A NaN in the target at t = 10 ms (sample 4, the third node) makes q'' there non-finite."""
    m = _slide()
    t = _half_grid(11)
    path = _ramp(t, 0.0, 0.1)
    path.p[4, 0] = np.nan
    with pytest.raises(IKError) as err:
        solve(m, Frame.find(m, "pen"), path, np.zeros(1), np.zeros(1))
    assert str(err.value) == "the path is singular: the joint solution stops being finite at t = 0.01 s"


@pytest.mark.parametrize("end", [-0.5, 0.5])
def test_a_path_at_a_range_end_is_accepted(end):
    """The range is closed: the pen held exactly at an end of the rail's range is inside it."""
    m = _slide()
    t = np.arange(21) * 1e-3
    pen = Frame.find(m, "pen")
    jp = joint_reference(m, pen, lambda tt: _still(tt, np.array([end, 0.0, 0.0])), t, np.array([end]), np.zeros(1))
    assert jp.q[0, 0] == end
    assert np.all(np.abs(jp.q) <= 0.5)


def test_joint_reference_catches_a_range_exit_between_the_ik_nodes():
    """x = 0.503 - 800 (t - 2.5 ms)^2 is inside the range at the IK's nodes (0, 5, 10 ms: x <= 0.498) but
    not between them; the quintic resampling reproduces the parabola, so the fine grid sees x = 0.5012 at
    t = 1 ms first."""
    m = _slide()

    def target(tt):
        z = np.zeros((len(tt), 3))
        p, pd, pdd = z.copy(), z.copy(), z.copy()
        p[:, 0] = 0.503 - 800.0 * (tt - 0.0025) ** 2
        pd[:, 0] = -1600.0 * (tt - 0.0025)
        pdd[:, 0] = -1600.0
        return TaskPath(tt, p, pd, pdd)

    with pytest.raises(IKError) as err:
        joint_reference(m, Frame.find(m, "pen"), target, np.arange(11) * 1e-3, np.zeros(1), np.zeros(1))
    assert str(err.value) == "the path drives joint 'rail' to 0.5012, outside its range [-0.5, 0.5], at t = 0.001 s"


def _wobble(tt, amp):
    """amp sin^3(pi t / 2.5 ms) and its two derivatives: all three vanish on the IK's half-step samples
    (multiples of 2.5 ms), so the IK sees a still target and only the fine grid sees the wobble."""
    w = math.pi / 0.0025
    s, c = np.sin(w * tt), np.cos(w * tt)
    return amp * s**3, amp * 3 * s**2 * c * w, amp * (6 * s * c**2 - 3 * s**3) * w * w


def _slide_wobble(amp):
    def target(tt):
        z = np.zeros((len(tt), 3))
        p, pd, pdd = z.copy(), z.copy(), z.copy()
        p[:, 0], pd[:, 0], pdd[:, 0] = _wobble(tt, amp)
        p[:, 0] += 0.1
        return TaskPath(tt, p, pd, pdd)

    return target


def test_the_fine_grid_position_residual_is_the_wobble_the_ik_steps_over():
    m = _slide()
    t = np.arange(21) * 1e-3
    amp = 8e-6  # m: the largest residual, amp sin^3(0.4 pi) = 6.9e-6 m, is within the 1e-5 m tolerance
    jp = joint_reference(m, Frame.find(m, "pen"), _slide_wobble(amp), t, np.zeros(1), np.zeros(1))
    np.testing.assert_allclose(jp.position_residual, np.abs(_wobble(t, amp)[0]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(jp.q[:, 0], 0.1, atol=1e-12)
    assert np.all(jp.orientation_residual == 0.0)


def test_a_position_residual_above_tolerance_on_the_fine_grid_is_refused_at_its_first_time():
    """The residual at t = 1 ms is amp sin^3(0.4 pi) = 1.2349e-5 m, chosen so that three significant
    digits of it in mm (0.0123) pin the unit conversion; 2 ms has 2.5e-6 m, within tolerance."""
    m = _slide()
    amp = 1.2349e-5 / math.sin(0.4 * math.pi) ** 3
    with pytest.raises(IKError) as err:
        joint_reference(m, Frame.find(m, "pen"), _slide_wobble(amp), np.arange(21) * 1e-3, np.zeros(1), np.zeros(1))
    assert str(err.value) == (
        "the path is unreachable or singular: position residual 0.0123 mm at t = 0.001 s (tolerance 0.01 mm, 0.00573 deg)"
    )


def _arm7_turn_wobble(m, x0, quat0, amp):
    """The flange held at x0 while turning about world x by amp sin^3(pi t / 2.5 ms)."""

    def target(tt):
        phi, dphi, ddphi = _wobble(tt, amp)
        turns = np.array([_rotvec_quat([f, 0, 0]) if f else [1.0, 0, 0, 0] for f in phi])
        quat = ct._qmul(turns, np.tile(quat0, (len(tt), 1)))
        z = np.zeros((len(tt), 3))
        w, wd = z.copy(), z.copy()
        w[:, 0], wd[:, 0] = dphi, ddphi
        return TaskPath(tt, np.tile(x0, (len(tt), 1)), z, z, quat, w, wd)

    return target


def test_the_fine_grid_orientation_residual_is_the_turn_the_ik_steps_over():
    m, home, x0, quat0 = _arm7()
    t = np.arange(11) * 1e-3
    amp = 5e-5  # rad: at most 4.3e-5 rad, within the 1e-4 rad tolerance
    jp = joint_reference(m, Frame.find(m, "flange"), _arm7_turn_wobble(m, x0, quat0, amp), t, home, home)
    # 2 arccos |q . q_t| resolves an angle th to 2 eps / sin(th / 2) ~ 1e-11 rad here (eps = 2.2e-16)
    np.testing.assert_allclose(jp.orientation_residual, np.abs(_wobble(t, amp)[0]), rtol=0, atol=1e-10)
    assert jp.orientation_residual.max() > 4e-5
    assert jp.position_residual.shape == (11,) and jp.position_residual.max() <= 1e-12


def test_an_orientation_residual_above_tolerance_on_the_fine_grid_is_refused_at_its_first_time():
    """2e-4 sin^3(0.4 pi) rad = 1.72e-4 rad = 0.00986 deg at t = 1 ms, the position exact."""
    m, home, x0, quat0 = _arm7()
    with pytest.raises(IKError) as err:
        joint_reference(m, Frame.find(m, "flange"), _arm7_turn_wobble(m, x0, quat0, 2e-4), np.arange(11) * 1e-3, home, home)
    assert math.isclose(math.degrees(2e-4 * math.sin(0.4 * math.pi) ** 3), 0.009857, rel_tol=1e-4)
    assert str(err.value) == (
        "the path is unreachable or singular: orientation residual 0.00986 deg at t = 0.001 s (tolerance 0.01 mm, 0.00573 deg)"
    )


# ------------------------------------------------------------------------------- sampling grid


@pytest.mark.parametrize(
    "t, step, H, nodes",
    [
        (0.3 + 1e-3 * np.arange(11), 0.005, 0.005, 3),  # step a multiple of dt; 10 steps of dt = 2 IK steps
        (1e-3 * np.arange(12), 0.005, 0.005, 4),  # 11 steps of dt: 3 IK steps to cover them
        (np.array([0.0, 0.003]), 0.005, 0.006, 2),  # the step rounded to the nearest multiple of dt (2 dt)
        (5e-3 * np.arange(5), 0.005, 0.005, 5),  # dt = step: one dt per IK step
        (1e-2 * np.arange(4), 0.005, 0.01, 4),  # dt > step: at least one dt per IK step
    ],
)
def test_the_target_is_sampled_on_the_half_step_grid_covering_t_and_on_t(t, step, H, nodes):
    """TaskPath's grid t0 + (H/2) [0 .. 2K - 2] with H the step as a whole number of grid spacings (at
    least one) and K the fewest nodes reaching t[-1]; then the check on t itself."""
    m = _slide()
    calls = []

    def target(tt):
        calls.append(np.array(tt))
        return _still(tt, np.array([0.1, 0.0, 0.0]))

    joint_reference(m, Frame.find(m, "pen"), target, t, np.zeros(1), np.zeros(1), step=step)
    assert len(calls) == 2
    np.testing.assert_allclose(calls[0], t[0] + 0.5 * H * np.arange(2 * nodes - 1), rtol=0, atol=1e-15)
    assert calls[0][-1] >= t[-1] - 1e-15 and calls[0][-3] < t[-1]
    np.testing.assert_array_equal(calls[1], t)


@pytest.mark.parametrize("orientation", [False, True])
def test_initial_solve_lands_on_the_path_at_the_point_nearest_the_posture_in_the_null_space(orientation):
    """arm7 from home to a target 6 cm away, the posture elsewhere: the q returned is on the path (MuJoCo's
    forward kinematics) and the posture offset has (almost) no component left in the null space of the
    task Jacobian (mj_jacSite, null basis by SVD): the first-order condition of the nearest point."""
    m, home, x0, quat0 = _arm7()
    frame = Frame.find(m, "flange")
    posture = home + 0.3 * np.random.default_rng(1).normal(size=7)
    target = x0 + np.array([0.05, -0.03, 0.02])
    q = initial_solve(m, frame, _still(_half_grid(2), target, quat0 if orientation else None), home, posture)
    d = mujoco.MjData(m)
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    np.testing.assert_allclose(d.site_xpos[frame.id], target, atol=1e-10)
    jp, jr = np.zeros((3, 7)), np.zeros((3, 7))
    mujoco.mj_jacSite(m, d, jp, jr, frame.id)
    J = np.vstack([jp, jr]) if orientation else jp
    null = np.linalg.svd(J)[2][len(J):]
    assert np.linalg.norm(null @ (posture - q)) <= 1e-3 * np.linalg.norm(posture - q)
    assert np.all((q >= m.jnt_range[:, 0]) & (q <= m.jnt_range[:, 1]))


def test_quintic_resampling_extrapolates_the_end_pieces_outside_the_nodes():
    """Times before the first node (by more than one interval) and after the last take the first and last
    pieces: for nodes of one global quintic, that quintic and its derivatives."""
    coef = np.array([0.3, -1.0, 2.0, 0.5, -4.0, 1.5])

    def f(t, order):
        c = np.polynomial.polynomial.polyder(coef, order) if order else coef
        return np.polynomial.polynomial.polyval(t, c)[:, None]

    nodes = 0.1 * np.arange(4)
    t = np.array([-0.25, -0.15, -0.05, 0.32, 0.37])
    got = ct.quintic_resample(nodes, f(nodes, 0), f(nodes, 1), f(nodes, 2), t)
    for order in range(3):
        np.testing.assert_allclose(got[order], f(t, order), rtol=1e-10, atol=1e-10)


def _world_mark():
    """A site 'mark' fixed at the world origin (no joint moves it) next to one hinge."""
    xml = """<mujoco><worldbody><site name="mark"/><body name="b"><joint name="h" axis="0 0 1"/><geom size="0.1"/></body>
      </worldbody></mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def test_residuals_equal_to_the_tolerances_are_accepted():
    """POSITION_TOL and ORIENTATION_TOL bound the accepted residuals ('a larger residual is refused'): a
    frame the joints cannot move, asked to be exactly 1e-5 m and exactly 1e-4 rad (as MuJoCo computes the
    rotation vector of the quaternion (cos, sin(5e-5), 0, 0)) away, is accepted."""
    m = _world_mark()
    s = math.sin(5e-5)
    target = np.array([math.sqrt(1 - s * s), s, 0.0, 0.0])
    p = np.array([1e-5, 0.0, 0.0])
    assert np.linalg.norm(p) == ct.POSITION_TOL
    assert np.linalg.norm(ct._orientation_error(target, np.array([1.0, 0, 0, 0]))) == ct.ORIENTATION_TOL
    q = initial_solve(m, Frame.find(m, "mark"), _still(_half_grid(2), p, target), np.zeros(1), np.zeros(1))
    assert q.shape == (1,)


def test_a_position_at_its_tolerance_with_an_orientation_beyond_is_refused_for_the_orientation():
    m = _world_mark()
    target = _rotvec_quat([1e-3, 0.0, 0.0])
    with pytest.raises(IKError) as err:
        initial_solve(m, Frame.find(m, "mark"), _still(_half_grid(2), np.array([1e-5, 0, 0]), target), np.zeros(1), np.zeros(1))
    assert str(err.value) == (
        "the path is unreachable or singular: orientation residual 0.0573 deg at t = 0 s (tolerance 0.01 mm, 0.00573 deg)"
    )
