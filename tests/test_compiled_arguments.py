"""No compiled helper takes more than eight arguments (issue 20): what travels together goes
as one tuple (a pose, a plan, a point, the kinematic limits, the obstacles' ``geo``) or one of
the bundles of engine/state.py. The scan reads the sources (no import, no compile): every
function decorated with a ``*jit`` or an ``overload`` decorator under src/swarmhunt."""

import ast
from pathlib import Path

SRC = Path(__file__).parent.parent / "src" / "swarmhunt"
MAX_ARGS = 8

# Left with more, and why. The engine's kernels take the four compile-time switches (kind,
# obstacles, faults, grid_on) as arguments of their own: Numba prunes the code of a None
# switch only when the None is an argument (its dead-branch pruning runs before typing, on
# arguments); passed as one tuple, the switches' code was compiled into every kernel
# (paper-sim1's first compile: 91 functions and 120 compilations instead of 65 and 86, 75.8 s
# instead of 40.4 s on a loaded 2-core machine; docs/performance.md). Their other arguments
# are the bundles themselves (world index, WorldState, Geometry, Config, Records, Control;
# _periods the Scratch its caller holds), which a parallel loop cannot take nested in a tuple.
ALLOWED = {
    ("engine/loop.py", "run_world"): 10,
    ("engine/loop.py", "_periods"): 11,
    ("engine/loop.py", "run_batch_parallel"): 9,
    ("engine/loop.py", "run_batch_serial"): 9,
}


def _compiled(tree):
    for n in ast.walk(tree):
        if isinstance(n, ast.FunctionDef) and any(
                "jit" in ast.unparse(d) or "overload" in ast.unparse(d)
                for d in n.decorator_list):
            yield n


def _count(fn):
    a = fn.args
    return len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + bool(a.vararg) + \
        bool(a.kwarg)


def _scan():
    out = {}
    for p in sorted(SRC.rglob("*.py")):
        for fn in _compiled(ast.parse(p.read_text(encoding="utf-8"))):
            out[(p.relative_to(SRC).as_posix(), fn.name)] = _count(fn)
    return out


def test_no_compiled_function_takes_more_than_eight_arguments():
    found = _scan()
    assert len(found) > 100                      # the scan sees the kernels
    over = {k: n for k, n in found.items() if n > MAX_ARGS and k not in ALLOWED}
    assert not over, f"compiled functions with more than {MAX_ARGS} arguments: {over}"


def test_the_allow_list_is_current():
    found = _scan()
    assert {k: found.get(k) for k in ALLOWED} == ALLOWED
