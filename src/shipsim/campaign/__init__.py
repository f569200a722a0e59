"""Fast-time campaigns: many runs of one scenario with child seeds, and their success criterion."""

from __future__ import annotations

from collections.abc import Sequence

from rich.progress import BarColumn, Progress, TaskID, TextColumn, TimeElapsedColumn

from shipsim.results import RunResult
from shipsim.scenario import Scenario


def run_seeds(scenario: Scenario, runs: int, seed: int | None = None) -> list[int]:
    """Seeds of a campaign: the first run's seed (the scenario's unless given), then +1, +2, ..."""
    first = scenario.seed if seed is None else int(seed)
    return [first + i for i in range(runs)]


def run_many(
    scenario: Scenario, runs: int = 1, seed: int | None = None, progress: bool = False
) -> list[RunResult]:
    """Run ``scenario`` ``runs`` times with seeds ``seed, seed+1, ...``; a progress bar on stderr if asked."""
    from shipsim.run import run_scenario

    seeds = run_seeds(scenario, runs, seed)
    if not progress:
        return [run_scenario(scenario, seed=s) for s in seeds]
    results: list[RunResult] = []
    with Progress(
        TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("{task.percentage:>5.1f}%"),
        TimeElapsedColumn(), transient=True,
    ) as bar:
        for i, s in enumerate(seeds):
            task = bar.add_task(f"{scenario.name} run {i + 1}/{len(seeds)}", total=1.0)

            def report(fraction: float, task: TaskID = task) -> None:
                bar.update(task, completed=fraction)

            results.append(run_scenario(scenario, seed=s, progress=report))
            bar.update(task, completed=1.0)
    return results


def campaign_success(results: Sequence[RunResult]) -> bool:
    """Monograph success (eq. 5.1-5.2, §6.2.1): every run reached the final waypoint and the mean over the
    runs of the mean |cross-track error| is below half the beam."""
    if not results:
        return False
    if not all(bool(r.metrics.get("reached_final")) for r in results):
        return False
    beam = float(results[0].metrics.get("beam", float("nan")))
    ctes = [float(r.metrics["cte_mean"]) for r in results]
    return sum(ctes) / len(ctes) < beam / 2.0
