"""Recordings opened with Rerun's own reader and CLI: entities, blueprint, row counts, docs."""

import shutil
import subprocess
from collections import defaultdict

import numpy as np
import pytest
from rerun.chunk import RrdReader

from gpnft.controllers import NFTTSM, PID
from gpnft.plants.base import Plant
from gpnft.recording import write_recording
from gpnft.sim.loop import simulate
from gpnft.sim.metrics import compute_metrics, markdown_table


def read(path):
    reader = RrdReader(path)
    store = reader.stream().collect()
    rows, static, batches = defaultdict(int), set(), {}
    for ch in store.stream():
        if ch.is_static:
            static.add(ch.entity_path)
            batches.setdefault(ch.entity_path, []).append(ch.to_record_batch())
        else:
            rows[ch.entity_path] += ch.num_rows
    bp_views = set()
    for entry in reader.blueprints():
        for ch in reader.stream(store=entry).collect().stream():
            if ch.entity_path.startswith("/view/") and ch.entity_path.count("/") == 2:
                bp_views.add(ch.entity_path)
    return rows, static, batches, bp_views, reader


def _colour(batches, path):
    for b in batches[path]:
        for name in b.schema.names:
            if name.endswith("SeriesLines:colors"):
                return b.column(name).to_pylist()[0]
    raise AssertionError(f"no colour on {path}")


@pytest.mark.parametrize("scenario", ["arm", "rdv"])
def test_compare_recording_structure(tmp_path, request, scenario):
    sc = request.getfixturevalue(scenario)
    plant = Plant(sc)
    duration = 20 * sc.simulation.dt * 50
    ros = [simulate(sc, c, plant=plant, duration=duration) for c in (NFTTSM(sc.controllers.nfttsm), PID(sc.controllers.pid))]
    steps = ros[0].steps
    md = markdown_table([compute_metrics(r) for r in ros])
    path = write_recording(tmp_path / "compare.rrd", ros, plant.model, md)
    rows, static, batches, views, reader = read(path)
    for c in ("nfttsm", "pid"):
        for ax in sc.axes:
            for quantity in ("plant/q", "error/position", "error/velocity", "control/u", "disturbance/d"):
                assert rows[f"/{quantity}/{ax}/{c}"] == steps
        bodies = [p for p in rows if p.startswith(f"/world/{c}/bodies/")]
        assert bodies and all(rows[p] == len(ros[0].scene_t) for p in bodies)
    for ax in sc.axes:
        assert rows[f"/sliding/s/{ax}/nfttsm"] == steps
        assert f"/sliding/s/{ax}/pid" not in rows  # PID has no sliding variable
        assert rows[f"/reference/q/{ax}"] == steps
        assert _colour(batches, f"/error/position/{ax}/nfttsm") != _colour(batches, f"/error/position/{ax}/pid")
    assert {"/docs/scenario", "/docs/metrics", "/docs/controllers/nfttsm", "/docs/controllers/pid"} <= static
    # the blueprint: one view per axis for 6 per-axis tabs, the 3D scene, the documents, and the
    # "Extra series" tab's plot of the per-step controller time (every run is timed)
    assert len(reader.blueprints()) == 1
    assert len(views) == 6 * sc.n + 1 + 4 + 1
    for c in ("nfttsm", "pid"):
        assert rows[f"/timing/controller_us/controller_us/{c}"] == steps
    if sc.plant.kind == "cw_chaser":
        assert rows["/world/nfttsm/thrust"] == len(ros[0].scene_t)
        assert "/world/target" in static and "/world/nfttsm/path" in static
    else:
        assert any(p.startswith("/world/reference/bodies/") for p in rows)  # the ghost
    rerun = shutil.which("rerun")
    out = subprocess.run([rerun, "rrd", "verify", str(path)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


def test_gp_band_is_recorded(tmp_path, arm):
    import dataclasses

    from gpnft.gp.exact import train_gp
    from gpnft.sim.collect import collect

    sc = dataclasses.replace(arm, simulation=dataclasses.replace(arm.simulation, duration=1.0))
    ds = collect(sc, samples=60, strategy="rollout", seed=0, rounds=1, log=lambda *_: None)
    gp = train_gp(ds.X, ds.Y, ds.meta, holdout=0.0, log=lambda *_: None)
    ro = simulate(sc, NFTTSM(sc.controllers.nfttsm, estimator=gp, name="gp-nfttsm"))
    path = write_recording(tmp_path / "run.rrd", [ro], Plant(sc).model, "", gp.info())
    rows, static, _, views, _ = read(path)
    for ax in sc.axes:
        for part in ("mean", "upper", "lower", "truth"):
            assert rows[f"/gp/{part}/{ax}/gp-nfttsm"] == ro.steps
    assert "/docs/gp" in static
    assert len(views) == 7 * sc.n + 1 + 4 + 1  # the GP tab joins the six per-axis tabs; + the controller time
    # the band's coverage of the true d is checked in test_gp_end_to_end.py


def test_gp_band_values_are_the_mean_plus_and_minus_two_standard_deviations(tmp_path, arm):
    """The recorded /gp/upper and /gp/lower series are mu +- 2 sqrt(var) row by row (a negative
    variance, which round-off can give, counts as 0), next to /gp/mean = mu and /gp/truth = d, read
    back with Rerun's reader. mu and var are made up here (a run's with other values), so every value
    is known: var = (0.1 + t)^2 on j1, (0.2 + 3 t)^2 on j2, -1e-9 at one row."""
    import dataclasses

    plant = Plant(arm)
    ro = simulate(arm, NFTTSM(arm.controllers.nfttsm), plant=plant, duration=0.2)
    t = ro.t
    mu = np.stack([np.sin(10 * t), 2 * np.cos(7 * t)], axis=1)
    sd = np.stack([0.1 + t, 0.2 + 3 * t], axis=1)
    var = sd**2
    var[37] = -1e-9
    sd[37] = 0.0
    ro = dataclasses.replace(ro, mu=mu, var=var, controller="gp-made-up")
    series = _scalars(write_recording(tmp_path / "band.rrd", [ro], plant.model))
    for j, ax in enumerate(arm.axes):
        want = {"mean": mu[:, j], "upper": mu[:, j] + 2 * sd[:, j], "lower": mu[:, j] - 2 * sd[:, j], "truth": ro.d_true[:, j]}
        for part, values in want.items():
            times, got = series[f"/gp/{part}/{ax}/gp-made-up"]  # in time order (ns)
            np.testing.assert_allclose(times * 1e-9, t, rtol=0, atol=1e-9, err_msg=part)
            np.testing.assert_allclose(got, values, rtol=1e-14, atol=1e-15, err_msg=f"{part} {ax}")


def test_record_hz_subsamples_the_time_series(tmp_path, arm):
    import dataclasses

    sc = dataclasses.replace(arm, simulation=dataclasses.replace(arm.simulation, record_hz=100.0))
    plant = Plant(sc)
    ro = simulate(sc, PID(sc.controllers.pid), plant=plant, duration=0.5)
    rows, *_ = read(write_recording(tmp_path / "r.rrd", [ro], plant.model))
    assert ro.steps == 500 and rows["/error/position/j1/pid"] == 50  # every 10th step of 1 kHz


# ----------------------------------------------------------------------------- live streaming


def test_chunks_cover_the_run_and_equal_the_rollout(arm):
    from gpnft.recording import LIVE_CHUNK_S

    chunks = []
    ro = simulate(arm, NFTTSM(arm.controllers.nfttsm), duration=1.6, on_chunk=lambda part, k0: chunks.append((k0, part)))
    starts = [k0 for k0, _ in chunks]
    assert starts[0] == 0 and starts == [0, *np.cumsum([p.steps for _, p in chunks])[:-1]]
    assert sum(p.steps for _, p in chunks) == ro.steps == 1600 and len(chunks) >= 6
    sizes = [p.steps for _, p in chunks[:-1]]
    assert all(LIVE_CHUNK_S / arm.simulation.dt <= s < LIVE_CHUNK_S / arm.simulation.dt + 50 for s in sizes)
    for name in ("t", "q", "u", "s", "d_true", "scene_t", "scene_xpos", "scene_xquat"):
        np.testing.assert_array_equal(np.concatenate([getattr(p, name) for _, p in chunks]), getattr(ro, name), err_msg=name)


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def rerun_server(tmp_path):
    """A Rerun gRPC server (the `rerun` CLI, no viewer) saving what it receives to received.rrd."""
    import os
    import signal
    import socket
    import time

    port, received = _free_port(), tmp_path / "received.rrd"
    proc = subprocess.Popen(
        [shutil.which("rerun"), "--port", str(port), "--save", str(received)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group: the wrapper and the binary stop together
    )
    try:
        for _ in range(300):
            try:
                socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
                break
            except OSError:
                time.sleep(0.1)
        else:
            pytest.fail("the rerun server did not start")
        yield port, received, proc
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=20)


def _scalars(path):
    """{entity: (times, values)} of every scalar series, in time order."""
    parts = defaultdict(list)
    for ch in RrdReader(path).stream().collect().stream():
        b = ch.to_record_batch()
        if not ch.is_static and "Scalars:scalars" in b.schema.names:
            t = b.column("time").cast("int64").to_numpy()
            v = np.array([x[0] for x in b.column("Scalars:scalars").to_pylist()])
            parts[ch.entity_path].append((t, v))
    out = {}
    for entity, chunks in parts.items():
        t = np.concatenate([c[0] for c in chunks])
        v = np.concatenate([c[1] for c in chunks])
        order = np.argsort(t, kind="stable")
        out[entity] = (t[order], v[order])
    return out


def _entities(path):
    """Rows per entity, static entities, and the blueprint's view names (their ids are random)."""
    rows, static, _, _, reader = read(path)
    names = []
    for entry in reader.blueprints():
        for ch in reader.stream(store=entry).collect().stream():
            b = ch.to_record_batch()
            if ch.entity_path.startswith("/view/") and "ViewBlueprint:display_name" in b.schema.names:
                names += [v[0] for v in b.column("ViewBlueprint:display_name").to_pylist() if v]
    return dict(rows), static, sorted(names)


def test_live_compare_streams_and_writes_the_same_recording(tmp_path, arm_path, rerun_server):
    import os
    import signal
    import warnings

    from typer.testing import CliRunner

    from gpnft.cli import app

    port, received, proc = rerun_server
    args = ["compare", str(arm_path), "--duration", "0.45", "--controllers", "nfttsm,pid,eso-ntsm", "-q"]
    args += ["--set", "simulation.record_hz=300"]  # every 3rd step: chunk edges fall between recorded rows
    cli = CliRunner()
    live = cli.invoke(app, [*args, "-o", str(tmp_path / "live"), "--connect", str(port)])
    assert live.exit_code == 0, live.output
    file_only = cli.invoke(app, [*args, "-o", str(tmp_path / "file")])
    assert file_only.exit_code == 0, file_only.output
    live_rrd, file_rrd = tmp_path / "live" / "compare.rrd", tmp_path / "file" / "compare.rrd"
    out = subprocess.run([shutil.which("rerun"), "rrd", "verify", str(live_rrd)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert not list((tmp_path / "live").glob("*.part"))
    rows_live, static_live, views_live = _entities(live_rrd)
    rows_file, static_file, views_file = _entities(file_rrd)
    assert rows_live == rows_file and static_live == static_file and views_live == views_file
    values_live, values_file = _scalars(live_rrd), _scalars(file_rrd)
    # + 3: each controller's per-step controller time
    assert values_live.keys() == values_file.keys() and len(values_live) == 6 * 2 * 3 + 2 * 2 + 2 + 3 * 2 + 3
    for entity, (t, v) in values_live.items():
        np.testing.assert_array_equal(t, values_file[entity][0], err_msg=entity)
        if not entity.startswith("/timing/"):  # measured times differ from run to run
            np.testing.assert_array_equal(v, values_file[entity][1], err_msg=entity)
    assert len(views_live) == 6 * 2 + 1 + 5 + 1 and "Position error j2" in views_live  # + the controller time
    assert rows_live["/error/position/j1/pid"] == 150  # 450 steps, every 3rd
    assert rows_live["/observer/d_hat/j2/eso-ntsm"] == 150
    # what reached the server: the same entities and rows
    os.killpg(proc.pid, signal.SIGTERM)
    proc.wait(timeout=20)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the server's file has no footer
        reader = RrdReader(received)
        rows_srv = defaultdict(int)
        for ch in reader.stream().collect().stream():
            if not ch.is_static:
                rows_srv[ch.entity_path] += ch.num_rows
    assert dict(rows_srv) == rows_live


def test_live_run_without_a_viewer_is_one_line(tmp_path, arm_path):
    from typer.testing import CliRunner

    from gpnft.cli import app

    port = _free_port()
    res = CliRunner().invoke(
        app, ["run", str(arm_path), "--duration", "0.1", "-q", "-o", str(tmp_path / "o"), "--connect", str(port)]
    )
    assert res.exit_code == 2
    url = f"rerun+http://127.0.0.1:{port}/proxy"
    assert res.output.strip() == f"error: --connect: no Rerun viewer listens at {url} (start one with `rerun`, or use --spawn)"
    assert not (tmp_path / "o").exists()
    res = CliRunner().invoke(app, ["run", str(arm_path), "-o", str(tmp_path / "o"), "--connect", "http://x"])
    assert res.output.strip() == "error: --connect: 'http://x' is not a Rerun gRPC URL (e.g. rerun+http://127.0.0.1:9876/proxy)"


def test_declined_chunks_are_offered_again(arm):
    taken, calls = [], []

    def every_third(part, k0):  # takes one offer in three, and the last one
        calls.append((k0, part.steps))
        if len(calls) % 3 and k0 + part.steps < 1600:
            return False
        taken.append((k0, part))
        return True

    ro = simulate(arm, NFTTSM(arm.controllers.nfttsm), duration=1.6, on_chunk=every_third)
    assert len(calls) > len(taken) >= 2
    assert [k0 for k0, _ in taken] == [0, *np.cumsum([p.steps for _, p in taken])[:-1]]
    starts = {k for k, _ in taken}
    assert all(k0 in starts for k0, _ in calls)  # a declined offer is offered again from the same row
    sizes = [n for k0, n in calls if k0 == taken[1][0]]
    assert sizes == sorted(sizes) and len(set(sizes)) == len(sizes)  # ... with more rows each time
    np.testing.assert_array_equal(np.concatenate([p.d_true for _, p in taken]), ro.d_true)
    np.testing.assert_array_equal(np.concatenate([p.scene_xpos for _, p in taken]), ro.scene_xpos)
