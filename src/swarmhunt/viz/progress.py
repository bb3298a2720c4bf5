"""A progress bar for the engine's callbacks: the engine reports ``progress(done, total)``
and never draws; a caller renders it with :func:`progress_bar`."""

from __future__ import annotations

from contextlib import contextmanager


@contextmanager
def progress_bar(label: str, total: int, unit: str = "periods"):
    """A rich bar on stderr, yielding the ``progress(done, total)`` callback to pass on:

        with progress_bar("paper-sim1: 1,000 worlds", 300) as cb:
            swarmhunt.simulate_batch("paper-sim1", range(1000), periods=300, progress=cb)

    label: shown as written (rich markup in it is escaped); total: the count at the end
    (≥ 0); unit: the word after the count. The bar is removed when the block ends."""
    from rich.console import Console
    from rich.markup import escape
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn,
                               TimeRemainingColumn)

    bar = Progress("[progress.description]{task.description}", BarColumn(),
                   MofNCompleteColumn(), escape(unit), TimeElapsedColumn(),
                   TimeRemainingColumn(), console=Console(stderr=True), transient=True)
    task = bar.add_task(escape(label), total=total)
    with bar:
        yield lambda done, total_=total: bar.update(task, completed=done, total=total_)
