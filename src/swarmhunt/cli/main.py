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


def _load(scenario: str, strict: bool = False):
    """Load a scenario for a command: errors are one message and exit 2; start warnings
    (``start_warnings``) are printed one line each."""
    import warnings

    from ..world.scenario import ScenarioError, ScenarioWarning, load_scenario

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ScenarioWarning)
        try:
            sc = load_scenario(scenario, strict=strict)
        except ScenarioError as e:
            err_console.print(f"[bold red]error:[/] {e}", markup=True, highlight=False)
            raise typer.Exit(2)
    for w in caught:
        if issubclass(w.category, ScenarioWarning):
            err_console.print(f"[yellow]warning:[/] {w.message}", highlight=False)
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return sc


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
    from ..model.stability import conditions

    rows = conditions(scenario.model_params, scenario.control_period, len(scenario.robots))
    return [r for r in rows if r.holds is False]


def _compile_if_cold(sc) -> None:
    """On a cold kernel cache (a first run, or the sources changed since the last), say so in
    one line and compile under a spinner by running the scenario for one period; the real run
    then starts at once. Cold means: Numba's cache index of ``run_batch_serial`` (the one
    kernel a single run calls) has no entry for this run's compile-time switches (its strategy,
    obstacles or not, faults or not: ``engine.loop.switches``); the index is a small file, no
    kernel is loaded. The estimate is the last cold compile's measured time on this machine
    (15 s before the first)."""
    import time

    from ..engine import loop
    from ..engine.run import make_world, simulate

    try:
        cache_file = loop.run_batch_serial._cache._cache_file
        index = Path(cache_file._index_path)
    except AttributeError:           # caching off (NUMBA_DISABLE_JIT, a numba without it)
        return
    w = make_world(sc, sc.seed)
    kind, *flags = loop.world_switches(w, w.has_faults)
    want = ", ".join([f"Literal[int]({kind})"] + ["none" if v is None else "bool"
                                                   for v in flags]) + ")"
    try:
        if any(str(key[0]).endswith(want) for key in cache_file._load_index()):
            return
    except Exception:                # an unreadable index: Numba recompiles, so say so
        pass
    note = index.parent / "swarmhunt-compile-seconds"
    try:
        guess = float(note.read_text())
    except (OSError, ValueError):
        guess = 15.0
    console.print(f"compiling the simulation kernels, once, about {guess:.0f} s (later runs "
                  "start at once)", highlight=False)
    t0 = time.perf_counter()
    with console.status("compiling the simulation kernels ..."):
        simulate(sc, periods=1)
    try:
        note.write_text(f"{time.perf_counter() - t0:.1f}")
    except OSError:
        pass


def _check_out(out: Path, overwrite: bool) -> None:
    """Refuse an --out that is a file, or a non-empty folder without --overwrite; with it,
    clear the old run's files (only those a run writes) and say what was removed and kept."""
    from ..engine.run import clear_run_files

    if out.exists() and not out.is_dir():
        err_console.print(f"[bold red]error:[/] --out {out}: is an existing file, not a "
                          "folder; choose another path", highlight=False)
        raise typer.Exit(2)
    if out.is_dir() and any(out.iterdir()):
        if not overwrite:
            err_console.print(f"[bold red]error:[/] --out {out}: the folder is not empty; add "
                              "--overwrite to replace the run in it, or choose another folder",
                              highlight=False)
            raise typer.Exit(2)
        removed, kept = clear_run_files(out)
        console.print(f"--overwrite: removed {len(removed)} file(s) of the old run from {out}"
                      + (f"; kept {len(kept)} other(s) that a run does not write: "
                         + ", ".join(p.name for p in kept[:5]) + (" ..." if len(kept) > 5 else "")
                         if kept else ""), highlight=False)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        err_console.print(f"[bold red]error:[/] --out {out}: cannot create the folder "
                          f"({e.strerror or e})", highlight=False)
        raise typer.Exit(2)


def _summary(sc, m, out_dir) -> Table:
    """The run summary: capture, ring quality, and the contacts, in red when any happened."""
    title = f"{sc.name} — seed {sc.seed}, Γ = {sc.control_period}"
    if m.get("strategy", "svf") != "svf":
        title += f", strategy {m['strategy']}"
    table = Table(title=title, show_header=False)
    contacts = m["robot_collisions"] + m["obstacle_collisions"] + m["prey_obstacle_collisions"]
    red = (lambda text: f"[bold red]{text}[/]") if contacts else (lambda text: text)
    for key in ("captured", "capture_period", "periods"):
        table.add_row(key, _fmt(m[key]) + (red(" (with contacts)") if key == "captured" and
                                          m[key] and contacts else ""))
    if m.get("interrupted"):
        table.add_row("[yellow]interrupted[/]", f"[yellow]yes, at period {m['last_period']} "
                      f"({m['stopped_by']})[/]")
    for key in ("radius_error_max", "ring_gap_deg_min", "ring_gap_deg_max",
                "min_robot_distance"):
        table.add_row(key, _fmt(m[key]))
    table.add_row(red("robot_collisions"), red(_fmt(m["robot_collisions"])))
    table.add_row(red("obstacle_collisions"), red(_fmt(m["obstacle_collisions"])))
    if m["prey_obstacle_collisions"]:
        table.add_row(red("prey_obstacle_collisions"), red(_fmt(m["prey_obstacle_collisions"])))
    table.add_row("min_obstacle_clearance", _fmt(m["min_obstacle_clearance"]))
    if m["disabled_robots"]:
        table.add_row("disabled_robots", _fmt(m["disabled_robots"]))
    if m.get("faults"):
        table.add_row("faults", ", ".join(m["faults"]))
        table.add_row("lost_robots", _fmt(m["lost_robots"]))
    for key in ("following_barriers_entries", "prey_mode_periods"):
        table.add_row(key, _fmt(m[key]))
    table.add_row("output", str(out_dir))
    return table


@app.command()
def run(
    scenario: str = typer.Argument(..., help="built-in name (see `swarmhunt scenarios`) or TOML path"),
    seed: Optional[int] = typer.Option(None, min=0, help="seed (default: the scenario's)"),
    periods: Optional[int] = typer.Option(None, min=1, help="period limit (default: the scenario's max_periods)"),
    out: Optional[Path] = typer.Option(None, help="output folder (default: a new folder under "
                                       "runs/); refused if it is a file or a non-empty folder"),
    overwrite: bool = typer.Option(False, "--overwrite",
                                   help="--out may be a non-empty folder: the old run's files "
                                        "(run.npz, metrics.json, scenario.toml, figures, "
                                        "animation, report) are removed first, others kept"),
    keep_going: bool = typer.Option(False, "--keep-going", help="run all periods even after capture"),
    plots: bool = typer.Option(True, "--plots/--no-plots",
                               help="write the figures (trajectory, Figures 6-8, ring quality)"),
    strategy: Optional[str] = typer.Option(
        None, "--strategy", help="hunting strategy NAME or NAME:param=value,... (default: the "
                                 "scenario's [strategy], else svf; see `swarmhunt strategies`)"),
    fault: Optional[list[str]] = typer.Option(
        None, "--fault", help="a fault KIND:key=value,... (repeatable; replaces the scenario's "
                              "[[faults]]), e.g. robot_loss:fraction=0.33,period=50; kinds: "
                              "robot_loss, sensor_noise, sensing_dropout, actuation_noise, "
                              "target_range, prey_speed_factor"),
    record_every: int = typer.Option(1, "--record-every", min=1,
                                     help="record one period in N (long runs: memory grows "
                                          "with periods run / N)"),
    strict: bool = typer.Option(False, "--strict",
                                help="refuse a start with a robot or the prey inside or on an "
                                     "obstacle, or two robots closer than 2 robot_radius"),
):
    """Run one episode: progress bar, summary table, run.npz, metrics.json, scenario.toml, figures.

    Ctrl-C stops at the end of the current chunk (about 0.2 s) and saves what was run, marked
    "interrupted" in metrics.json (exit status 130); a second Ctrl-C while saving aborts the
    save (each file is renamed into place only when complete).
    """
    import signal

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    from ..engine.run import simulate
    from ..world.scenario import ScenarioError

    sc = _load(scenario, strict=strict)
    try:
        changes = {}
        if strategy is not None:
            from .strategies import parse_strategy

            changes["strategy"] = parse_strategy(strategy)
        if fault:
            from .strategies import parse_spec

            changes["faults"] = [parse_spec(f, "kind", "--fault") for f in fault]
        sc = sc.with_changes(**({"seed": seed} if seed is not None else {}),
                             **({"max_periods": periods} if periods is not None else {}),
                             **changes)
    except (ScenarioError, ValueError) as e:
        err_console.print(f"[bold red]error:[/] {e}", highlight=False)
        raise typer.Exit(2)
    out_dir = out if out is not None else _new_run_dir(sc.name, sc.seed)
    _check_out(out_dir, overwrite)
    failed = [row.name for row in _failed_conditions(sc)]
    if failed:                    # one line: the paper's own Γ = 0.45 fails two of them
        console.print(f"[yellow]warning:[/] {', '.join(failed)} not met at Γ = "
                      f"{sc.control_period:g} (sufficient conditions); the run goes on, see "
                      f"`swarmhunt check {scenario}`", highlight=False, soft_wrap=True)
    _compile_if_cold(sc)
    stop_asked = []

    def _on_sigint(signum, frame):
        if stop_asked:                       # a second Ctrl-C: abort (the save, if in it)
            raise KeyboardInterrupt
        stop_asked.append(True)
        err_console.print("[yellow]Ctrl-C:[/] stopping at the end of this chunk and saving "
                          "(press again to abort)", highlight=False)

    previous = signal.signal(signal.SIGINT, _on_sigint)
    try:
        with Progress("[progress.description]{task.description}", BarColumn(),
                      MofNCompleteColumn(), "periods", TimeElapsedColumn(), console=console,
                      transient=True) as bar:
            task = bar.add_task(f"{sc.name} seed {sc.seed}", total=sc.max_periods)
            result = simulate(sc, stop_on_capture=not keep_going, record_every=record_every,
                              progress=lambda k, total: bar.update(task, completed=k),
                              stop=lambda: "SIGINT" if stop_asked else None)
        result.save(out_dir, plots=plots and not stop_asked)
    finally:
        signal.signal(signal.SIGINT, previous)
    m = result.metrics
    console.print(_summary(sc, m, out_dir))
    if m.get("interrupted"):
        console.print(f"[yellow]interrupted:[/] stopped at period {m['last_period']} of "
                      f"{sc.max_periods}; saved what was run to {out_dir} (metrics.json says "
                      "\"interrupted\": true)" + ("; figures skipped: `swarmhunt plot "
                                                  f"{out_dir}` draws them" if plots else ""),
                      highlight=False)
        raise typer.Exit(130)


@app.command()
def scenarios():
    """List the built-in scenarios with their descriptions."""
    from ..world.scenario import builtin_names, load_scenario

    table = Table("name", "robots", "Γ", "description")
    for name in builtin_names():
        sc = load_scenario(name)
        table.add_row(name, str(len(sc.robots)), f"{sc.control_period:g}", sc.description)
    console.print(table)


@app.command()
def params(
    strategy: Optional[str] = typer.Option(
        None, "--strategy", help="list that strategy's own parameters instead"),
):
    """List every model parameter: name, paper symbol, table, unit, default, valid range."""
    from ..model.params import RANGE_NOTE, Params

    if strategy is not None:
        from .strategies import strategy_table

        try:
            console.print(strategy_table(strategy))
        except ValueError as e:
            err_console.print(f"[bold red]error:[/] {e}", highlight=False)
            raise typer.Exit(2)
        return

    title = "Model parameters (use the names as keys of a scenario's \\[params])"
    caption = f"Ranges: {RANGE_NOTE}; Γ (control_period) in [0.001, 1000] T."
    rows = Params.describe()
    if console.width < 120:       # narrow terminal: one line per parameter, meaning below
        from rich.markup import escape

        console.print(f"[bold]{title}[/]")
        for r in rows:
            console.print(f"[bold]{r['name']}[/]  {r['symbol']}  \\[{escape(r['unit'])}]  "
                          f"default {_fmt(r['default'])}  range {escape(r['range'])}",
                          highlight=False)
            console.print(f"    {r['table']}: {r['doc']}", style="dim", highlight=False,
                          markup=False)
        console.print(caption, highlight=False, markup=False)
        return
    table = Table(title=title, caption=caption)
    table.add_column("name", no_wrap=True)
    for col in ("symbol", "unit", "default", "range", "source and meaning"):
        table.add_column(col)
    for r in rows:
        table.add_row(r["name"], r["symbol"], r["unit"], _fmt(r["default"]), r["range"],
                      f"{r['table']}: {r['doc']}")
    console.print(table)


@app.command()
def check(
    scenario: str = typer.Argument(..., help="built-in name or TOML path"),
    strict: bool = typer.Option(False, "--strict",
                                help="exit 1 when a sufficient condition fails"),
    seed: Optional[int] = typer.Option(
        None, min=0, help="seed of the run that measures μ, and the sweep's first seed "
                          "(default: the scenario's)"),
    periods: Optional[int] = typer.Option(
        None, min=1, help="period limit of that run and of every sweep run "
                          "(default: the scenario's max_periods)"),
    sweep: bool = typer.Option(
        False, "--sweep", help="also run the scenario over a grid of Γ and c_1 and write "
                               "sweep.csv and sweep.png"),
    gammas: str = typer.Option(
        "0.2:2.6:0.1", "--gammas",
        help="sweep: Γ values, START:STOP:STEP (STOP included) or A,B,C"),
    c1: str = typer.Option(
        "0.4,0.8,1.2", "--c1", help="sweep: c_1 (attraction_gain) values, A,B,C or "
                                    "START:STOP:STEP"),
    seeds: int = typer.Option(
        4, "--seeds", min=1, help="sweep: seeds per grid point (the first seed and the next)"),
    out: Optional[Path] = typer.Option(
        None, help="sweep: output folder (default: a new folder under runs/)"),
):
    """The paper's stability conditions (Sec 4) for a scenario, one row each.

    Theorem 2's μ is measured from one run of the scenario (stopping at capture). With
    --sweep, also runs the grid of Γ and c_1 and draws capture period against Γ with the bounds.
    """
    from ..engine.run import simulate
    from ..world.scenario import ScenarioError
    from ..model.stability import conditions, mu_from_run

    sc = _load(scenario)
    base_seed = seed if seed is not None else sc.seed
    grid = None
    if sweep:                                   # bad grid options fail before anything runs
        from ..studies.sweep import GridError, grid_points, parse_values, seed_list

        try:
            grid = (parse_values(gammas, "--gammas"), parse_values(c1, "--c1"),
                    seed_list(base_seed, seeds, "--seeds"))
            grid_points(sc, *grid, periods)
        except (GridError, ScenarioError) as e:
            err_console.print(f"[bold red]error:[/] {e}", highlight=False)
            raise typer.Exit(2)
    with console.status(f"running {sc.name} (seed {base_seed}) to measure Theorem 2's μ ..."):
        try:
            measured = simulate(sc, seed=base_seed, periods=periods)
        except ScenarioError as e:
            err_console.print(f"[bold red]error:[/] {e}", highlight=False)
            raise typer.Exit(2)
        mu = mu_from_run(measured)
    obs = sc.obstacle_set()
    moving = [i for i, k in enumerate(obs.kind) if k == 3]       # dynamic obstacles (k' = 3)
    rows = conditions(sc.model_params, sc.control_period, len(sc.robots),
                      obstacle_speeds=[float(obs.max_boundary_speed()[i]) for i in moving],
                      obstacle_names=[obs.names[i] for i in moving], mu=mu.mu)
    table = Table("condition", "bound", "value", "holds", "what it means here",
                  title=f"{sc.name}: Γ = {sc.control_period}, m = {len(sc.robots)}")
    for r in rows:
        mark = {True: "[green]yes[/]", False: "[red]no[/]", None: "n/a"}[r.holds]
        table.add_row(r.name, r.bound, r.value, mark, r.meaning)
    console.print(table)
    mm = measured.metrics
    how = (f"captured at period {mm['capture_period']}" if mm["captured"]
           else "not captured")
    used = (f"μ measured from one run: seed {base_seed}, {mm['periods']} periods ({how}); "
            f"{mu.valid} robot-periods valid, {mu.following} following barriers left out")
    if mu.mu is None:
        console.print(f"Theorem 2: {used}; no robot-period had a valid μ_j, so Theorem 2 "
                      "is not checked.", highlight=False)
    else:
        k, j = mu.argmax
        p = sc.model_params
        console.print(
            f"Theorem 2: {used}. μ = max μ_j(k) = {mu.mu:.4g}, reached at period {k} by robot "
            f"h{j + 1} (δ_jabx' = {mu.delta_at_max:.3g}); median μ_j = {mu.mu_median:.3g}.",
            highlight=False)
        if mu.mu_prime is not None:
            x = (sc.control_period * p.repulsion_gain
                 * p.avoid_distance_robot ** p.repulsion_exponent_robot * mu.mu_prime)
            console.print(f"Theorem 3 (equal parameters): μ' = {mu.mu_prime:.4g}, "
                          f"Γ d_1 (a_dis^1)^(d_2) μ' = {x:.4g} (the same test as Theorem 2).",
                          highlight=False)
        else:
            console.print("Theorem 3 (equal parameters) does not apply: robots sensed obstacles "
                          "whose a_dis^k' or d_2^k' differ from the robots'.", highlight=False)
    if grid is not None:
        import datetime as dt

        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn,
                                   TimeRemainingColumn)

        from ..studies.sweep import sweep_to_files

        if out is None:
            stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
            out = Path("runs") / f"{sc.name}-sweep-{stamp}"
            n = 1
            while out.exists():
                n += 1
                out = Path("runs") / f"{sc.name}-sweep-{stamp}-{n}"
        g_list, c_list, s_list = grid
        console.print(f"sweep: {len(g_list)} Γ × {len(c_list)} c_1 × {len(s_list)} seeds "
                      f"({s_list[0]}..{s_list[-1]}) = {len(g_list) * len(c_list) * len(s_list)} "
                      "runs", highlight=False)
        with Progress("[progress.description]{task.description}", BarColumn(),
                      MofNCompleteColumn(), "runs", TimeElapsedColumn(), TimeRemainingColumn(),
                      console=console, transient=True) as bar:
            task = bar.add_task("sweep", total=len(g_list) * len(c_list) * len(s_list))

            def _progress(done, total, rec):
                bar.update(task, completed=done, description=(
                    f"Γ = {rec['gamma']:g}, c_1 = {rec['attraction_gain']:g}, "
                    f"seed {rec['seed']}"))

            from ..studies.store import StoreError

            try:
                res = sweep_to_files(sc, g_list, c_list, s_list, out, periods, _progress)
            except StoreError as e:
                bar.stop()
                err_console.print(f"[bold red]error:[/] {e}", highlight=False)
                raise typer.Exit(2)
        recs = res["records"]
        caught = sum(r["captured"] for r in recs)
        console.print(f"sweep: {len(recs)} of {res['total']} runs in {res['seconds']:.1f} s, "
                      f"{caught} captured; wrote {res['csv']}"
                      + (f" and {res['png']}" if res["png"] else "")
                      + f" (Parquet store: {res['store']})", highlight=False)
        if res["failed"]:
            console.print(f"[red]{res['failed']} runs failed[/]: see {out / 'errors.jsonl'}",
                          highlight=False)
            raise typer.Exit(1)
        if res["interrupted"]:
            console.print(f"[yellow]interrupted:[/] the CSV keeps the {len(recs)} finished runs",
                          highlight=False)
            raise typer.Exit(130)
    if strict and any(r.holds is False for r in rows):
        raise typer.Exit(1)


from .viz import register as _register_viz  # noqa: E402  (plot, animate, report)
from .generate import register as _register_generate  # noqa: E402  (generate)
from .strategies import register as _register_strategies  # noqa: E402  (strategies)

_register_viz(app)
_register_generate(app)
_register_strategies(app)
app.add_typer(__import__("swarmhunt.cli.study", fromlist=["app"]).app, name="study")
app.command("compare")(__import__("swarmhunt.cli.compare", fromlist=["compare"]).compare)


if __name__ == "__main__":  # pragma: no cover
    app()
