"""The blueprint: one tab per kind of the paper's figures, the 3D scene, the documents."""

from __future__ import annotations

import math

import rerun.blueprint as rrb

from .scene import kind_camera
from .style import _GP_ROOTS


def grid_columns(n: int) -> int | None:
    """Columns of a per-axis grid of n plots: Rerun's own layout up to 3, then at most 4 rows."""
    return None if n <= 3 else max(2, math.ceil(n / 4))


def blueprint(
    axes: list[str],
    controllers: list[str],
    kind: str,
    with_gp: bool,
    eye: dict | None = None,
    extra_entities: list[str] = (),
    active_tab: str | None = None,
) -> rrb.Blueprint:
    """Views reproducing the paper's figures, one tab each, one plot per axis in a grid.

    ``eye`` overrides the default camera of the 3D scene; ``extra_entities`` (from
    ``Rollout.extras["series"]``) get one plot each in an "Extra series" tab. ``active_tab``
    names the tab shown first (default the first).
    """
    cols = grid_columns(len(axes))

    def per_axis(prefixes: list[str], tab: str, view: str | None = None, extra: str | None = None) -> rrb.Grid:
        views = []
        for a in axes:
            contents = [f"{p}/{a}/**" for p in prefixes]
            if extra:
                contents.append(f"{extra}/{a}")
            views.append(rrb.TimeSeriesView(name=f"{view or tab} {a}", origin="/", contents=contents))
        return rrb.Grid(*views, name=tab, grid_columns=cols)

    tabs = [
        per_axis(["/error/position"], "Position error"),
        per_axis(["/error/velocity"], "Velocity error"),
        per_axis(["/plant/q"], "Tracking", extra="/reference/q"),
        per_axis(["/control/u"], "Control input"),
        per_axis(["/sliding/s"], "Sliding variable"),
    ]
    if with_gp:
        tabs.append(per_axis(list(_GP_ROOTS), "GP vs true d", "GP prediction"))
    tabs.append(per_axis(["/disturbance/d", "/observer/d_hat"], "Lumped disturbance d", "Lumped disturbance"))
    if extra_entities:
        tabs.append(
            rrb.Grid(
                *(rrb.TimeSeriesView(name=p.strip("/"), origin="/", contents=[f"{p}/**"]) for p in extra_entities),
                name="Extra series",
            )
        )
    eye = eye or kind_camera(kind)
    tabs.append(rrb.Spatial3DView(name="3D scene", origin="/world", eye_controls=rrb.EyeControls3D(**eye) if eye else None))
    docs = [
        rrb.TextDocumentView(name="Metrics", origin="/docs/metrics"),
        rrb.TextDocumentView(name="Scenario", origin="/docs/scenario"),
    ]
    docs += [rrb.TextDocumentView(name=f"{c} parameters", origin=f"/docs/controllers/{c}") for c in controllers]
    if with_gp:
        docs.append(rrb.TextDocumentView(name="GP model", origin="/docs/gp"))
    tabs.append(rrb.Tabs(*docs, name="Docs"))
    names = [t.name for t in tabs]
    if active_tab is not None and active_tab not in names:
        raise ValueError(f"no tab '{active_tab}' (tabs: {', '.join(names)})")
    active = None if active_tab is None else names.index(active_tab)  # Rerun matches containers by index
    return rrb.Blueprint(rrb.Tabs(*tabs, active_tab=active), collapse_panels=False)
