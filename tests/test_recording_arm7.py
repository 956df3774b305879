"""Recordings at n = 7 with a mesh geom: the mesh arrays, the scene against MuJoCo's kinematics,
the blueprint grid, extra series."""

import shutil
import subprocess
from pathlib import Path

import mujoco
import numpy as np
import pytest
from rerun.chunk import RrdReader
from test_recording import read

from gpnft.controllers import NFTTSM, PID
from gpnft.plants.base import Plant
from gpnft.plants.scenario import load_scenario
from gpnft.recording import grid_columns, mesh_arrays, write_recording
from gpnft.sim.loop import simulate

ARM7 = Path(__file__).parent / "assets" / "chain7_mesh.xml"
AXES = [f"j{i}" for i in range(1, 8)]


def chain7_scenario(duration: float = 0.4):
    """The shipped arm7 scenario on the test chain (a mesh, a material, a plane, an ellipsoid, a group-3 geom)."""
    return load_scenario("arm7", [f"plant.model={ARM7}", f"simulation.duration={duration}"])


@pytest.fixture
def arm7_runs():
    sc = chain7_scenario()
    plant = Plant(sc)
    ros = [simulate(sc, c, plant=plant) for c in (NFTTSM(sc.controllers.nfttsm), PID(sc.controllers.pid))]
    assert all(r.ok for r in ros), [r.status for r in ros]
    return sc, plant, ros


def _static_components(path, entity):
    out = {}
    for ch in RrdReader(path).stream().collect().stream():
        if ch.is_static and ch.entity_path == entity:
            b = ch.to_record_batch()
            for name in b.schema.names:
                out[name] = b.column(name).to_pylist()[0]
    return out


def _transforms(path, entity):
    """(time, translation, quaternion xyzw) of an animated body, in time order."""
    t, pos, quat = [], [], []
    for ch in RrdReader(path).stream().collect().stream():
        if not ch.is_static and ch.entity_path == entity:
            b = ch.to_record_batch()
            t += [x.total_seconds() if hasattr(x, "total_seconds") else x * 1e-9 for x in b.column("time").to_pylist()]
            pos += [row[0] for row in b.column("Transform3D:translation").to_pylist()]
            quat += [row[0] for row in b.column("Transform3D:quaternion").to_pylist()]
    order = np.argsort(t)
    return np.asarray(t)[order], np.asarray(pos)[order], np.asarray(quat)[order]


def test_mesh_arrays_are_a_closed_outward_surface():
    m = mujoco.MjModel.from_xml_path(str(ARM7))
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "gripper_geom")
    mesh = int(m.geom_dataid[g])
    verts, faces, normals = mesh_arrays(m, mesh)
    assert verts.shape == (m.mesh_vertnum[mesh], 3) and faces.shape == (m.mesh_facenum[mesh], 3)
    np.testing.assert_array_equal(verts, m.mesh_vert[m.mesh_vertadr[mesh] : m.mesh_vertadr[mesh] + len(verts)])
    assert faces.min() == 0 and faces.max() == len(verts) - 1
    tri = verts[faces]
    area_vectors = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    np.testing.assert_allclose(area_vectors.sum(axis=0), 0.0, atol=1e-12)  # a closed surface
    # divergence theorem: the volume from the faces equals MuJoCo's (mesh geom of uniform density)
    volume = np.einsum("ij,ij->", tri[:, 0], area_vectors) / 6.0
    assert volume > 0  # faces wound outwards
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)
    centroid = verts.mean(axis=0)
    assert np.all(np.einsum("ij,ij->i", normals, verts - centroid) > 0)  # convex hull: normals point out


def test_arm7_recording_draws_the_mesh_and_follows_mujoco(tmp_path, arm7_runs):
    sc, plant, ros = arm7_runs
    path = write_recording(tmp_path / "arm7.rrd", ros, plant.model, "")
    rows, static, _, views, _ = read(path)
    m = plant.model
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "gripper_geom")
    verts, faces, normals = mesh_arrays(m, int(m.geom_dataid[g]))
    for root in ("/world/nfttsm", "/world/pid", "/world/reference"):
        comp = _static_components(path, f"{root}/bodies/link7/gripper_geom")
        np.testing.assert_allclose(np.asarray(comp["Mesh3D:vertex_positions"]), verts, atol=1e-6)
        np.testing.assert_array_equal(np.asarray(comp["Mesh3D:triangle_indices"]), faces)
        np.testing.assert_allclose(np.asarray(comp["Mesh3D:vertex_normals"]), normals, atol=1e-6)
        np.testing.assert_allclose(comp["Transform3D:translation"][0], m.geom_pos[g], atol=1e-6)
    # its colour is the material's (the geom sets no rgba), packed as 0xRRGGBBAA
    steel = [int(round(255 * c)) for c in m.mat_rgba[m.geom_matid[g]]]
    albedo = _static_components(path, "/world/nfttsm/bodies/link7/gripper_geom")["Mesh3D:albedo_factor"]
    assert albedo[0] == (steel[0] << 24) | (steel[1] << 16) | (steel[2] << 8) | steel[3]
    assert "/world/nfttsm/bodies/world/floor" in static  # a finite plane
    assert not any(p.endswith("/collision_hull") for p in static)  # group 3: hidden, as in MuJoCo's viewer
    # the animated link poses are MuJoCo's forward kinematics of the recorded q
    ro = ros[0]
    t, pos, quat = _transforms(path, "/world/nfttsm/bodies/link7")
    np.testing.assert_allclose(t, ro.scene_t, atol=1e-9)
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "link7")
    data = mujoco.MjData(m)
    for i in (0, len(t) // 2, len(t) - 1):
        data.qpos[:] = ro.q[int(round(t[i] / ro.dt))]
        mujoco.mj_kinematics(m, data)
        np.testing.assert_allclose(pos[i], data.xpos[b], atol=1e-6)
        np.testing.assert_allclose(quat[i], data.xquat[b][[1, 2, 3, 0]], atol=1e-6)
    for c in ("nfttsm", "pid"):
        for a in AXES:
            assert rows[f"/error/position/{a}/{c}"] == ro.steps
    assert len(views) == 6 * 7 + 1 + 4 + 1  # + the "Extra series" plot of the controller time
    out = subprocess.run([shutil.which("rerun"), "rrd", "verify", str(path)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


def _grid_columns(path):
    cols = []
    reader = RrdReader(path)
    for entry in reader.blueprints():
        for ch in reader.stream(store=entry).collect().stream():
            b = ch.to_record_batch()
            if "ContainerBlueprint:grid_columns" in b.schema.names:
                cols += [v[0] for v in b.column("ContainerBlueprint:grid_columns").to_pylist() if v]
    return cols


def test_blueprint_grid_fits_any_number_of_axes(tmp_path, arm7_runs, arm):
    assert [grid_columns(n) for n in (1, 2, 3, 4, 7, 8, 9, 16)] == [None, None, None, 2, 2, 2, 3, 4]
    for n in range(1, 40):
        c = grid_columns(n) or n
        assert c * 4 >= n or n <= 3  # never more than 4 rows of plots
    sc, plant, ros = arm7_runs
    cols = _grid_columns(write_recording(tmp_path / "arm7.rrd", ros, plant.model))
    assert cols == [2] * 6  # the six per-axis tabs, 4 rows x 2 columns for 7 joints
    ro2 = simulate(arm, PID(arm.controllers.pid), duration=0.05)
    assert _grid_columns(write_recording(tmp_path / "arm2.rrd", [ro2], Plant(arm).model)) == []


def test_extra_series_are_logged_per_label(tmp_path, arm7_runs):
    sc, plant, ros = arm7_runs
    rng = np.random.default_rng(0)
    values = rng.normal(size=(ros[0].steps, 2))
    ros[0].extras["series"] = {"/gp_online": (["size", "update_us"], values)}
    ros[1].extras["series"] = {"sensor/q_measured": (AXES, ros[1].q + 1e-3)}
    path = write_recording(tmp_path / "x.rrd", ros, plant.model)
    rows, static, batches, views, _ = read(path)
    assert rows["/gp_online/size/nfttsm"] == rows["/gp_online/update_us/nfttsm"] == ros[0].steps
    assert all(rows[f"/sensor/q_measured/{a}/pid"] == ros[1].steps for a in AXES)
    got = []
    for ch in RrdReader(path).stream().collect().stream():
        if ch.entity_path == "/gp_online/update_us/nfttsm" and not ch.is_static:
            got += [row[0] for row in ch.to_record_batch().column("Scalars:scalars").to_pylist()]
    np.testing.assert_allclose(got, values[:, 1])
    assert len(views) == 6 * 7 + 1 + 4 + 2  # an "Extra series" tab, one plot per entity
    ros[0].extras["series"] = {"/bad": (["a", "b"], np.zeros((ros[0].steps - 1, 2)))}
    with pytest.raises(ValueError, match=r"extras series '/bad' of nfttsm: values must be \(steps, len\(labels\)\)"):
        write_recording(tmp_path / "bad.rrd", ros, plant.model)
    assert not (tmp_path / "bad.rrd").exists() and not (tmp_path / "bad.rrd.part").exists()


def test_active_tab_is_checked():
    from gpnft.recording import blueprint

    with pytest.raises(ValueError, match=r"^no tab 'Tracks' \(tabs: Position error, Velocity error, Tracking, "):
        blueprint(["j1"], ["pid"], "mjcf", False, active_tab="Tracks")
    assert blueprint(["j1"], ["pid"], "mjcf", False, active_tab="Tracking") is not None
