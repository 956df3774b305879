"""Rerun recordings of one or several rollouts: time series, a 3D scene, a blueprint, docs.

Entity tree (the same for every scenario; ``<c>`` is the controller name, ``<axis>`` the
joint or axis name, e.g. ``j1`` or ``x``)::

    /plant/q/<axis>/<c>            measured position (rad or m)
    /plant/qd/<axis>/<c>           measured velocity
    /reference/q/<axis>            q_d(t)
    /reference/qd/<axis>           q_d'(t)
    /error/position/<axis>/<c>     δ1 = q - q_d
    /error/velocity/<axis>/<c>     δ2 = q' - q_d'
    /control/u/<axis>/<c>          applied generalised force (N m or N)
    /disturbance/u_d/<axis>        u_d(t)
    /sliding/s/<axis>/<c>          sliding variable (sliding-mode controllers)
    /disturbance/d/<axis>/<c>      true lumped disturbance d = q'' - H0^-1 u (every controller)
    /observer/d_hat/<axis>/<c>     a non-GP estimate of d (ESO-NTSM's z3, the oracle)
    /gp/truth/<axis>/<c>           true d, beside the GP of the same run
    /gp/mean/<axis>/<c>            GP mean μ
    /gp/upper|lower/<axis>/<c>     μ ± 2σ
    /<entity>/<label>/<c>          extra series of a run: ``Rollout.extras["series"]``, a dict
                                   {entity: (labels, values (steps, len(labels)))}
    /world/<c>/bodies/<body>/<geom>   MuJoCo geoms (primitives and meshes), animated by the body poses
    /world/reference/bodies/...    the desired configuration as a translucent ghost (unless the plant kind's
                                   scene draws none)
    /world/...                     a plant kind's own entities (``PlantKind.scene``; the rendezvous':
                                   /world/<c>/path, /world/<c>/thrust, /world/target)
    /docs/scenario, /docs/controllers/<c>, /docs/gp, /docs/metrics   static text

Geoms of MuJoCo's visible groups 0-2 are drawn (3 and above hold collision and helper geoms,
hidden by MuJoCo's own viewer too): capsules, boxes, spheres, ellipsoids, cylinders, finite
planes, and meshes from the compiled arrays (``mesh_vert``/``mesh_face``, area-weighted vertex
normals). Which series a controller has (sliding variable, GP band, another estimate of d) is
decided from its first ``DECIDE_S`` seconds, so a recording made after the run and one streamed
while it runs have the same entities.

Two writers share the code: :func:`write_recording` sends whole columns after the runs;
:class:`LiveRecording` sends the same columns in chunks while simulating, to a Rerun viewer
(gRPC) and to the ``.rrd`` file at once. Everything time-varying is on the ``time`` timeline
(seconds). Files are written to a temporary name and renamed when complete.
"""

from .layout import blueprint, grid_columns
from .live import LiveRecording, LiveTarget, expects_gp
from .scene import geom_rgba, mesh_arrays, scene_eye
from .style import DEFAULT_URL, LIVE_CHUNK_S, TIMELINE, controller_colour
from .writer import extra_entities, write_recording

__all__ = [
    "blueprint", "grid_columns", "LiveRecording", "LiveTarget", "expects_gp", "geom_rgba", "mesh_arrays", "scene_eye",
    "DEFAULT_URL", "LIVE_CHUNK_S", "TIMELINE", "controller_colour", "extra_entities", "write_recording",
]  # fmt: skip
