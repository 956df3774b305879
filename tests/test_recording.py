"""Recordings opened with Rerun's own reader and CLI: entities, blueprint, row counts, docs."""

import shutil
import subprocess
from collections import defaultdict

import numpy as np
import pytest
from rerun.chunk import RrdReader

from gpnft.controllers import NFTTSM, PID
from gpnft.metrics import compute_metrics, markdown_table
from gpnft.plant import Plant
from gpnft.recording import write_recording
from gpnft.simulate import simulate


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
    # the blueprint: one view per axis for 6 per-axis tabs, the 3D scene, and the documents
    assert len(reader.blueprints()) == 1
    assert len(views) == 6 * sc.n + 1 + 4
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

    from gpnft.gp.dataset import collect
    from gpnft.gp.model import train_gp

    sc = dataclasses.replace(arm, simulation=dataclasses.replace(arm.simulation, duration=1.0))
    ds = collect(sc, samples=60, strategy="rollout", seed=0, rounds=1, log=lambda *_: None)
    gp = train_gp(ds.X, ds.Y, ds.meta, holdout=0.0, log=lambda *_: None)
    ro = simulate(sc, NFTTSM(sc.controllers.nfttsm, compensator=gp, name="gp-nfttsm"))
    path = write_recording(tmp_path / "run.rrd", [ro], Plant(sc).model, "", gp.info())
    rows, static, _, views, _ = read(path)
    for ax in sc.axes:
        for part in ("mean", "upper", "lower", "truth"):
            assert rows[f"/gp/{part}/{ax}/gp-nfttsm"] == ro.steps
    assert "/docs/gp" in static
    assert len(views) == 7 * sc.n + 1 + 4  # the GP tab joins the six per-axis tabs
    assert np.all(ro.mu[:, 0] + 2 * np.sqrt(ro.var[:, 0]) >= ro.mu[:, 0])


def test_record_hz_subsamples_the_time_series(tmp_path, arm):
    import dataclasses

    sc = dataclasses.replace(arm, simulation=dataclasses.replace(arm.simulation, record_hz=100.0))
    plant = Plant(sc)
    ro = simulate(sc, PID(sc.controllers.pid), plant=plant, duration=0.5)
    rows, *_ = read(write_recording(tmp_path / "r.rrd", [ro], plant.model))
    assert ro.steps == 500 and rows["/error/position/j1/pid"] == 50  # every 10th step of 1 kHz
