"""`gpnft` commands: what a scenario is (its plant, its fixed-time bound), the shipped scenarios, the JSON Schema."""

from __future__ import annotations

from pathlib import Path

import typer

from ..errors import GpnftError
from .core import CONFIG_HELP, _fail, _load, app


@app.command()
def describe(
    config: Path = typer.Argument(..., help=CONFIG_HELP),
    set_: list[str] = typer.Option([], "--set", help="Override any field: section.field=value"),
) -> None:
    """Print the truth beside the nominal model (per body mass, COM, inertia; per joint damping, friction,
    limits) and the controllers with the parameter sections they read."""
    from ..controllers.registry import describe_controllers
    from ..plants.describe import describe as describe_scenario

    try:
        sc = _load(config, set_)
        typer.echo(describe_scenario(sc) + "\n\n" + describe_controllers(sc))
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def bound(
    config: Path = typer.Argument(..., help="Scenario YAML"),
    set_: list[str] = typer.Option([], "--set", help="Override any field, e.g. controllers.nfttsm.theta=0.6"),
    target: float | None = typer.Option(None, "--target", help="Also list the (θ, ψ) that give this T_max (s)"),
) -> None:
    """The fixed-time bound T1, T2, T_max of law (25) (docs/theory.md#bound, eq. (26)) for the config's parameters."""
    from ..sim.bound import equal_theta_psi, fixed_time_bound, psi_for

    try:
        sc = _load(config, set_)
        c = sc.controllers.nfttsm
        b = fixed_time_bound(c, sc.n)
        typer.echo(f"{sc.name}: n = {sc.n}, θ = {b['theta']:g}, ψ = {b['psi']:g} (controllers.nfttsm.theta/psi)")
        typer.echo(f"tau1 = {b['tau1']:.6g}, tau2 = {b['tau2']:.6g}")
        typer.echo(f"T1 = {b['T1']:.6g} s (reaching), T2 = {b['T2']:.6g} s (sliding), T_max = {b['T_max']:.6g} s")
        typer.echo("assumes a bounded compensation residual |d - mu| (Lemma 1) and no actuator saturation")
        if target is not None:
            eq = equal_theta_psi(c, sc.n, target)
            typer.echo(f"T_max = {target:g} s: θ = ψ = {eq:.6g}" if eq else f"T_max = {target:g} s: no θ = ψ in (0, 1)")
            for th in (0.5, 0.6, 0.7, 0.8, 0.9):
                ps = psi_for(c, sc.n, target, th)
                typer.echo(f"  θ = {th:g}: ψ = {ps:.6g}" if ps else f"  θ = {th:g}: no ψ in (0, 1)")
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def scenarios() -> None:
    """List the shipped scenarios (usable by name wherever a CONFIG is asked) with their descriptions."""
    from ..config.loading import describe_shipped
    from ..config.scenarios import scenarios_dir

    try:
        rows = describe_shipped()
        width = max((len(n) for n, _ in rows), default=0)
        for name, text in rows:
            typer.echo(f"{name:<{width}}  {text}")
        typer.echo(f"({len(rows)} scenarios in {scenarios_dir()}; `gpnft init NAME` copies one here to edit)")
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def init(
    name: str = typer.Argument(..., help="A shipped scenario (gpnft scenarios)"),
    folder: Path = typer.Argument(Path("."), help="Folder to write NAME.yaml into"),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite an existing NAME.yaml"),
) -> None:
    """Write an editable copy of a shipped scenario, with its comments, as FOLDER/NAME.yaml."""
    from ..plants.scenario import init_scenario

    try:
        path = init_scenario(name, folder, force)
        typer.echo(f"wrote {path}; edit it, then: gpnft run {path}")
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def schema(
    out: Path | None = typer.Option(None, "--out", "-o", help="Write the schema to this file (default: standard output)"),
) -> None:
    """JSON Schema of scenario files, for YAML-aware editors (see docs/packaging.md)."""
    import json

    from ..config.schema import scenario_schema
    from ..controllers.registry import annotate_schema
    from ..files import check_output_file, write_text
    from ..gp import methods

    text = json.dumps(methods.annotate_schema(annotate_schema(scenario_schema())), indent=2) + "\n"
    if out is None:
        typer.echo(text, nl=False)
        return
    try:
        if not out.name:
            _fail(f"--out: expected a file name, got '{out}'")
        write_text(check_output_file(out), text)
    except GpnftError as exc:
        _fail(str(exc))
    except OSError as exc:
        _fail(f"{out}: cannot write: {exc.strerror}")
    typer.echo(f"wrote {out}")
