"""One example per class of bad input (issue 10): the exact one-line message, exit code 2, and no
partial output. The property-based tests (test_fuzz_*.py) cover the same classes at random."""

from __future__ import annotations

import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from _cli import error_line, files_under, invoke, part_files

ROOT = Path(__file__).resolve().parent.parent
ARM = ROOT / "configs" / "arm.yaml"


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> dict[str, Path]:
    """A 40-point dataset of a 0.2 s arm run and an isotropic GP trained on it."""
    tmp = tmp_path_factory.mktemp("tiny")
    data, model = tmp / "data.npz", tmp / "model.npz"
    res = invoke("collect", ARM, "-o", data, "-n", 40, "--rounds", 1, "--set", "simulation.duration=0.2", "-q")
    assert res.exit_code == 0, res.output
    res = invoke("train", data, "-o", model, "--isotropic", "--holdout", 0)
    assert res.exit_code == 0, res.output
    return {"data": data, "model": model}


def _config(tmp_path: Path, edit) -> Path:
    data = yaml.safe_load(ARM.read_text())
    edit(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _run_refused(tmp_path: Path, cfg: Path, *extra) -> str:
    out = tmp_path / "out"
    res = invoke("run", cfg, "-o", out, "-q", *extra)
    line = error_line(res)
    assert not out.exists()  # nothing written for a refused input
    return line


# ----------------------------------------------------------------------------- divergence


def test_diverging_run_writes_metrics_with_nulls_and_its_recording(tmp_path):
    """A run whose control overflows: metrics.json has null where numbers are not finite, the status
    says why, run.rrd holds what was computed and verifies; exit 2 with the status."""
    out = tmp_path / "o"
    blowup = ["--set", "controllers.nfttsm.alpha=1e12", "--set", "controllers.nfttsm.r=10", "--set", "controllers.nfttsm.p=0.09"]
    res = invoke("run", ARM, "-o", out, "--duration", 1, "-q", *blowup)
    status = "diverged at t = 0.0000 s: the control became non-finite or huge (mjWARN_BADCTRL)"
    assert error_line(res) == f"error: the run {status}; metrics cover the steps before that"
    text = (out / "metrics.json").read_text()
    assert "Infinity" not in text and "NaN" not in text
    m = json.loads(text)
    assert m["status"] == status
    assert m["axes"]["j1"]["effort_u2"] is None  # u^2 overflowed: null, not a crash
    assert m["axes"]["j1"]["IAE"] > 0  # the finite numbers are kept
    rerun = shutil.which("rerun")
    assert rerun, "the rerun CLI comes with rerun-sdk"
    check = subprocess.run([rerun, "rrd", "verify", str(out / "run.rrd")], capture_output=True, text=True)
    assert check.returncode == 0, check.stderr
    assert not part_files(tmp_path)


def test_diverging_run_leaves_no_mujoco_log_in_the_working_folder(tmp_path):
    """MuJoCo writes MUJOCO_LOG.TXT into the cwd on a warning unless a callback is installed;
    gpnft installs one when its plant module is imported (a fresh process, a real divergence)."""
    args = ["run", str(ARM), "-c", "pid", "--dt", "0.05", "--duration", "2", "-o", "o", "-q", "--no-record"]
    args += ["--set", "controllers.pid.kp=1e6", "--set", "controllers.pid.kd=1e5"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-m", "gpnft", *args], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert proc.returncode == 2, proc.stderr
    assert "diverged at t =" in proc.stderr and "Traceback" not in proc.stderr
    assert sorted(files_under(tmp_path)) == ["o", "o/metrics.json"]


def test_mujoco_warnings_go_to_the_gpnft_logger(tmp_path, monkeypatch, caplog):
    import mujoco

    import gpnft.plants.base as plant

    monkeypatch.chdir(tmp_path)
    assert mujoco.get_mju_user_warning() is not None  # installed at import
    m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><joint/><geom size='1'/></body></worldbody></mujoco>")
    d = mujoco.MjData(m)
    d.qpos[:] = np.nan
    with caplog.at_level("WARNING", logger="gpnft.mujoco"):
        mujoco.mj_step(m, d)
    assert any("MuJoCo warning: Nan, Inf or huge value in QPOS" in r.getMessage() for r in caplog.records)
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert plant.MUJOCO_LOG.name == "gpnft.mujoco"


# ----------------------------------------------------------------------------- physical ranges at load


@pytest.mark.parametrize(
    "override, message",
    [
        ("plant.truth.m1=1e308", "field 'plant.truth.m1': must be in [0.001, 1e6], got 1e+308"),
        ("plant.truth.l2=0", "field 'plant.truth.l2': must be in [0.001, 100], got 0.0"),
        ("plant.nominal.m2=-1", "field 'plant.nominal.m2': must be in [0.001, 1e6], got -1.0"),
        ("plant.actuator_limit=0", "field 'plant.actuator_limit': must be in (0, 1e9], got [0.0]"),
        ("plant.actuator_limit=[10, -5]", "field 'plant.actuator_limit': must be in (0, 1e9], got [10.0, -5.0]"),
        ("simulation.dt=1e-9", "field 'simulation.dt': must be in [1e-6, 1], got 1e-09"),
        ("simulation.q0=.nan", "field 'simulation.q0': must be in [-1e6, 1e6], got nan"),
        ("controllers.nfttsm.K_c=1e300", "field 'controllers.nfttsm.K_c': must be a finite number in [-1e12, 1e12], got 1e+300"),
        ("controllers.nfttsm.rho2=0", "field 'controllers.nfttsm.rho2': must be > 1 (docs/theory.md#law-25)"),
        ("controllers.nfttsm.p=0.9", "field 'controllers.nfttsm.p': must satisfy 1/rho2 < p*r < 1 (docs/theory.md#law-25)"),
        ("controllers.eso_ntsm.gamma=2.5", "field 'controllers.eso_ntsm.gamma': must satisfy 1 < gamma < 2 (NTSM surface)"),
        ("controllers.anftsm.xi2=1.5", "field 'controllers.anftsm.xi2': must satisfy xi2 > xi1 (fast terminal surface)"),
        ("collect.seed=-1", "field 'collect.seed': must be in [0, 4294967295], got -1"),
        (
            "simulation.duration=100",
            "field 'simulation.duration': with dt = 1e-6 s this is 100000000 steps, at most 10000000 are allowed",
        ),
    ],
)
def test_physical_ranges_are_checked_at_load(tmp_path, override, message):
    extra = ["--set", "simulation.dt=1e-6"] if override.startswith("simulation.duration") else []
    assert _run_refused(tmp_path, ARM, "--set", override, *extra) == f"error: {ARM}: {message}"


def test_payload_mass_must_stay_positive_over_the_horizon(tmp_path):
    """2 cos t drops below 0.001 kg between the grid points 1.570 s (0.0016) and 1.571 s (-0.0004)."""
    cfg = ROOT / "configs" / "arm_load.yaml"
    line = _run_refused(tmp_path, cfg, "--set", "plant.payload_mass=2*cos(t)", "--duration", 2)
    assert line == (
        f"error: {cfg}: field 'plant.payload_mass': must stay in [0.001, 1e6] kg over the horizon [0, 2] s; "
        "at t = 1.571 s it is -0.000407346"
    )


@pytest.mark.parametrize(
    "override, message",
    [
        (
            "disturbance=[1/(t - 0.25), 0]",
            "field 'disturbance[0]': must stay finite and within +-1e12 over the horizon [0, 1] s; ",
        ),
        (
            "reference=[0, sqrt(t)]",
            "field 'reference[1]': its first derivative must stay finite and within +-1e12 over the horizon",
        ),
        (
            "reference=[exp(100*t), 0]",
            "field 'reference[0]': must stay finite and within +-1e12 over the horizon [0, 1] s; at t = 0.277",
        ),
    ],
)
def test_formulas_must_be_finite_over_the_horizon(tmp_path, override, message):
    line = _run_refused(tmp_path, ARM, "--set", override, "--duration", 1)
    assert line.startswith(f"error: {ARM}: {message}")


def test_first_non_finite_time_is_reported(tmp_path):
    line = _run_refused(tmp_path, ARM, "--set", "disturbance=[1/(t - 0.25), 0]", "--duration", 1)
    assert line.endswith("at t = 0.25 s it is inf")


def test_hostile_formulas_are_bounded(tmp_path):
    product = "*".join(["sin(t)"] * 40)  # 40 factors: d2 has more than 20000 terms
    line = _run_refused(tmp_path, ARM, "--set", f"disturbance=['{product}', 0]")
    assert line == (
        f"error: {ARM}: field 'disturbance[0]': formula too complex: it or a derivative has more than 20000 terms or 300 levels"
    )
    line = _run_refused(tmp_path, ARM, "--set", "disturbance=['" + "-" * 500 + "t', 0]")
    assert line == f"error: {ARM}: field 'disturbance[0]': formula nested more than 100 levels deep"


# ----------------------------------------------------------------------------- files that are not scenarios


def test_binary_and_utf16_config_files(tmp_path):
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(bytes(range(256)) * 4)
    assert _run_refused(tmp_path, binary) == (
        f"error: {binary}: field '<file>': not UTF-8 text (invalid byte at offset 128; binary file?)"
    )
    utf16 = tmp_path / "utf16.yaml"
    utf16.write_text(ARM.read_text(), encoding="utf-16")
    assert _run_refused(tmp_path, utf16) == f"error: {utf16}: field '<file>': is UTF-16 text; save it as UTF-8"


def test_yaml_bomb_and_huge_file(tmp_path):
    bomb = tmp_path / "bomb.yaml"
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, 9)]  # 10^9 leaves
    bomb.write_text("\n".join(lines) + "\n")
    assert _run_refused(tmp_path, bomb) == f"error: {bomb}: field '<file>': expands to more than 100000 values (YAML aliases?)"
    huge = tmp_path / "huge.yaml"
    huge.write_text("# " + "x" * 2_000_000 + "\n")
    assert _run_refused(tmp_path, huge) == (
        f"error: {huge}: field '<file>': larger than 1000000 bytes; a scenario file is a few kB of YAML"
    )


# ----------------------------------------------------------------------------- datasets and models


def _arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def _npz(path: Path, arrays: dict) -> Path:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    path.write_bytes(buf.getvalue())
    return path


def _train_refused(tmp_path: Path, data: Path) -> str:
    out = tmp_path / "m.npz"
    line = error_line(invoke("train", data, "-o", out))
    assert not out.exists() and not part_files(tmp_path)
    return line


def _run_with_model_refused(tmp_path: Path, model: Path) -> str:
    out = tmp_path / "run"
    line = error_line(invoke("run", ARM, "-c", "gp-nfttsm", "-m", model, "-o", out, "--duration", 0.05, "-q"))
    assert not out.exists()
    return line


def test_truncated_dataset(tiny, tmp_path):
    bad = tmp_path / "truncated.npz"
    raw = tiny["data"].read_bytes()
    bad.write_bytes(raw[: len(raw) // 2])
    assert _train_refused(tmp_path, bad) == (
        f"error: {bad}: not a readable .npz file, truncated or corrupted (BadZipFile: File is not a zip file)"
    )


def test_bit_flipped_dataset(tiny, tmp_path):
    raw = bytearray(tiny["data"].read_bytes())
    x = _arrays(tiny["data"])["X"]
    at = bytes(raw).index(x.tobytes()) + x.nbytes // 2  # inside the stored X array
    raw[at] ^= 0x10
    bad = tmp_path / "flipped.npz"
    bad.write_bytes(bytes(raw))
    assert _train_refused(tmp_path, bad) == (
        f"error: {bad}: not a readable .npz file, truncated or corrupted (BadZipFile: Bad CRC-32 for file 'X.npy')"
    )


def test_model_with_absurd_kernel_constant(tiny, tmp_path):
    a = _arrays(tiny["model"])
    huge = _npz(tmp_path / "huge.npz", {**a, "constant": np.full_like(a["constant"], 1e300)})
    assert _run_with_model_refused(tmp_path, huge) == f"error: {huge}: array 'constant' holds numbers beyond +-1e12"
    big = _npz(tmp_path / "big.npz", {**a, "constant": np.full_like(a["constant"], 1e10)})
    assert _run_with_model_refused(tmp_path, big) == (
        f"error: {big}: array 'constant' must lie in [1e-8, 1e8], got [10000000000.0, 10000000000.0]"
    )


def test_model_whose_kernel_matrix_cannot_be_factorised(tiny, tmp_path):
    """Every training input equal, signal variance at the accepted maximum and no noise: K is
    1e8 * ones + 1e-10 I, not positive definite in float64; the Cholesky failure is one line."""
    a = _arrays(tiny["model"])
    same = np.repeat(a["X"][:1], len(a["X"]), axis=0)
    bad = _npz(tmp_path / "singular.npz", {**a, "X": same, "constant": np.full(2, 1e8), "noise": np.zeros(2)})
    line = _run_with_model_refused(tmp_path, bad)
    assert line.startswith(f"error: {bad}: its kernel matrix cannot be factorised (")
    assert line.endswith("); the file is corrupted")


def test_empty_arrays(tiny, tmp_path):
    a = _arrays(tiny["model"])
    empty = _npz(tmp_path / "empty.npz", {**a, "X": np.zeros((0, a["X"].shape[1]))})
    assert _run_with_model_refused(tmp_path, empty) == f"error: {empty}: array 'X' is empty (shape (0, 7))"
    d = _arrays(tiny["data"])
    empty_y = _npz(tmp_path / "empty_y.npz", {**d, "Y": np.zeros((40, 0))})
    assert _train_refused(tmp_path, empty_y) == f"error: {empty_y}: array 'Y' is empty (shape (40, 0))"


def test_bad_metadata_types(tiny, tmp_path):
    d = _arrays(tiny["data"])
    meta = json.loads(str(d["meta"]))
    bad = _npz(tmp_path / "meta.npz", {**d, "meta": np.array(json.dumps({**meta, "axes": 5}))})
    assert _train_refused(tmp_path, bad) == f"error: {bad}: metadata 'axes' must be a non-empty list of names, got 5"


def test_bad_switching_gain_floor_in_a_dataset(tiny, tmp_path):
    """The K_c that gpnft collect stores for train's held-out warning: one number >= 0 per output, else one line."""
    d = _arrays(tiny["data"])
    meta = json.loads(str(d["meta"]))
    for value, shown in (([1.0], "[1.0]"), ([5.0, -1.0], "[5.0, -1.0]"), ("5", "'5'")):
        bad = _npz(tmp_path / "kc.npz", {**d, "meta": np.array(json.dumps({**meta, "switching_gain_floor": value}))})
        assert _train_refused(tmp_path, bad) == (
            f"error: {bad}: metadata 'switching_gain_floor' must be null or 2 numbers >= 0, got {shown}"
        )


def test_a_model_is_not_a_dataset_and_the_reverse(tiny, tmp_path):
    assert _train_refused(tmp_path, tiny["model"]) == (
        f"error: {tiny['model']}: is a gpnft GP model, not a dataset (datasets come from gpnft collect)"
    )
    assert _run_with_model_refused(tmp_path, tiny["data"]) == (
        f"error: {tiny['data']}: not a gpnft model (a gpnft dataset; expected format one of "
        "gpnft-gp/1, gpnft-gp-sparse/1, gpnft-gp-online/2)"
    )


def test_pickled_arrays_are_refused(tiny, tmp_path):
    a = _arrays(tiny["model"])
    bad = tmp_path / "pickled.npz"
    np.savez(bad, **{**a, "X": np.array([{"x": 1}], dtype=object)}, allow_pickle=True)
    assert _run_with_model_refused(tmp_path, bad) == f"error: {bad}: holds pickled objects, which gpnft refuses to load"


# ----------------------------------------------------------------------------- output paths and flags


def test_existing_file_where_a_folder_is_expected(tmp_path):
    f = tmp_path / "a_file"
    f.write_text("keep me")
    res = invoke("run", ARM, "-o", f, "--duration", 0.05, "-q")
    assert error_line(res) == f"error: --out: cannot write to {f}: is a file, not a folder"
    res = invoke("compare", ARM, "-o", f / "sub", "--duration", 0.05, "-q")
    assert error_line(res) == f"error: --out: cannot write to {f / 'sub'}: {f} is a file, not a folder"
    assert f.read_text() == "keep me"


def test_folder_where_a_file_is_expected(tmp_path):
    res = invoke("collect", ARM, "-o", tmp_path, "-n", 10, "-q")
    assert error_line(res) == f"error: --out: cannot write to {tmp_path}: it is a folder, expected a file name"


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root writes into read-only folders")
def test_folder_under_a_read_only_location(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        res = invoke("run", ARM, "-o", ro / "x" / "y", "--duration", 0.05, "-q")
        assert error_line(res) == f"error: --out: cannot write to {ro / 'x' / 'y'}: Permission denied"
    finally:
        ro.chmod(0o700)
    assert list(ro.iterdir()) == []


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux /proc")
def test_folder_under_proc_even_as_root(tmp_path):
    """/proc refuses new folders to everyone, root included; the probe leaves nothing behind."""
    res = invoke("run", ARM, "-o", "/proc/gpnft-test/out", "--duration", 0.05, "-q")
    assert error_line(res) == "error: --out: cannot write to /proc/gpnft-test/out: No such file or directory"


@pytest.mark.parametrize(
    "args, message",
    [
        (["collect", ARM, "-o", "d.npz", "--seed", "-1"], "error: --seed: must be in [0, 4294967295], got -1"),
        (["collect", ARM, "-o", "d.npz", "-n", "1"], "error: --samples: must be in [2, 1000000], got 1"),
        (["collect", ARM, "-o", "d.npz", "--rounds", "0"], "error: --rounds: must be in [1, 20], got 0"),
        (["train", "d.npz", "-o", "m.npz", "--seed", "-3"], "error: --seed: must be in [0, 4294967295], got -3"),
        (["train", "d.npz", "-o", "m.npz", "--holdout", "0.95"], "error: --holdout: must be in [0, 0.9), got 0.95"),
        (["sweep", ARM, "-g", "controllers.nfttsm.alpha=1,2", "-o", "s", "-j", "0"], "error: --jobs: must be in [1, 256], got 0"),
        (
            ["run", ARM, "-c", "lqr", "-o", "r"],
            "error: unknown controller 'lqr' (allowed: gp-nfttsm, nfttsm, eso-ntsm, anftsm, pid, oracle-nfttsm, tde-nfttsm, "
            "gp-eso-ntsm, gp-eso-nfttsm, gp-ntsm, eso-nfttsm)",
        ),
    ],
)
def test_bad_flag_values(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    assert error_line(invoke(*args)) == message
    assert files_under(tmp_path) == set()


def test_unknown_flag_and_command_are_one_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    line = error_line(invoke("run", ARM, "--bogus"))
    assert line.startswith("error: No such option: --bogus") and line.endswith("run --help')")
    line = error_line(invoke("rnu", ARM))
    assert line.startswith("error: No such command 'rnu'.")
    line = error_line(invoke("run", ARM, "--duration", "soon"))
    assert line.startswith("error: Invalid value for '--duration':")
    assert files_under(tmp_path) == set()


def test_collect_warm_start_refuses_a_model_of_other_inputs_and_a_sparse_model_in_one_line(tmp_path):
    from gpnft.gp.exact import save_gp, train_gp
    from gpnft.gp.sparse import SparseGP, save_sparse

    rng = np.random.default_rng(0)
    X, Y = rng.uniform(-1, 1, (40, 3)), rng.normal(size=(40, 2))
    meta = {"axes": ["j1", "j2"], "features": ["q", "t"], "feature_names": ["q[j1]", "q[j2]", "t"], "scenario": "other"}
    exact = train_gp(X, Y, meta, ard=False, holdout=0.0, seed=0, log=lambda *_: None)
    other = save_gp(exact, tmp_path / "other.npz")
    sparse = save_sparse(SparseGP.from_exact(exact, 10), tmp_path / "sparse.npz")
    out = tmp_path / "d.npz"
    line = error_line(invoke("collect", "arm", "--out", out, "-q", "--warm-start", other))
    assert line == f"error: {other}: --warm-start model has other axes or GP inputs than the scenario ({ARM})"
    line = error_line(invoke("collect", "arm", "--out", out, "-q", "--warm-start", sparse))
    assert line.startswith(f"error: {sparse}: --warm-start takes a model of gpnft train (format gpnft-gp/1), not ")
    assert not out.exists()
