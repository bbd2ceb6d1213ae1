"""Benchmark of lesson 09's explorer: one move of NonlinearExplorer.

Replays what a student does: for each obstacle (the round-top hump, the
pothole, the step) and two dampers (2:1, and 2:1 with blow-off), drags of the
size and speed sliders across their whole ranges in slider steps (0.005 m,
1 km/h), with the bump stops and the one-sided tire of the start state; then
every damper, bump-stop and tire choice. Each update simulates the quarter car
with its nonlinear parts over 2.5 s (QuarterCar.simulate with damper,
bump_stop and tire_lift_off), the linear car beside it, and redraws the reused
figure; the moves that change an axis range include its full redraw.
Prints the median and 90th percentile against the 50 ms limit.

    .venv/bin/python benchmarks/bench_09_explorer.py
"""

from __future__ import annotations

import numpy as np

from common import time_updates
from suspension.explorers.nonlinear import OBSTACLES, TIRES, NonlinearExplorer


def moves(explorer) -> list[dict]:
    """Slider drags for every obstacle and two dampers, then every choice."""
    out = []
    drags = {name: np.arange(control.min, control.max + 0.5 * control.step, control.step)
             for name, control in explorer.controls.items() if name in ("size", "speed")}
    for obstacle in OBSTACLES.values():
        for damper in ("2:1", "2:1 blow-off"):
            for name, values in drags.items():
                if obstacle == "step" and name == "speed":
                    continue  # grayed out: a step is met all at once
                out += [{"obstacle": obstacle, "damper": damper, name: float(v)} for v in values]
    out += [{"damper": damper} for damper in explorer.dampers]
    out += [{"stops": stop} for stop in explorer.stops]
    out += [{"tire": tire} for tire in TIRES]
    return out


def main() -> dict:
    explorer = NonlinearExplorer()
    stats = time_updates("09 nonlinear explorer", explorer, moves(explorer), repeats=1)
    print(f"full redraws (new axis limits): {explorer.full_redraws} of {stats['n']} updates")
    verdict = "OK" if stats["median_ms"] < 50 else "TOO SLOW"
    print(f"median {stats['median_ms']:.1f} ms against the 50 ms limit: {verdict}")
    return stats


if __name__ == "__main__":
    main()
