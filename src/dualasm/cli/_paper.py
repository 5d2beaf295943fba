"""``dualasm bench paper``: the paper's sweep, run where it is told, and its tables."""

from __future__ import annotations

from pathlib import Path


def run_paper(config, console) -> None:
    """The paper's sweep (``dualasm bench paper``): the cells still to run, run; the tables written."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from ..bench import (
        PaperCells,
        PaperSizes,
        Results,
        machine_report,
        run_sweep,
        threads_per_worker,
        write_paper,
    )

    out = Path(config.out)
    store = out / "paper-cells.jsonl"
    if config.restart and store.exists():
        store.unlink()
    sizes = PaperSizes.of(config.runs, config.quick)
    cells = PaperCells.build(sizes)
    results = Results(store)
    every = cells.all()
    keys = {c.key for c in every}
    todo = len(keys - set(results.done))
    where = f"on the Ray cluster at {config.ray}" if config.ray else f"in {config.workers} local process(es)"
    console.print(f"paper: {len(keys)} plans, {todo} to run {where} ({len(keys) - todo} already in {store})")
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, console=console) as bar:
        job = bar.add_task("plans", total=todo)

        def done(cell, result) -> None:
            p = cell.params
            bar.update(job, advance=1, description=f"{p['task']} seed {p['seed']}: {result['status']}")

        run_sweep(every, results, workers=config.workers, ray_address=config.ray, progress=done)
    if config.ray:
        how = f"Plans ran as Ray tasks on the cluster at {config.ray}, one kernel thread each."
    else:
        threads = threads_per_worker(config.workers)
        how = f"Plans ran {config.workers} at a time in local processes, {threads} kernel thread(s) each."
    command = f"dualasm bench paper {'--quick' if config.quick else f'--runs {config.runs}'}"
    how += f" Made by `{command}`; {sizes.runs} seed(s) per setting."
    written = write_paper(cells, results, out, machine_report(), how)
    console.print("wrote " + ", ".join(str(p) for p in written))
