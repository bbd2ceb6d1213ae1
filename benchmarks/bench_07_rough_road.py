"""Benchmarks of lesson 07: a 100 s random-road ride of the half car, and the explorer.

1. The speed rule: a 100 s ride of the report's half car over an ISO 8608
   class C road at 25 m/s, dt = 1 ms (100 001 samples), with the comfort
   figures (Wk-weighted RMS and its comfort reaction, dynamic tire loads,
   working space); road generation included. Median of several runs.
2. One move of ``RoughRoadExplorer``: every control across its range.

    .venv/bin/python benchmarks/bench_06_rough_road.py

NumPy's OpenBLAS starts one thread per core for small matrix products; on a
machine whose cores are busy with other work this can make the simulation
several times slower. ``OPENBLAS_NUM_THREADS=1`` before the run avoids it.
"""

from __future__ import annotations

import os
import statistics
import time

import numpy as np

from common import time_updates
from suspension import HalfCar, ride, roads
from suspension.explorers.rough_road import RoughRoadExplorer


def ride_100s(car: HalfCar, seed: int, speed: float = 25.0, dt: float = 1e-3) -> dict:
    """Simulate the ride and compute its comfort figures (what is timed)."""
    t_end = 100.0
    road = roads.iso8608("C", speed * t_end + 1.0, dx=0.05, seed=seed)
    res = car.simulate(road.at_speed(speed), speed=speed, t_end=t_end, dt=dt)
    a_w = ride.weighted_rms(res["body_acceleration"], 1.0 / dt, "k", skip=2.0)
    static = car.static_equilibrium()  # the static wheel loads, from K q = G g
    front, rear = static["tire_force_front"], static["tire_force_rear"]
    return {"a_w": a_w, "reaction": ride.comfort_label(a_w),
            "tire_front": ride.dynamic_tire_load(res["tire_force_front"], front),
            "tire_rear": ride.dynamic_tire_load(res["tire_force_rear"], rear),
            "travel_front": ride.working_space(res["suspension_deflection_front"]),
            "travel_rear": ride.working_space(res["suspension_deflection_rear"])}


def time_ride(repeats: int = 5, dt: float = 1e-3) -> float:
    car = HalfCar.seed()
    ride_100s(car, seed=99, dt=dt)  # warm the derivation and lambdify caches
    times = []
    for seed in range(repeats):
        start = time.perf_counter()
        figures = ride_100s(car, seed, dt=dt)
        times.append(time.perf_counter() - start)
    median = statistics.median(times) * 1e3
    print(f"{f'06 100 s ride, dt {dt * 1e3:g} ms':<28} median {median:6.1f} ms   max "
          f"{max(times) * 1e3:6.1f} ms   ({repeats} rides; OPENBLAS_NUM_THREADS="
          f"{os.environ.get('OPENBLAS_NUM_THREADS', 'unset')})")
    print(f"{'':<28} last ride: a_w = {figures['a_w']:.2f} m/s^2 ({figures['reaction']}), "
          f"tire load {figures['tire_front']:.2f}/{figures['tire_rear']:.2f}, "
          f"peak travel {1e3 * figures['travel_front'].peak:.0f}/"
          f"{1e3 * figures['travel_rear'].peak:.0f} mm")
    return median


def moves(explorer, per_control: int = 6) -> list[dict]:
    """Positions from one end to the other of every control in turn."""
    out = []
    for name, control in explorer.controls.items():
        if hasattr(control, "options"):
            out += [{name: option} for option in control.options]
        else:
            values = np.linspace(control.min, control.max, per_control)
            out += [{name: type(control.value)(v)} for v in values]
    return out


def main() -> dict:
    ride_ms = time_ride()
    time_ride(dt=2e-3)  # half the samples; the figures change by < 1 %
    explorer = RoughRoadExplorer()
    stats = time_updates("06 rough-road explorer", explorer, moves(explorer), repeats=3)
    return {"ride_ms": ride_ms} | stats


if __name__ == "__main__":
    main()
