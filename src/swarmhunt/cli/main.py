"""The ``swarmhunt`` command line: run, scenarios, params, check."""

from __future__ import annotations

import datetime as _dt
from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape
from rich.table import Table

from .app import app, console, err_console, error, say_compiling  # noqa: F401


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
            error(e)
    for w in caught:
        if issubclass(w.category, ScenarioWarning):
            err_console.print(f"[yellow]warning:[/] {escape(str(w.message))}", highlight=False)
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


def _compile_if_cold(sc) -> None:
    """On a cold kernel cache (a first run, or the sources changed since the last), say so in
    one line and compile under a spinner by running the scenario for one period; the real run
    then starts at once. Cold means: Numba's cache index of ``run_batch_serial`` (the one
    kernel a single run calls) has no entry for this run's compile-time switches (its strategy,
    obstacles or not, faults or not: ``engine.loop.switches``); the index is a small file, no
    kernel is loaded (:func:`swarmhunt._cache.missing_kernels`)."""
    import time

    from .._cache import missing_kernels, note_compile
    from ..engine import loop
    from ..engine.run import make_world, simulate

    w = make_world(sc, sc.seed)
    if not missing_kernels(loop.run_batch_serial, [loop.world_switches(w, w.has_faults)]):
        return
    say_compiling(1, loop.run_batch_serial)
    t0 = time.perf_counter()
    with console.status("compiling the simulation kernels ..."):
        warm = simulate(sc, periods=1)
    if warm.metrics.get("stopped_by") == "KeyboardInterrupt":   # (simulate keeps a Ctrl-C)
        error("interrupted while compiling the kernels: nothing was run", code=130)
    note_compile(loop.run_batch_serial, time.perf_counter() - t0)


def strategy_conditions(sc, mu=None):
    """The stability conditions `check` prints for the scenario's strategy: the paper's for
    svf (:func:`swarmhunt.model.stability.scenario_conditions`), the strategy's own
    (``conditions`` in its module, the registry's ``Entry.conditions``) for another, or None
    when it states none."""
    from .. import strategies
    from ..model.stability import scenario_conditions

    name = sc.strategy.get("name", "svf")
    own = None if name == "svf" else strategies.entry(name).conditions
    return scenario_conditions(sc, mu, own)


def stability_lines(sc, scenario: str, mu=None, before=None):
    """The run's warning on the paper's stability conditions, from the rows of
    :func:`swarmhunt.model.stability.scenario_conditions` (what `check` prints) that fail.

    Before the run (``before`` None) the line names those that fail without μ; after it,
    ``before`` is that list and the line names the rows that fail once Theorem 2's μ is
    measured from the run (Theorem 2, the upper end of Eq (26)); the two lines together name
    what `check` fails. For a strategy other than SVF, a note (before the run only) that the
    conditions do not apply. Returns (line or None, the failed names)."""
    from ..model.stability import not_applicable

    rows = strategy_conditions(sc, mu)
    if rows is None:
        return (f"note: {escape(not_applicable(sc))}" if before is None else None), []
    failed = [r.name for r in rows if r.holds is False]
    new = [n for n in failed if n not in (before or [])]
    if not new:
        return None, failed
    name = sc.strategy.get("name", "svf")
    see = (f": see `swarmhunt check {escape(scenario)}"
           + ("" if name == "svf" else f" --strategy {escape(name)}") + "`")
    names = escape(", ".join(new))
    if before is None and name != "svf":
        return (f"[yellow]warning:[/] {names} not met at Γ = {sc.control_period:g} "
                f"({escape(name)}'s sufficient conditions; the run goes on){see}"), failed
    if before is None:
        return (f"[yellow]warning:[/] {names} not met at Γ = {sc.control_period:g} (the "
                f"paper's sufficient conditions; the run goes on and may still succeed; "
                f"Theorem 2 is checked after it, with μ measured from the run){see}"), failed
    return (f"[yellow]warning:[/] {names} not met " + ("either " if before else "")
            + f"at Γ = {sc.control_period:g} with Theorem 2's μ measured from this run (the "
            f"paper's sufficient conditions; the hunt may still succeed){see}"), failed


def _check_out(out: Path, overwrite: bool) -> None:
    """Refuse an --out that is a file, or a non-empty folder without --overwrite; with it,
    clear the old run's files (only those a run writes) and say what was removed and kept."""
    from ..engine.run import clear_run_files

    if out.exists() and not out.is_dir():
        error(f"--out {out}: is an existing file, not a folder; choose another path")
    if out.is_dir() and any(out.iterdir()):
        if not overwrite:
            error(f"--out {out}: the folder is not empty; add --overwrite to replace the run "
                  "in it, or choose another folder")
        removed, kept = clear_run_files(out)
        console.print(f"--overwrite: removed {len(removed)} file(s) of the old run from {out}"
                      + (f"; kept {len(kept)} other(s) that a run does not write: "
                         + ", ".join(p.name for p in kept[:5]) + (" ..." if len(kept) > 5 else "")
                         if kept else ""), highlight=False, markup=False)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        error(f"--out {out}: cannot create the folder ({e.strerror or e})")


def _summary(sc, m, out_dir) -> Table:
    """The run summary: capture, ring quality, and the contacts, in red when any happened."""
    title = f"{sc.name} — seed {sc.seed}, Γ = {sc.control_period}"
    if m.get("strategy", "svf") != "svf":
        title += f", strategy {m['strategy']}"
    if m.get("safety", "none") != "none":
        title += f", safety {m['safety']}"
    table = Table(title=escape(title), show_header=False)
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
    # with the contact record full, the counts are lower bounds (metrics.json:
    # contacts_truncated, contacts_recorded)
    least = " or more (contact record full)" if m.get("contacts_truncated") else ""
    table.add_row(red("robot_collisions"), red(_fmt(m["robot_collisions"]) + least))
    table.add_row(red("obstacle_collisions"), red(_fmt(m["obstacle_collisions"]) + least))
    if m["prey_obstacle_collisions"]:
        table.add_row(red("prey_obstacle_collisions"),
                      red(_fmt(m["prey_obstacle_collisions"]) + least))
    if m.get("contacts_truncated"):
        table.add_row(red("contacts_truncated"),
                      red(f"yes: the first {m['contacts_recorded']} contacts were recorded"))
    table.add_row("min_obstacle_clearance", _fmt(m["min_obstacle_clearance"]))
    if m.get("safety", "none") != "none":          # the safety stage (docs/safety.md)
        table.add_row("safety_cuts", _fmt(m.get("safety_cuts", 0)))
        table.add_row("deadlocked_robots", _fmt(m.get("deadlocked_robots", 0)))
    # metrics.json's disabled_robots counts the robots a contact disabled (a fault's losses
    # are lost_robots): the summary names the cause
    by_contact = m["disabled_robots"]
    if by_contact:
        table.add_row("disabled_by_contact", _fmt(by_contact))
    if m.get("faults"):
        table.add_row("faults", escape(", ".join(m["faults"])))
        table.add_row("lost_robots (fault)", _fmt(m["lost_robots"]))
    for key in ("following_barriers_entries", "prey_mode_periods"):
        table.add_row(key, escape(_fmt(m[key])))
    table.add_row("output", escape(str(out_dir)))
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
                                 "scenario's \\[strategy], else svf; see `swarmhunt "
                                 "strategies`)"),
    fault: Optional[list[str]] = typer.Option(
        None, "--fault", help="a fault KIND:key=value,... (repeatable; replaces the scenario's "
                              "\\[\\[faults]]), e.g. robot_loss:fraction=0.33,period=50; "
                              "a list of robots as robots=\\[0,1], robots=0;1 or robots=0; "
                              "kinds: robot_loss, sensor_noise, sensing_dropout, "
                              "actuation_noise, target_range, prey_speed_factor "
                              "(docs/robustness.md)"),
    record_every: int = typer.Option(1, "--record-every", min=1,
                                     help="record one period in N (long runs: memory grows "
                                          "with periods run / N)"),
    strict: bool = typer.Option(False, "--strict",
                                help="refuse a start with a robot or the prey inside or on an "
                                     "obstacle, or two robots closer than 2 robot_radius"),
    safety: Optional[str] = typer.Option(
        None, "--safety", help="safety stage KIND or KIND:param=value,... (none, bvc; "
                               "default: the scenario's \\[safety], else none; see "
                               "`swarmhunt params --safety bvc`, docs/safety.md)"),
):
    """Run one episode: a progress bar, a summary table, the run's files and figures.

    Writes run.npz, metrics.json, scenario.toml and the figures into the output folder. A
    warning names the paper's stability conditions (Sec 4) that fail, as `swarmhunt check`
    reports them: before the run those that need no μ, after it Theorem 2 with μ measured
    from the run. Ctrl-C stops at the end of the current chunk (about 0.2 s) and saves what was run, marked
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
            from .strategies import parse_fault

            changes["faults"] = [parse_fault(f) for f in fault]
        if safety is not None:
            from .safety import parse_safety

            changes["safety"] = parse_safety(safety)
        sc = sc.with_changes(**({"seed": seed} if seed is not None else {}),
                             **({"max_periods": periods} if periods is not None else {}),
                             **changes)
    except (ScenarioError, ValueError) as e:
        error(e)
    out_dir = out if out is not None else _new_run_dir(sc.name, sc.seed)
    _check_out(out_dir, overwrite)
    line, failed = stability_lines(sc, scenario)
    if line:                          # one line: the paper's own Γ = 0.45 fails Theorem 4
        console.print(line, highlight=False, soft_wrap=True)
    from .safety import assumption_warning

    line = assumption_warning(sc)
    if line:
        console.print(line, highlight=False, soft_wrap=True, markup=False)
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
        result.save(out_dir)
        if plots and not stop_asked:
            from ..viz import save_figures

            save_figures(result, out_dir)
    finally:
        signal.signal(signal.SIGINT, previous)
    m = result.metrics
    from ..model.stability import mu_from_run

    try:
        mu = mu_from_run(result).mu
    except ValueError:                # arrays not recorded: Theorem 2 is then not checked
        mu = None
    line, _ = stability_lines(sc, scenario, mu, before=failed)
    if line:                          # what μ adds: Theorem 2, Eq (26)'s upper end
        console.print(line, highlight=False, soft_wrap=True)
    console.print(_summary(sc, m, out_dir))
    if m.get("interrupted"):
        where = escape(str(out_dir))
        console.print(f"[yellow]interrupted:[/] stopped at period {m['last_period']} of "
                      f"{sc.max_periods}; saved what was run to {where} (metrics.json says "
                      "\"interrupted\": true)" + ("; figures skipped: `swarmhunt plot "
                                                  f"{where}` draws them" if plots else ""),
                      highlight=False)
        raise typer.Exit(130)


@app.command()
def scenarios():
    """List the built-in scenarios with their descriptions."""
    from ..world.scenario import builtin_names, load_scenario

    table = Table("name", "robots", "Γ", "description")
    for name in builtin_names():
        sc = load_scenario(name)
        table.add_row(name, str(len(sc.robots)), f"{sc.control_period:g}",
                      escape(sc.description))
    console.print(table)


@app.command()
def params(
    strategy: Optional[str] = typer.Option(
        None, "--strategy", help="list that strategy's own parameters instead"),
    safety: Optional[str] = typer.Option(
        None, "--safety", help="list that safety kind's parameters instead (bvc)"),
):
    """List every model parameter: name, paper symbol, table, unit, default, valid range."""
    from ..model.params import RANGE_NOTE, Params

    if safety is not None:
        from .safety import safety_table

        try:
            console.print(safety_table(safety))
        except ValueError as e:
            error(e)
        return
    if strategy is not None:
        from .strategies import strategy_table

        try:
            console.print(strategy_table(strategy))
        except ValueError as e:
            error(e)
        return

    title = "Model parameters (use the names as keys of a scenario's \\[params])"
    caption = f"Ranges: {RANGE_NOTE}; Γ (control_period) in [0.001, 1000] T."
    rows = Params.describe()
    if console.width < 120:       # narrow terminal: one line per parameter, meaning below
        console.print(f"[bold]{title}[/]")
        for r in rows:
            console.print(f"[bold]{r['name']}[/]  {r['symbol']}  \\[{escape(r['unit'])}]  "
                          f"default {_fmt(r['default'])}  range {escape(r['range'])}",
                          highlight=False)
            console.print(f"    {r['table']}: {r['doc']}", style="dim", highlight=False,
                          markup=False)
        console.print(caption, highlight=False, markup=False)
        return
    table = Table(title=title, caption=escape(caption))
    table.add_column("name", no_wrap=True)
    for col in ("symbol", "unit", "default", "range", "source and meaning"):
        table.add_column(col)
    for r in rows:
        table.add_row(*(escape(str(x)) for x in (r["name"], r["symbol"], r["unit"],
                                                 _fmt(r["default"]), r["range"],
                                                 f"{r['table']}: {r['doc']}")))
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
    safety: Optional[str] = typer.Option(
        None, "--safety", help="check with this safety stage (KIND:param=value,...): its "
                               "guarantee's assumptions are listed too (docs/safety.md)"),
    strategy: Optional[str] = typer.Option(
        None, "--strategy", help="check this strategy (NAME or NAME:param=value,...) instead "
                                 "of the scenario's: its own conditions, where it states them"),
):
    """The paper's stability conditions (Sec 4) for a scenario, one row each.

    Theorem 2's μ is measured from one run of the scenario (stopping at capture). The
    conditions are SVF's; a strategy that states its own (svf-plus: docs/svf-plus.md) gets
    those, and for any other check says the paper's do not apply. With --sweep, also runs the
    grid of Γ and c_1 and draws capture period against Γ with the bounds.
    """
    from ..world.scenario import ScenarioError
    from ..model.stability import not_applicable

    sc = _load(scenario)
    try:
        if strategy is not None:
            from .strategies import parse_strategy

            sc = sc.with_changes(strategy=parse_strategy(strategy))
        if safety is not None:
            from .safety import parse_safety

            sc = sc.with_changes(safety=parse_safety(safety))
    except (ScenarioError, ValueError) as e:
        error(e)
    base_seed = seed if seed is not None else sc.seed
    grid = None
    if sweep:                                   # bad grid options fail before anything runs
        from ..studies.sweep import GridError, parse_values, seed_list, sweep_points

        try:
            grid = (parse_values(gammas, "--gammas"), parse_values(c1, "--c1"),
                    seed_list(base_seed, seeds, "--seeds"))
            sweep_points(sc, *grid, periods)
        except (GridError, ScenarioError) as e:
            error(e)
    if sc.strategy.get("name", "svf") == "svf":
        rows = _check_table(sc, base_seed, periods)
    else:
        rows = strategy_conditions(sc)
        if rows is None:                        # another strategy: SVF's theorems do not apply
            console.print(not_applicable(sc), highlight=False, markup=False)
            rows = []
        else:
            _print_conditions(sc, rows)
    from ..safety import assumptions
    from .safety import assumption_table

    shown = assumption_table(sc)
    if shown is not None:                     # the safety stage's guarantee (docs/safety.md)
        console.print(shown)
        rows = list(rows) + assumptions(sc)
    if grid is not None:
        _sweep(sc, grid, periods, out)
    if strict and any(r.holds is False for r in rows):
        raise typer.Exit(1)


def _print_conditions(sc, rows) -> None:
    """check's table: one row per condition, holds in green/red."""
    name = sc.strategy.get("name", "svf")
    title = f"{sc.name}: Γ = {sc.control_period}, m = {len(sc.robots)}"
    table = Table("condition", "bound", "value", "holds", "what it means here",
                  title=escape(title + ("" if name == "svf" else f", strategy {name}")))
    for r in rows:
        mark = {True: "[green]yes[/]", False: "[red]no[/]", None: "n/a"}[r.holds]
        table.add_row(escape(r.name), escape(r.bound), escape(r.value), mark, escape(r.meaning))
    console.print(table)


def _check_table(sc, base_seed, periods):
    """check's table and its notes on μ (Theorems 2 and 3); returns the rows."""
    from ..engine.run import simulate
    from ..model.stability import mu_from_run, scenario_conditions
    from ..world.scenario import ScenarioError

    _compile_if_cold(sc)
    with console.status(f"running {escape(sc.name)} (seed {base_seed}) to measure Theorem 2's "
                        "μ ..."):
        try:
            measured = simulate(sc, seed=base_seed, periods=periods)
        except ScenarioError as e:
            error(e)
        mu = mu_from_run(measured)
    rows = scenario_conditions(sc, mu.mu)
    _print_conditions(sc, rows)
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
    return rows


def _sweep(sc, grid, periods, out):
    """check --sweep: the grid of Γ and c_1 into sweep.csv, sweep.png and a Parquet store."""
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
    from .._cache import missing_kernels
    from ..engine import loop
    from ..engine.run import make_world

    w = make_world(sc, sc.seed)      # the sweep runs in this process: the prange kernel
    cold = missing_kernels(loop.run_batch_parallel, [loop.world_switches(w, w.has_faults)])
    if cold:
        say_compiling(1, loop.run_batch_parallel)
    console.print(f"sweep: {len(g_list)} Γ × {len(c_list)} c_1 × {len(s_list)} seeds "
                  f"({s_list[0]}..{s_list[-1]}) = {len(g_list) * len(c_list) * len(s_list)} "
                  "runs", highlight=False)
    with Progress("[progress.description]{task.description}", BarColumn(),
                  MofNCompleteColumn(), "runs", TimeElapsedColumn(), TimeRemainingColumn(),
                  console=console, transient=True) as bar:
        task = bar.add_task("sweep (compiling, then the first runs)" if cold else "sweep",
                            total=len(g_list) * len(c_list) * len(s_list))

        def _progress(done, total, rec):
            bar.update(task, completed=done, description=(
                f"Γ = {rec['gamma']:g}, c_1 = {rec['attraction_gain']:g}, "
                f"seed {rec['seed']}"))

        from ..studies.store import StoreError

        try:
            res = sweep_to_files(sc, g_list, c_list, s_list, out, periods, _progress)
        except StoreError as e:
            bar.stop()
            error(e)
    recs = res["records"]
    caught = sum(r["captured"] for r in recs)
    console.print(f"sweep: {len(recs)} of {res['total']} runs in {res['seconds']:.1f} s, "
                  f"{caught} captured; wrote {res['csv']}"
                  + (f" and {res['png']}" if res["png"] else "")
                  + f" (Parquet store: {res['store']})", highlight=False, markup=False)
    if res["failed"]:
        console.print(f"[red]{res['failed']} runs failed[/]: see {escape(str(out / 'errors.jsonl'))}",
                      highlight=False)
        raise typer.Exit(1)
    if res["interrupted"]:
        console.print(f"[yellow]interrupted:[/] the CSV keeps the {len(recs)} finished runs",
                      highlight=False)
        raise typer.Exit(130)


from .viz import register as _register_viz  # noqa: E402  (plot, animate, report)
from .generate import register as _register_generate  # noqa: E402  (generate)
from .strategies import register as _register_strategies  # noqa: E402  (strategies)
from .new_strategy import register as _register_new_strategy  # noqa: E402  (new-strategy)

_register_viz(app)
_register_generate(app)
_register_strategies(app)
_register_new_strategy(app)
app.add_typer(__import__("swarmhunt.cli.study", fromlist=["app"]).app, name="study")
app.command("compare")(__import__("swarmhunt.cli.compare", fromlist=["compare"]).compare)


if __name__ == "__main__":  # pragma: no cover
    app()
