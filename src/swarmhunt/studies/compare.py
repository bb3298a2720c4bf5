"""``swarmhunt compare``: strategies against SVF over a study, with statistics (issue 11).

:func:`compare` runs a study through :func:`~.runner.run_study` (so it resumes), then
:func:`comparison_table` reduces its rows to one row per case (scenario) and strategy and
:func:`write_report` writes comparison.md, comparison.csv and the figures. Definitions of the
metrics and tests: docs/comparison.md.

Censoring: an episode that never captures (or never encloses) counts with the period
``period_limit + 1`` in the rank tests and the medians (it is slower than every success);
a median at that value is shown as "> limit".
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from ..viz.studies import (  # noqa: F401  (the figures: this module's API too)
    BASELINE, DPI, FONT, GRID_COLS, plot_box, plot_success, strategy_order,
    trajectory_figure_name)

#: Bootstrap resamples for the medians' 95% intervals, and the generator's seed.
N_BOOT, BOOT_SEED = 2000, 20260
#: Significance level of the verdicts (after Holm's correction).
ALPHA = 0.05


# ---------------------------------------------------------------------------------------------
# statistics


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval (95% by default) of a proportion k/n; (nan, nan) when n = 0."""
    if n == 0:
        return math.nan, math.nan
    p = k / n
    den = 1.0 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, mid - half), min(1.0, mid + half)


def bootstrap_median_ci(x, rng: np.random.Generator, n_boot: int = N_BOOT,
                        level: float = 0.95) -> tuple[float, float]:
    """Percentile bootstrap interval of the median of x (``rng``: a seeded numpy
    Generator, so the interval is reproducible)."""
    x = np.asarray(x, dtype=float)
    if len(x) == 0:
        return math.nan, math.nan
    meds = np.median(x[rng.integers(0, len(x), size=(n_boot, len(x)))], axis=1)
    a = (1.0 - level) / 2.0
    return float(np.quantile(meds, a)), float(np.quantile(meds, 1.0 - a))


def cliffs_delta(x, y) -> float:
    """Cliff's delta P(X > Y) - P(X < Y) of samples x and y (in [-1, 1]; nan if one is
    empty). Positive: x tends to be larger (here: slower than SVF)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(x) == 0 or len(y) == 0:
        return math.nan
    d = np.sign(x[:, None] - y[None, :])
    return float(d.mean())


def mann_whitney_p(x, y) -> float:
    """Two-sided Mann-Whitney U p-value (scipy.stats); nan when a sample is empty, 1 when
    every value is equal."""
    from scipy.stats import mannwhitneyu

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(x) == 0 or len(y) == 0:
        return math.nan
    if np.all(x == x[0]) and np.all(y == x[0]):
        return 1.0
    return float(mannwhitneyu(x, y, alternative="two-sided").pvalue)


def fisher_p(k1: int, n1: int, k2: int, n2: int) -> float:
    """Two-sided Fisher exact p-value of the success counts k1/n1 against k2/n2."""
    from scipy.stats import fisher_exact

    return float(fisher_exact([[k1, n1 - k1], [k2, n2 - k2]]).pvalue)


def holm(pvalues) -> np.ndarray:
    """Holm-Bonferroni adjusted p-values (nan entries stay nan and do not count)."""
    p = np.asarray(pvalues, dtype=float)
    out = np.full(p.shape, np.nan)
    idx = np.flatnonzero(~np.isnan(p))
    if len(idx) == 0:
        return out
    order = idx[np.argsort(p[idx], kind="stable")]
    n = len(order)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (n - rank) * p[i]))
        out[i] = running
    return out


def best_p(n: int, test: str) -> float:
    """The smallest two-sided p-value ``test`` ("fisher" or "mwu") can give with n episodes
    per strategy: all of one side succeed and none of the other (Fisher), or the two samples
    completely apart (Mann-Whitney, with distinct values or one side all censored at the same
    limit, whichever gives the smaller p; scipy switches from the exact to the normal
    approximation past 8)."""
    if test == "fisher":
        return fisher_p(n, n, 0, n)
    a = np.arange(n, dtype=float)
    return min(mann_whitney_p(a, a + n), mann_whitney_p(a, np.full(n, 1e9)))


def min_seeds(test: str, tests: int = 1, alpha: float = ALPHA) -> int:
    """The smallest n (episodes per strategy and case) at which ``test`` could reach
    p < alpha after Holm's correction over ``tests`` p-values (the smallest adjusted p is
    ``tests`` × the smallest p): below it no outcome is significant, so a "not supported"
    verdict would only say that there were too few seeds."""
    n = 2
    while best_p(n, test) * max(int(tests), 1) >= alpha:
        n += 1
    return n


# ---------------------------------------------------------------------------------------------
# the table

#: Per-episode columns summarised by their mean in the table.
MEAN_COLUMNS = ("on_ring", "on_ring_max", "collisions", "robot_collisions",
                "obstacle_collisions", "path_length_mean", "path_length_max", "rotation_total",
                "leader_changes", "following_barriers_periods")
#: Per-episode columns summarised by their median.
MEDIAN_COLUMNS = ("ring_gap_std_deg", "oscillation_radial", "oscillation_bearing_deg")
#: The tests of each strategy against SVF: (name, kind, success column, period column or
#: per-episode column).
TESTS = (("capture", "captured", "capture_period"),
         ("enclosure", "enclosed", "enclosure_period"))


def _censored(g, flag: str, period: str) -> np.ndarray:
    lim = g["period_limit"].to_numpy(dtype=float) + 1.0
    val = g[period].to_numpy(dtype=float) if period in g else np.full(len(g), np.nan)
    ok = g[flag].fillna(False).to_numpy(dtype=bool) if flag in g else np.zeros(len(g), bool)
    return np.where(ok & ~np.isnan(val), val, lim)


def _nanmean(v: np.ndarray) -> float:
    """pandas' mean of a float column (NaN skipped, nan when none is left), the same sum."""
    ok = ~np.isnan(v)
    return float(np.where(ok, v, 0.0).sum() / ok.sum()) if ok.any() else math.nan


def _nanmedian(v: np.ndarray) -> float:
    v = v[~np.isnan(v)]
    return float(np.median(v)) if len(v) else math.nan


def comparison_table(df, baseline: str = BASELINE, seed: int = BOOT_SEED):
    """One row per (scenario, strategy) of a study's results ``df`` (``load_study``).

    Columns: n; for capture (the paper's termination test, Fig 4) and enclosure (docs): the
    rate with its 95% Wilson interval, the median period (censored, module docstring) with
    its bootstrap 95% interval, and against ``baseline`` in the same scenario the two-sided
    Mann-Whitney p (``p_mwu_*``), Cliff's delta (``delta_*``), Fisher's exact p on the rates
    (``p_fisher_*``) and Holm-adjusted versions over the whole table (``holm_*``); the means
    of :data:`MEAN_COLUMNS` and the medians of :data:`MEDIAN_COLUMNS`. Rows: the cases in
    first-seen order, in each the baseline first; the columns are read out of ``df`` once,
    as arrays, and each group is an index array into them.
    """
    import pandas as pd

    rng = np.random.default_rng(seed)
    groups = df.groupby(["scenario", "strategy"], sort=False).indices
    limit = df["period_limit"].to_numpy(dtype=float)
    ok = {flag: df[flag].fillna(False).to_numpy(dtype=bool) if flag in df
          else np.zeros(len(df), bool) for _, flag, _ in TESTS}
    cens = {name: _censored(df, flag, period) for name, flag, period in TESTS}
    cols = {c: df[c].astype(float).to_numpy() for c in MEAN_COLUMNS + MEDIAN_COLUMNS
            if c in df}
    rows = []
    strategies = strategy_order(df["strategy"], baseline)
    for case in dict.fromkeys(df["scenario"]):
        base = groups.get((case, baseline))
        for strat in strategies:
            idx = groups.get((case, strat))
            if idx is None:
                continue
            n = len(idx)
            row = dict(case=case, strategy=strat, n=n, period_limit=int(limit[idx].max()))
            for name, flag, _ in TESTS:
                k = int(ok[flag][idx].sum())
                lo, hi = wilson(k, n)
                t = cens[name][idx]
                mlo, mhi = bootstrap_median_ci(t, rng)
                row.update({f"{name}_rate": k / n, f"{name}_lo": lo, f"{name}_hi": hi,
                            f"{name}_median": float(np.median(t)), f"{name}_median_lo": mlo,
                            f"{name}_median_hi": mhi})
                if strat != baseline and base is not None:
                    bt = cens[name][base]
                    row.update({f"p_mwu_{name}": mann_whitney_p(t, bt),
                                f"delta_{name}": cliffs_delta(t, bt),
                                f"p_fisher_{name}": fisher_p(k, n, int(ok[flag][base].sum()),
                                                             len(base))})
                else:
                    row.update({f"p_mwu_{name}": math.nan, f"delta_{name}": math.nan,
                                f"p_fisher_{name}": math.nan})
            for c in MEAN_COLUMNS:
                row[c] = _nanmean(cols[c][idx]) if c in cols else math.nan
            for c in MEDIAN_COLUMNS:
                row[c] = _nanmedian(cols[c][idx]) if c in cols else math.nan
            rows.append(row)
    t = pd.DataFrame(rows)
    pcols = [c for c in t.columns if c.startswith(("p_mwu_", "p_fisher_"))]
    flat = t[pcols].to_numpy(dtype=float).ravel()
    adj = holm(flat).reshape(len(t), len(pcols))
    for i, c in enumerate(pcols):
        t["holm_" + c[2:]] = adj[:, i]
    return t


# ---------------------------------------------------------------------------------------------
# verdicts for Section 6's claims


def _row(t, case, strat):
    r = t[(t["case"] == case) & (t["strategy"] == strat)]
    return None if r.empty else r.iloc[0]


def _sig(r, col):
    return r is not None and not math.isnan(r[col]) and r[col] < ALPHA


def verdicts(t, df, baseline: str = BASELINE, rival: str = "lp-rule") -> list[dict]:
    """Each claim of Section 6 with a verdict (supported / not supported / not measurable)
    and the figures it rests on, from the table ``t`` and the rows ``df``. The rules are
    stated in each entry's ``rule`` (and docs/comparison.md)."""
    from scipy.stats import mannwhitneyu

    out = []
    pcols = [c for c in t.columns if c.startswith("holm_")]
    n_holm = int(np.isfinite(t[pcols].to_numpy(dtype=float)).sum()) if pcols else 0
    need = {"holm_fisher": min_seeds("fisher", n_holm), "mwu": min_seeds("mwu")}

    def add(claim, verdict, rule, figures, test=None, cases=()):
        """test: the significance test the verdict rests on ("holm_fisher" over the table's
        p-values, or an uncorrected "mwu"); with fewer episodes than it needs in a case, a
        "not supported" is "too few seeds (n < N)" (:func:`min_seeds`)."""
        if test is not None and cases:
            n = min(int(_row(t, c, s)["n"]) for c in cases for s in (baseline, rival))
            name = ("Fisher's test, Holm-corrected over the table's "
                    f"{n_holm} p-values," if test == "holm_fisher" else "the Mann-Whitney test")
            rule += (f"; {name} can reach p < {ALPHA:g} only with ≥ {need[test]} seeds per "
                     f"strategy (here {n})")
            if verdict == "not supported" and n < need[test]:
                verdict = f"too few seeds (n < {need[test]})"
        out.append(dict(claim=claim, verdict=verdict, rule=rule, figures=figures))

    def have(*cases):
        return all(_row(t, c, baseline) is not None and _row(t, c, rival) is not None
                   for c in cases)

    def missing(claim, *cases):
        add(claim, "not measurable", f"needs the cases {', '.join(cases)} and the strategies "
            f"{baseline} and {rival} in the study", "")

    def fmt_rate(r, name="capture"):
        return (f"{r[name + '_rate']:.2f} [{r[name + '_lo']:.2f}, {r[name + '_hi']:.2f}]")

    def mwu(case, col):
        a = df[(df.scenario == case) & (df.strategy == baseline)][col].astype(float).dropna()
        b = df[(df.scenario == case) & (df.strategy == rival)][col].astype(float).dropna()
        if len(a) == 0 or len(b) == 0 or (np.all(a == a.iloc[0]) and np.all(b == a.iloc[0])):
            return math.nan
        return float(mannwhitneyu(a, b, alternative="two-sided").pvalue)

    add("6.1 simple model", "not measurable",
        "a statement about the model's form, not about runs", "")

    cases = ["paper-sim1", "sec6-collinear"]
    if have(*cases):
        s = [_row(t, c, baseline) for c in cases]
        r = [_row(t, c, rival) for c in cases]
        ok = all(x["capture_rate"] >= 0.9 for x in s) and any(
            (_sig(y, "holm_fisher_capture") and y["capture_rate"] < x["capture_rate"]) or
            y["robot_collisions"] > x["robot_collisions"] for x, y in zip(s, r))
        figs = "; ".join(f"{c}: {baseline} capture {fmt_rate(x)}, robot collisions "
                         f"{x['robot_collisions']:.2f}; {rival} {fmt_rate(y)}, "
                         f"{y['robot_collisions']:.2f} (Holm Fisher p "
                         f"{y['holm_fisher_capture']:.3g})" for c, x, y in zip(cases, s, r))
        add("6.2 hunting success in special situations (collinear robots)",
            "supported" if ok else "not supported",
            f"{baseline} captures in ≥ 90% of the episodes of both cases and {rival} captures "
            "significantly less often (Holm Fisher p < 0.05) or collides more in one", figs,
            "holm_fisher", cases)
    else:
        missing("6.2 hunting success in special situations (collinear robots)", *cases)
    cases = ["sec6-m3", "sec6-m4"]
    if have(*cases):
        parts, ok = [], True
        for c, even in zip(cases, (120.0, 90.0)):
            x, y = _row(t, c, baseline), _row(t, c, rival)
            p = mwu(c, "ring_gap_std_deg")
            ok &= x["ring_gap_std_deg"] < 5.0 and y["ring_gap_std_deg"] > x["ring_gap_std_deg"]\
                and not math.isnan(p) and p < ALPHA
            parts.append(f"{c} (even gap {even:.0f}°): median gap std {baseline} "
                         f"{x['ring_gap_std_deg']:.2f}°, {rival} {y['ring_gap_std_deg']:.2f}° "
                         f"(Mann-Whitney p {p:.3g}); capture {fmt_rate(x)} vs {fmt_rate(y)}")
        add("6.3 even ring with few robots (m = 3, 4)", "supported" if ok else "not supported",
            f"{baseline}'s median final gap std < 5° in both cases and {rival}'s significantly "
            "larger (Mann-Whitney p < 0.05, uncorrected)", "; ".join(parts), "mwu", cases)
    else:
        missing("6.3 even ring with few robots (m = 3, 4)", *cases)
    cases = ["paper-sim2", "sec6-sim2-static"]
    if have(*cases):
        parts, ok = [], True
        for c in cases:
            x, y = _row(t, c, baseline), _row(t, c, rival)
            p = mwu(c, "obstacle_collisions")
            ok &= x["obstacle_collisions"] < y["obstacle_collisions"] and \
                not math.isnan(p) and p < ALPHA
            parts.append(f"{c}: obstacle collisions per episode {baseline} "
                         f"{x['obstacle_collisions']:.2f}, {rival} {y['obstacle_collisions']:.2f}"
                         f" (Mann-Whitney p {p:.3g}); capture {fmt_rate(x)} vs {fmt_rate(y)}")
        add("6.4 obstacle avoidance", "supported" if ok else "not supported",
            f"{baseline} has significantly fewer obstacle collisions than {rival} (Mann-Whitney "
            "p < 0.05) in both cases (the capture rates are reported beside it)",
            "; ".join(parts), "mwu", cases)
    else:
        missing("6.4 obstacle avoidance", *cases)
    c = "paper-sim1"
    if have(c):
        x, y = _row(t, c, baseline), _row(t, c, rival)
        p_r, p_b = mwu(c, "oscillation_radial"), mwu(c, "oscillation_bearing_deg")
        measurable = not (math.isnan(x["oscillation_radial"]) or
                          math.isnan(y["oscillation_radial"]))
        ok = measurable and x["oscillation_radial"] < y["oscillation_radial"] and p_r < ALPHA \
            and x["oscillation_bearing_deg"] < y["oscillation_bearing_deg"] and p_b < ALPHA
        add("6.5 reasonable speed setting: smaller oscillation once the ring forms",
            ("supported" if ok else "not supported") if measurable else "not measurable",
            f"after capture (else enclosure), {baseline}'s median oscillation (radial and "
            f"bearing) is significantly below {rival}'s (Mann-Whitney p < 0.05); leader "
            "changes are reported, the claim that leaders emerge 'oppositely' is not testable",
            f"radial {x['oscillation_radial']:.4f} vs {y['oscillation_radial']:.4f} L (p "
            f"{p_r:.3g}); bearing step std {x['oscillation_bearing_deg']:.3f}° vs "
            f"{y['oscillation_bearing_deg']:.3f}° (p {p_b:.3g}); leader changes "
            f"{x['leader_changes']:.1f} vs {y['leader_changes']:.1f}", "mwu", [c])
    else:
        missing("6.5 reasonable speed setting: smaller oscillation once the ring forms", c)
    cases = [c for c in ("sec6-m16", "sec6-m22", "sec6-m28") if have(c)]
    if cases:
        parts, ok = [], True
        for c in cases:
            x, y = _row(t, c, baseline), _row(t, c, rival)
            ok &= x["on_ring_max"] <= 22.0 and x["robot_collisions"] <= y["robot_collisions"]
            parts.append(f"{c}: mean largest ring count {baseline} {x['on_ring_max']:.1f}, "
                         f"{rival} {y['on_ring_max']:.1f}; enclosure {fmt_rate(x, 'enclosure')}"
                         f" vs {fmt_rate(y, 'enclosure')}; robot collisions "
                         f"{x['robot_collisions']:.2f} vs {y['robot_collisions']:.2f}")
        add("6.6 robot size limits the ring (at most floor(2π c_r / f_dis) = 22 robots)",
            "supported" if ok else "not supported",
            f"{baseline}'s mean largest ring count ≤ 22 in every case and its robot collisions "
            f"no more than {rival}'s", "; ".join(parts))
    else:
        missing("6.6 robot size limits the ring (at most floor(2π c_r / f_dis) = 22 robots)",
                "sec6-m16", "sec6-m22", "sec6-m28")
    c = "paper-sim1"
    if have(c):
        x, y = _row(t, c, baseline), _row(t, c, rival)
        p = mwu(c, "path_length_mean")
        ok = x["path_length_mean"] < y["path_length_mean"] and not math.isnan(p) and p < ALPHA
        add("6.7 stability conditions give more optimal trajectories",
            "supported" if ok else "not supported",
            f"{baseline}'s mean path length per robot on paper-sim1 significantly below "
            f"{rival}'s (Mann-Whitney p < 0.05); the oscillation half is 6.5's test",
            f"path length {x['path_length_mean']:.2f} vs {y['path_length_mean']:.2f} L (p "
            f"{p:.3g}); rotation {x['rotation_total']:.1f} vs {y['rotation_total']:.1f} rad",
            "mwu", [c])
    else:
        missing("6.7 stability conditions give more optimal trajectories", c)
    return out


# ---------------------------------------------------------------------------------------------
# the report (the figures: swarmhunt.viz.studies)


def _fmt(v, digits=2):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    return f"{v:.{digits}f}" if isinstance(v, float) else str(v)


def _median_text(r, name):
    if r[f"{name}_median"] > r["period_limit"]:
        return f"> {r['period_limit']}"
    hi = r[f"{name}_median_hi"]
    hi_t = f"> {r['period_limit']}" if hi > r["period_limit"] else f"{hi:.0f}"
    return f"{r[name + '_median']:.0f} [{r[name + '_median_lo']:.0f}, {hi_t}]"


def markdown_table(t) -> str:
    """The table as Markdown (rates with Wilson intervals, medians with bootstrap ones)."""
    head = ("| case | strategy | n | capture rate [95%] | median capture period [95%] | "
            "Holm p (Fisher / MWU), δ | enclosure rate [95%] | median enclosure period [95%]"
            " | gap std ° | ring max | robot coll. | obstacle coll. | path L | rotation rad | "
            "osc. radial L | osc. bearing ° | leader changes |")
    lines = [head, "|" + "|".join(["---"] * (head.count("|") - 1)) + "|"]
    for _, r in t.iterrows():
        tests = ("—" if math.isnan(r["holm_fisher_capture"]) else
                 f"{r['holm_fisher_capture']:.3g} / {r['holm_mwu_capture']:.3g}, "
                 f"{r['delta_capture']:+.2f}")
        lines.append(
            f"| {r['case']} | {r['strategy']} | {r['n']} | {r['capture_rate']:.2f} "
            f"[{r['capture_lo']:.2f}, {r['capture_hi']:.2f}] | {_median_text(r, 'capture')} | "
            f"{tests} | {r['enclosure_rate']:.2f} [{r['enclosure_lo']:.2f}, "
            f"{r['enclosure_hi']:.2f}] | {_median_text(r, 'enclosure')} | "
            f"{_fmt(r['ring_gap_std_deg'], 1)} | {_fmt(r['on_ring_max'], 1)} | "
            f"{_fmt(r['robot_collisions'])} | {_fmt(r['obstacle_collisions'])} | "
            f"{_fmt(r['path_length_mean'], 1)} | {_fmt(r['rotation_total'], 0)} | "
            f"{_fmt(r['oscillation_radial'], 3)} | {_fmt(r['oscillation_bearing_deg'], 2)} | "
            f"{_fmt(r['leader_changes'], 1)} |")
    return "\n".join(lines)


#: The study folder's subfolder keeping the trajectory figures' recorded runs (a run folder
#: each, ``Run.save``), so that a report drawn again does not simulate them again.
TRAJECTORY_RUNS = "trajectories"
#: The recorded arrays a kept run holds: what the trajectory figure draws
#: (``viz.plotting.plot_trajectory``: poses, control modes, the obstacles' arrays).
TRAJECTORY_ARRAYS = ("robot_pose", "prey_pose", "control_mode")


def _for_the_figure(run):
    """``run`` with the arrays of :data:`TRAJECTORY_ARRAYS` and the obstacles' (``obstacle_*``)
    only (a tenth of the full record)."""
    from ..engine.runfolder import Run

    return Run(run.scenario, {k: v for k, v in run.arrays.items()
                              if k in TRAJECTORY_ARRAYS or k.startswith("obstacle_")},
               run.metrics)


def trajectory_runs(spec, strategies: Sequence[str], cases: Sequence[str], cache: Path,
                    seed: int = 0, folder: Optional[Path] = None) -> dict:
    """The recorded runs the trajectory figures draw: seed ``seed`` of each case and strategy,
    run to the study's period limit with its ``stop_on_capture``. Each is simulated once and
    kept, with the arrays the figure draws (:data:`TRAJECTORY_ARRAYS`, the obstacles'), in
    the folder ``cache`` (``Run.save``, one folder per run, named by a digest of the
    resolved scenario (strategy and seed in it), the strategy's code version for a plug-in
    (:func:`~.spec.strategy_text`), the stop rule and the package version, as an episode id
    is); a report drawn again (a resumed or grown study, ``compare`` run again) loads it.
    Returns ``{case: [(strategy, Run), ...]}`` in the given orders."""
    import hashlib

    from .. import __version__
    from ..engine.run import resolve_scenario, simulate
    from ..engine.runfolder import RunFolderError, load_run
    from .spec import scenario_for, strategy_text

    out = {}
    for c in cases:
        sc = scenario_for(c, folder)
        out[c] = []
        for s in strategies:
            full = resolve_scenario(sc, seed, spec.periods, s)
            key = "\n".join([full.to_toml(), strategy_text(s, {}),
                             f"stop_on_capture = {spec.stop_on_capture}", __version__])
            where = Path(cache) / hashlib.sha256(key.encode()).hexdigest()[:16]
            try:
                run = load_run(where)
            except RunFolderError:            # not there yet (or damaged): simulate it once
                run = _for_the_figure(simulate(full, stop_on_capture=spec.stop_on_capture))
                run.save(where)
            out[c].append((s, run))
    return out


def plot_trajectory_grid(spec, strategies: Sequence[str], cases: Sequence[str], out: Path,
                         seed: int = 0, folder: Optional[Path] = None,
                         cache: Optional[Path] = None) -> list[Path]:
    """:func:`swarmhunt.viz.studies.plot_trajectory_grid` of :func:`trajectory_runs` (kept
    in ``cache``, default ``out/study/trajectories``): one trajectories-CASE.png per case in
    the folder ``out``. Returns the files written."""
    from ..viz.studies import plot_trajectory_grid as draw

    cache = Path(out) / "study" / TRAJECTORY_RUNS if cache is None else cache
    return draw(trajectory_runs(spec, strategies, cases, cache, seed, folder), out, seed)


def write_report(df, out: Path, spec=None, folder: Optional[Path] = None,
                 trajectories: bool = True, baseline: str = BASELINE,
                 cache: Optional[Path] = None) -> dict:
    """Write out/comparison.csv, comparison.md and the figures from the rows ``df``; the
    trajectory figures' runs are kept in ``cache`` (default ``out/study/trajectories``,
    :func:`trajectory_runs`). Returns dict(table=..., verdicts=..., files=[...])."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t = comparison_table(df, baseline)
    t.to_csv(out / "comparison.csv", index=False)
    files = [out / "comparison.csv", out / "capture_box.png", out / "enclosure_box.png",
             out / "success.png"]
    plot_box(df, out / "capture_box.png", baseline=baseline)
    plot_box(df, out / "enclosure_box.png", "enclosure_period", "enclosed", baseline)
    plot_success(t, out / "success.png")
    strategies = strategy_order(df["strategy"], baseline)
    cases = list(dict.fromkeys(df["scenario"]))
    traj = []
    if trajectories and spec is not None:
        traj = plot_trajectory_grid(spec, strategies, cases, out, folder=folder, cache=cache)
        files += traj
    v = verdicts(t, df, baseline)
    seeds = df.groupby(["scenario", "strategy"]).size()
    lines = [f"# Comparison: {spec.name if spec is not None else 'study'}", "",
             f"{len(df)} episodes: {len(cases)} cases × {len(strategies)} strategies, "
             f"{seeds.min()}–{seeds.max()} seeds each (`swarmhunt compare`; definitions in "
             "docs/comparison.md). Rates: 95% Wilson intervals. Median periods: censored at "
             "limit + 1, bootstrap 95% intervals "
             f"({N_BOOT} resamples, numpy seed {BOOT_SEED}). Tests against {baseline} in the "
             "same case: Fisher exact on the capture rate, two-sided Mann-Whitney U on the "
             "censored capture period, Cliff's δ (> 0: slower than "
             f"{baseline}), Holm-corrected over every p of the table.", "",
             "## Section 6's claims", ""]
    for e in v:
        lines += [f"- **{e['claim']}: {e['verdict']}.** Rule: {e['rule']}."
                  + (f" Figures: {e['figures']}." if e["figures"] else "")]
    lines += ["", "## Table", "", markdown_table(t), "",
              "## Figures", "", "![capture periods](capture_box.png)", "",
              "![enclosure periods](enclosure_box.png)", "", "![success rates](success.png)", ""]
    for c, f in zip(cases, traj):
        lines += [f"![trajectories of {c}, seed 0]({f.name})", ""]
    (out / "comparison.md").write_text("\n".join(lines))
    files.insert(0, out / "comparison.md")
    return dict(table=t, verdicts=v, files=files)


def compare(study: str = "paper-sec6", out_dir: str | Path = "runs/compare",
            strategies: Optional[Sequence[str]] = None, seeds: Optional[int] = None,
            workers: Optional[int] = None, trajectories: bool = True, progress=None,
            force: bool = False, safety=None) -> dict:
    """Run ``study`` (a built-in name, a path or a dict) restricted to ``strategies`` (svf is
    always added as the baseline) and ``seeds`` 0..N-1 into out_dir/study (resuming; with
    ``force`` the folder's earlier results are deleted first and everything runs), then
    write the report into out_dir. ``safety``: run every episode with that safety stage (a
    kind or ``{"kind": ..., **params}``; docs/safety.md). Returns :func:`write_report`'s dict
    plus ``study`` (the :class:`~.runner.StudyResult`)."""
    from .runner import resolve_spec, run_study
    from .spec import validate_study_spec
    from .store import load_study

    spec, folder, _ = resolve_spec(study)
    data = spec.model_dump(exclude_none=True)
    if strategies:
        names = list(dict.fromkeys([BASELINE, *strategies]))
        data["strategies"] = names
    if seeds is not None:
        data["seeds"] = int(seeds)
    if safety is not None:
        data["safety"] = [safety]
    spec = validate_study_spec(data, f"{spec.name} (compare)")
    out = Path(out_dir)
    res = run_study(spec, out / "study", workers=workers, progress=progress, folder=folder,
                    force=force)
    df = load_study(out / "study")
    rep = write_report(df, out, spec, folder, trajectories)
    rep["study"] = res
    return rep
