"""swarmhunt compare (issue 11): the statistics against scipy, and a tiny study's report."""

import math
import re

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from swarmhunt.studies.compare import (
    bootstrap_median_ci, cliffs_delta, compare, fisher_p, holm, mann_whitney_p, wilson)

X = np.array([12.0, 15, 11, 30, 18, 18, 22, 301, 14, 16])
Y = np.array([20.0, 25, 19, 301, 301, 24, 28, 21, 27, 22, 23])


def test_wilson_matches_scipy():
    for k, n in [(0, 5), (3, 5), (5, 5), (37, 100)]:
        ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson(k, n) == pytest.approx((ci.low, ci.high), abs=1e-9)
    assert all(math.isnan(v) for v in wilson(0, 0))


def test_mann_whitney_and_cliffs_delta_match_scipy():
    res = stats.mannwhitneyu(X, Y, alternative="two-sided")
    assert mann_whitney_p(X, Y) == pytest.approx(res.pvalue)
    # Cliff's delta = 2 U / (n1 n2) - 1 with U the statistic of the first sample
    assert cliffs_delta(X, Y) == pytest.approx(2 * res.statistic / (len(X) * len(Y)) - 1)
    assert cliffs_delta([1, 2], [3, 4]) == -1.0 and cliffs_delta([3, 4], [1, 2]) == 1.0
    assert mann_whitney_p([5, 5], [5, 5, 5]) == 1.0


def test_fisher_matches_scipy():
    assert fisher_p(9, 10, 3, 10) == pytest.approx(
        stats.fisher_exact([[9, 1], [3, 7]]).pvalue)


def test_holm_by_hand():
    # sorted 0.01, 0.02, 0.04, 0.30 → 4×0.01, 3×0.02, max(.06, 2×0.04), max(.08, 0.30)
    assert holm([0.04, 0.01, 0.30, 0.02, math.nan]) == pytest.approx(
        [0.08, 0.04, 0.30, 0.06, math.nan], nan_ok=True)
    assert holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])        # 2 × 0.5, capped at 1


def test_bootstrap_is_seeded_and_brackets_the_median():
    a = bootstrap_median_ci(X, np.random.default_rng(1))
    b = bootstrap_median_ci(X, np.random.default_rng(1))
    assert a == b and a[0] <= np.median(X) <= a[1]


def test_compare_tiny_study(tmp_path):
    spec = dict(name="tiny", scenarios=["sec6-m3", "sec6-m4"], strategies=["svf", "pursuit"],
                seeds=5, periods=40, stop_on_capture=False, record=True)
    rep = compare(spec, tmp_path, workers=0)
    assert [v["claim"][:3] for v in rep["verdicts"]] == [f"6.{i}" for i in range(1, 8)]
    for f in ("comparison.md", "comparison.csv", "capture_box.png", "enclosure_box.png",
              "success.png", "trajectories-sec6-m3.png", "trajectories-sec6-m4.png"):
        assert (tmp_path / f).stat().st_size > 0, f
        assert (tmp_path / f) in rep["files"]
    t = pd.read_csv(tmp_path / "comparison.csv")
    df = pd.read_parquet(tmp_path / "study" / "results")
    assert len(t) == 4 and set(t.strategy) == {"svf", "pursuit"}
    for _, r in t.iterrows():
        g = df[(df.scenario == r.case) & (df.strategy == r.strategy)]
        assert r.n == 5 == len(g)
        assert r.capture_rate == pytest.approx(g.captured.mean())
        assert r.enclosure_rate == pytest.approx(g.enclosed.mean())
        assert r.path_length_mean == pytest.approx(g.path_length_mean.mean())
        assert r.rotation_total == pytest.approx(g.rotation_total.mean())
        assert r.on_ring_max == pytest.approx(g.on_ring_max.mean())
        assert r.ring_gap_std_deg == pytest.approx(g.ring_gap_std_deg.median())
        if r.strategy == "pursuit":
            b = df[(df.scenario == r.case) & (df.strategy == "svf")]
            assert r.p_fisher_enclosure == pytest.approx(fisher_p(
                int(g.enclosed.sum()), 5, int(b.enclosed.sum()), 5))
    md = (tmp_path / "comparison.md").read_text()
    assert "6.3 even ring with few robots (m = 3, 4): not measurable" in md and "| sec6-m4 | pursuit | 5 |" in md
    again = compare(spec, tmp_path, workers=0, trajectories=False)   # resumes: nothing to run
    assert again["study"].ran == 0 and again["study"].present == 20


def test_the_trajectory_runs_are_recorded_once_and_kept_in_the_study(tmp_path, monkeypatch):
    """Issue 25: the trajectory figure simulated its 63 runs again on every report. They are
    simulated once, kept in OUT/study/trajectories, and a report drawn again loads them: the
    same picture, and the kept run is the lone run of seed 0."""
    from swarmhunt import simulate
    from swarmhunt.engine import run as engine_run
    from swarmhunt.studies.compare import TRAJECTORY_RUNS, trajectory_runs
    from swarmhunt.studies.spec import validate_study_spec

    spec = dict(name="tiny", scenarios=["sec6-m3"], strategies=["svf", "pursuit"], seeds=2,
                periods=30, stop_on_capture=False, record=True)
    compare(spec, tmp_path, workers=0)
    kept = tmp_path / "study" / TRAJECTORY_RUNS
    assert len([d for d in kept.iterdir() if (d / "run.npz").is_file()]) == 2
    png = (tmp_path / "trajectories-sec6-m3.png").read_bytes()

    def no_simulation(*a, **k):
        raise AssertionError("simulated again")

    monkeypatch.setattr(engine_run, "simulate", no_simulation)
    again = compare(spec, tmp_path, workers=0)          # resumes: no episode, no simulation
    assert again["study"].ran == 0
    assert (tmp_path / "trajectories-sec6-m3.png").read_bytes() == png
    runs = trajectory_runs(validate_study_spec(spec), ["svf", "pursuit"], ["sec6-m3"], kept)
    monkeypatch.undo()
    assert [s for s, _ in runs["sec6-m3"]] == ["svf", "pursuit"]
    lone = simulate("sec6-m3", seed=0, periods=30, strategy="pursuit", stop_on_capture=False)
    kept_run = runs["sec6-m3"][1][1]
    assert set(kept_run.arrays) == {"robot_pose", "prey_pose", "control_mode"} | {
        k for k in lone.arrays if k.startswith("obstacle_")}       # what the figure draws
    for k in kept_run.arrays:
        np.testing.assert_array_equal(kept_run.arrays[k], lone.arrays[k])
    assert kept_run.metrics == lone.metrics


# --- the command line: swarmhunt compare -----------------------------------------------------

TINY_TOML = """name = "tiny"
scenarios = ["sec6-m3", "sec6-m4"]
strategies = ["svf", "pursuit"]
seeds = 3
periods = 30
stop_on_capture = false
record = true
"""
FILES = ("comparison.md", "comparison.csv", "capture_box.png", "enclosure_box.png",
         "success.png")


def _cli(*args):
    from typer.testing import CliRunner

    from swarmhunt.cli.main import app

    res = CliRunner().invoke(app, ["compare", *map(str, args)])
    return res, " ".join(res.output.split())        # rich wraps long lines: join them


@pytest.fixture(scope="module")
def tiny_cli(tmp_path_factory):
    """The command run once on a 12-episode study (2 cases × 2 strategies × 3 seeds)."""
    d = tmp_path_factory.mktemp("compare-cli")
    spec = d / "tiny.toml"
    spec.write_text(TINY_TOML)
    res, out = _cli("--study", spec, "--out", d / "out", "--workers", 0, "--no-trajectories")
    return spec, d / "out", res, out


def test_compare_command_writes_the_report(tiny_cli):
    spec, out, res, text = tiny_cli
    assert res.exit_code == 0, res.output
    assert "12 episodes (0 already present, ran 12 in" in text
    claims = re.findall(r"(6\.\d) .*?: not measurable", text)
    assert claims == [f"6.{i}" for i in range(1, 8)]     # 7 claims; none has its cases here
    for f in FILES:
        assert f"wrote {out / f}" in text and (out / f).stat().st_size > 0, f
    assert not list(out.glob("trajectories*.png"))         # --no-trajectories
    t = pd.read_csv(out / "comparison.csv")
    assert sorted(zip(t.case, t.strategy)) == [("sec6-m3", "pursuit"), ("sec6-m3", "svf"),
                                               ("sec6-m4", "pursuit"), ("sec6-m4", "svf")]
    assert (t.n == 3).all()
    assert "| sec6-m4 | pursuit | 3 |" in (out / "comparison.md").read_text()
    # Again, naming only the rival: svf is added, the spec is the same, nothing runs.
    res, text = _cli("--study", spec, "--out", out, "--workers", 0, "--strategies", "pursuit",
                     "--no-trajectories")
    assert res.exit_code == 0, res.output
    assert "12 episodes (12 already present, ran 0 in" in text


def test_compare_command_seeds_and_strategies(tiny_cli, tmp_path):
    spec = tiny_cli[0]
    res, text = _cli("--study", spec, "--out", tmp_path / "o", "--workers", 0, "--seeds", 2,
                     "--strategies", "pursuit", "--no-trajectories")
    assert res.exit_code == 0, res.output
    assert "8 episodes (0 already present, ran 8 in" in text
    assert (pd.read_csv(tmp_path / "o" / "comparison.csv").n == 2).all()


@pytest.mark.parametrize("args, change, wants", [
    (["--strategies", "svf,teleport"], None,
     ["strategies[1]: strategy.name = 'teleport': unknown strategy; allowed: svf"]),
    (["--strategies", "pursuit:speed_fraction=2"], None,   # names only, no parameters
     ["strategy.name = 'pursuit:speed_fraction=2': unknown strategy"]),
    ([], ("seeds = 3", "seeds = -3"), ["tiny.toml: seeds = -3: a count must be >= 1"]),
    ([], ("periods = 30", "periodz = 30"), ["tiny.toml", "periodz: unknown key; allowed: name"]),
    ([], ("periods = 30", "periods = 0"), ["periods: Input should be greater than or equal to 1"]),
    ([], ('"sec6-m4"', '"sec6-m5"'), ["scenarios[1]: no scenario 'sec6-m5': not a file"]),
    (["--seeds", "0"], None, ["Invalid value for '--seeds'"]),
])
def test_compare_command_bad_input(tiny_cli, tmp_path, args, change, wants):
    """Exit status 2, one message naming the field and the value, and nothing written."""
    spec = tiny_cli[0]
    if change is not None:
        spec = tmp_path / "tiny.toml"
        spec.write_text(TINY_TOML.replace(*change))
    res, text = _cli("--study", spec, "--out", tmp_path / "o", "--workers", 0, *args)
    assert res.exit_code == 2, res.output
    for w in wants:
        assert w in text, text
    assert "Traceback" not in res.output
    assert not (tmp_path / "o").exists()


def test_compare_command_unknown_study_and_changed_spec(tiny_cli, tmp_path):
    res, text = _cli("--study", "no-such-study", "--out", tmp_path / "o")
    assert res.exit_code == 2
    assert "no study 'no-such-study': not a file, and not a built-in (built-ins: " in text
    assert "paper-sec6" in text and not (tmp_path / "o").exists()
    # Fewer seeds into the folder of an earlier run (a folder grows, never shrinks): refused,
    # naming the change.
    spec, out = tiny_cli[:2]
    res, text = _cli("--study", spec, "--out", out, "--workers", 0, "--seeds", 2)
    assert res.exit_code == 2
    assert "holds a different study" in text and "spec.seeds: 3 → 2" in text
    assert "--force" in text                                      # the way out it names ...
    assert len(pd.read_parquet(out / "study" / "results")) == 12   # the old results kept


def test_compare_command_force_reruns_a_changed_study(tiny_cli, tmp_path):
    """... exists: --force deletes the folder's results and runs the changed study."""
    spec = tiny_cli[0]
    args = ["--study", spec, "--out", tmp_path / "o", "--workers", 0, "--no-trajectories"]
    res, text = _cli(*args, "--seeds", 2)
    assert res.exit_code == 0 and "8 episodes (0 already present, ran 8 in" in text, text
    res, text = _cli(*args, "--seeds", 1)
    assert res.exit_code == 2 and "spec.seeds: 2 → 1" in text
    res, text = _cli(*args, "--seeds", 1, "--force")
    assert res.exit_code == 0 and "4 episodes (0 already present, ran 4 in" in text, text
    assert len(pd.read_parquet(tmp_path / "o" / "study" / "results")) == 4
    res, text = _cli(*args, "--seeds", 3)             # more seeds: only the new ones run
    assert res.exit_code == 0 and "12 episodes (4 already present, ran 8 in" in text, text


# --- too few seeds: no verdict where no test could be significant ----------------------------

def test_min_seeds_by_hand():
    from math import comb

    from swarmhunt.studies.compare import best_p, min_seeds

    # Fisher, n vs n, all against none: p = 2 / C(2n, n); 3 seeds: 0.1, 4 seeds: 2/70.
    for n in range(2, 9):
        assert best_p(n, "fisher") == pytest.approx(2 / comb(2 * n, n))
    assert min_seeds("fisher") == 4 and min_seeds("mwu") == 4
    assert min_seeds("fisher", 2) == 5                    # Holm over 2: 2 × 2/70 > 0.05
    # The smallest n for K p-values: K·2/C(2n, n) < 0.05 first holds there.
    for k in (10, 216):
        n = min_seeds("fisher", k)
        assert k * 2 / comb(2 * n, n) < 0.05 <= k * 2 / comb(2 * n - 2, n - 1)


def _rows(n, case_values):
    """A study's rows: n seeds of svf and lp-rule in each case, every episode of a
    (case, strategy) the same but for its ring gap std, which grows with the seed."""
    from swarmhunt.studies.compare import MEAN_COLUMNS, MEDIAN_COLUMNS

    rows = []
    for case, per in case_values.items():
        for strat, (captured, gap) in per.items():
            for seed in range(n):
                r = dict(scenario=case, strategy=strat, seed=seed, period_limit=300,
                         captured=captured, capture_period=100.0 if captured else np.nan,
                         enclosed=True, enclosure_period=50.0)
                r.update({c: 0.0 for c in MEAN_COLUMNS + MEDIAN_COLUMNS})
                r["ring_gap_std_deg"] = gap + 0.01 * seed
                rows.append(r)
    return pd.DataFrame(rows)


@pytest.mark.parametrize("n", [3, 6])
def test_too_few_seeds_instead_of_not_supported(n):
    """Issue 23: `compare --seeds 3` printed 'not supported' where 3 seeds cannot reach
    significance. Below min_seeds the verdict says so; from it on the test decides."""
    from swarmhunt.studies.compare import comparison_table, min_seeds, verdicts

    df = _rows(n, {
        # 6.2: svf always captures, lp-rule never: a clear difference, given enough seeds.
        "paper-sim1": {"svf": (True, 1.0), "lp-rule": (False, 1.0)},
        "sec6-collinear": {"svf": (True, 1.0), "lp-rule": (False, 1.0)},
        # 6.3: svf's ring even (gap std 1°), lp-rule's not (20°): the test decides from 4 on.
        "sec6-m3": {"svf": (True, 1.0), "lp-rule": (True, 20.0)},
        "sec6-m4": {"svf": (True, 1.0), "lp-rule": (True, 20.0)},
    })
    t = comparison_table(df, "svf")
    v = {e["claim"][:3]: e for e in verdicts(t, df)}
    k = int(np.isfinite(t[[c for c in t.columns if c.startswith("holm_")]].to_numpy()).sum())
    need = min_seeds("fisher", k)
    assert need > 3 and min_seeds("mwu") == 4
    if n == 3:
        assert v["6.2"]["verdict"] == f"too few seeds (n < {need})"
        assert v["6.3"]["verdict"] == "too few seeds (n < 4)"
    else:
        assert v["6.3"]["verdict"] == "supported"
        assert v["6.2"]["verdict"] == ("supported" if n >= need
                                       else f"too few seeds (n < {need})")
    assert f"only with ≥ {need} seeds per strategy (here {n})" in v["6.2"]["rule"]
    assert "only with ≥ 4 seeds per strategy" in v["6.3"]["rule"]
    assert v["6.1"]["verdict"] == "not measurable"          # no test: left alone


# --- study summary: grouped by fault set, and a figure that wraps ------------------------------

def _fault_study_rows(strategies=6, fault_sets=20, seeds=3):
    rows = []
    for s in range(strategies):
        for f in range(fault_sets):
            for seed in range(seeds):
                rows.append(dict(scenario="paper-sim1", strategy=f"s{s}", fault_set=f"f{f:02d}",
                                 captured=seed > 0, capture_period=100 + 10 * f + seed,
                                 ring_gap_deg_max=40.0, ring_gap_deg_min=20.0, collisions=0,
                                 min_robot_distance=1.0))
    return pd.DataFrame(rows)


def test_summary_groups_by_fault_set_by_default():
    """Issue 23: the robustness summary pooled every fault set by default."""
    from swarmhunt.studies.summary import summarize

    df = _fault_study_rows(2, 3)
    s = summarize(df)
    assert list(s.columns[:3]) == ["scenario", "strategy", "fault_set"] and len(s) == 6
    assert (s.episodes == 3).all()
    pooled = summarize(df, ["strategy"])                   # named columns: pooled as asked
    assert len(pooled) == 2 and (pooled.episodes == 9).all()
    one = summarize(df[df.fault_set == "f00"])             # one fault set: nothing added
    assert "fault_set" not in one.columns


def test_summary_figure_wraps_instead_of_one_long_strip(tmp_path):
    """`study summary --by strategy,fault_set` on 6 × 20 groups wrote a 16,080 px wide
    strip: now one panel per strategy, at most MAX_BOXES boxes each, width capped."""
    from swarmhunt.studies.summary import MAX_BOXES, MAX_WIDTH, plot_summary

    df = _fault_study_rows()
    fig = plot_summary(df, ["strategy", "fault_set"], tmp_path / "s.png", dpi=120)
    axes = [a for a in fig.axes if a.get_visible()]
    assert [a.get_title() for a in axes] == [f"strategy = s{i}" for i in range(6)]
    assert fig.get_figwidth() <= MAX_WIDTH
    for ax in axes:
        boxes = [p for p in ax.patches if (p.get_gid() or "").startswith("box-")]
        assert len(boxes) == 20 <= MAX_BOXES
        assert [t.get_text() for t in ax.get_xticklabels()] == [f"f{f:02d}" for f in range(20)]
    assert (tmp_path / "s.png").stat().st_size > 0
    # More groups than MAX_BOXES and one key: cut into panels of MAX_BOXES.
    fig = plot_summary(df, ["fault_set"])
    assert len(fig.axes) == 1 and fig.get_figwidth() <= MAX_WIDTH
    many = df.assign(fault_set=[f"g{i % 45}" for i in range(len(df))])
    fig = plot_summary(many, ["fault_set"])
    assert [len(a.get_xticks()) for a in fig.axes] == [20, 20, 5]


# --- the comparison's figures: a grid of cases, a legend, every rate visible -----------------

def test_comparison_figures_are_grids_with_visible_zero_rates(tmp_path):
    """Issue 23: capture_box.png was a 2288 x 462 strip of tiny fonts; success.png showed a
    0% rate as a bare whisker. Now one panel per case in rows of GRID_COLS, and each rate has
    its bar, a dot with the Wilson whiskers and its value written."""
    from swarmhunt.studies import compare as cmp
    from swarmhunt.studies.compare import comparison_table
    from swarmhunt.viz.studies import GRID_COLS, plot_box, plot_success

    assert cmp.plot_box is plot_box and cmp.plot_success is plot_success   # the old names

    df = _rows(4, {c: {"svf": (True, 1.0), "lp-rule": (False, 5.0), "pursuit": (False, 9.0)}
                   for c in ("paper-sim1", "sec6-collinear", "sec6-m3", "sec6-m4", "sec6-m16")})
    fig = plot_box(df, tmp_path / "box.png")
    shown = [a for a in fig.axes if a.get_visible()]
    assert len(shown) == 5 and len(fig.axes) == 6 and GRID_COLS == 3    # 2 rows of 3
    assert fig.get_figwidth() / fig.get_figheight() < 2.0                # not a strip
    assert {t.get_text() for t in shown[0].get_xticklabels()} == {
        "svf (4/4)", "lp-rule (0/4)", "pursuit (0/4)"}
    assert min(t.get_fontsize() for t in shown[0].get_xticklabels()) >= 8
    t = comparison_table(df, "svf")
    fig = plot_success(t, tmp_path / "success.png")
    ax = fig.axes[0]
    values = [x.get_text() for x in ax.texts if x.get_gid() == "capture-value"]
    assert values == ["100%", "0%", "0%"]
    assert [x.get_text() for x in ax.get_yticklabels()] == ["svf", "lp-rule", "pursuit"]
    assert len(fig.legends) == 1
    for f in ("box.png", "success.png"):
        assert (tmp_path / f).stat().st_size > 0
