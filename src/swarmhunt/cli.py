"""The ``swarmhunt`` command line: run, scenarios, params, check."""

from __future__ import annotations

import datetime as _dt
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Swarm robots hunting a moving prey with the SVF model (see README).")
console = Console()
err_console = Console(stderr=True)


def _load(scenario: str):
    from .scenario import ScenarioError, load_scenario

    try:
        return load_scenario(scenario)
    except ScenarioError as e:
        err_console.print(f"[bold red]error:[/] {e}", markup=True, highlight=False)
        raise typer.Exit(2)


def _new_run_dir(name: str, seed: int) -> Path:
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    base = Path("runs") / f"{name}-seed{seed}-{stamp}"
    out, n = base, 1
    while out.exists():
        n += 1
        out = Path(f"{base}-{n}")
    return out


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, dict):
        return ", ".join(f"{k} {x}" for k, x in v.items())
    return str(v)


def _failed_conditions(scenario):
    from .stability import conditions

    rows = conditions(scenario.model_params, scenario.control_period, len(scenario.robots))
    return [r for r in rows if r.holds is False]


@app.command()
def run(
    scenario: str = typer.Argument(..., help="built-in name (see `swarmhunt scenarios`) or TOML path"),
    seed: Optional[int] = typer.Option(None, min=0, help="seed (default: the scenario's)"),
    periods: Optional[int] = typer.Option(None, min=1, help="period limit (default: the scenario's max_periods)"),
    out: Optional[Path] = typer.Option(None, help="output folder (default: a new folder under runs/)"),
    keep_going: bool = typer.Option(False, "--keep-going", help="run all periods even after capture"),
    plots: bool = typer.Option(True, "--plots/--no-plots", help="write trajectory.png"),
):
    """Run one episode: progress bar, summary table, run.npz, metrics.json, scenario.toml, trajectory.png."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    from .run import simulate
    from .scenario import ScenarioError

    sc = _load(scenario)
    try:
        sc = sc.with_changes(**({"seed": seed} if seed is not None else {}),
                             **({"max_periods": periods} if periods is not None else {}))
    except ScenarioError as e:
        err_console.print(f"[bold red]error:[/] {e}", highlight=False)
        raise typer.Exit(2)
    for row in _failed_conditions(sc):
        console.print(f"[yellow]warning:[/] {row.name}: {row.meaning}", highlight=False)
    with Progress("[progress.description]{task.description}", BarColumn(), MofNCompleteColumn(),
                  "periods", TimeElapsedColumn(), console=console, transient=True) as bar:
        task = bar.add_task(f"{sc.name} seed {sc.seed}", total=sc.max_periods)
        result = simulate(sc, stop_on_capture=not keep_going,
                          progress=lambda k, total: bar.update(task, completed=k))
    out_dir = out if out is not None else _new_run_dir(sc.name, sc.seed)
    result.save(out_dir, plots=plots)
    m = result.metrics
    table = Table(title=f"{sc.name} — seed {sc.seed}, Γ = {sc.control_period}", show_header=False)
    for key in ("captured", "capture_period", "periods", "radius_error_max", "ring_gap_deg_min",
                "ring_gap_deg_max", "min_robot_distance", "following_barriers_entries",
                "prey_mode_periods"):
        table.add_row(key, _fmt(m[key]))
    table.add_row("output", str(out_dir))
    console.print(table)


@app.command()
def scenarios():
    """List the built-in scenarios with their descriptions."""
    from .scenario import builtin_names, load_scenario

    table = Table("name", "robots", "Γ", "description")
    for name in builtin_names():
        sc = load_scenario(name)
        table.add_row(name, str(len(sc.robots)), f"{sc.control_period:g}", sc.description)
    console.print(table)


@app.command()
def params():
    """List every model parameter: name, paper symbol, table, unit, default, valid range."""
    from .params import Params

    table = Table(title="Model parameters (use the names as keys of a scenario's \\[params])")
    table.add_column("name", no_wrap=True)
    for col in ("symbol", "unit", "default", "range", "source and meaning"):
        table.add_column(col)
    for r in Params.describe():
        table.add_row(r["name"], r["symbol"], r["unit"], _fmt(r["default"]), r["range"],
                      f"{r['table']}: {r['doc']}")
    console.print(table)


@app.command()
def check(
    scenario: str = typer.Argument(..., help="built-in name or TOML path"),
    strict: bool = typer.Option(False, "--strict", help="exit 1 when a sufficient condition fails"),
):
    """The paper's stability conditions (Sec 4) for a scenario, one row each."""
    from .stability import conditions

    sc = _load(scenario)
    rows = conditions(sc.model_params, sc.control_period, len(sc.robots))
    table = Table("condition", "bound", "value", "holds", "what it means here",
                  title=f"{sc.name}: Γ = {sc.control_period}, m = {len(sc.robots)}")
    for r in rows:
        mark = {True: "[green]yes[/]", False: "[red]no[/]", None: "n/a"}[r.holds]
        table.add_row(r.name, r.bound, r.value, mark, r.meaning)
    console.print(table)
    if strict and any(r.holds is False for r in rows):
        raise typer.Exit(1)


if __name__ == "__main__":  # pragma: no cover
    app()
