"""Benchmark of the nonlinear simulations (issue 11): 5 s runs with every part.

A quarter car and a half car with a bilinear blow-off damper, bump stops in
both directions and a tire that may leave the road, over two obstacles: a
round-top road hump, 0.1 m high and 3.7 m long (the UK's standard round-top
hump; The Highways (Road Humps) Regulations 1999 allow 25 to 100 mm of height),
at 30 km/h, and a sharp-edged pothole 0.1 m deep and 0.6 m long at 40 km/h,
in which the wheel drops off the road. 5 s at dt = 1 ms (5001 samples),
solved exactly (matrix exponential per regime, events located by Newton).

Two figures per run, each the median of repeats, as wall-clock time and as
the CPU time of this process (less disturbed by other programs on a busy machine):
  cold  a new car object each time (every regime discretized afresh)
  warm  the same car again (its regimes are kept on the car: a slider that
        moves the speed or the obstacle, not the car's parameters)

    .venv/bin/python benchmarks/bench_09_nonlinear.py
"""

from __future__ import annotations

import os
import statistics
import time

import numpy as np

import suspension
from suspension import HalfCar, QuarterCar, roads
from suspension.parts import BumpStop, Damper
from suspension.roads import TimeProfile

suspension.limit_blas_threads()  # as each lesson's first cell does (README)

DAMPER = Damper(1200.0, 3600.0, knee_velocity=0.25, compression_above_knee=500.0,
                rebound_above_knee=1500.0)
STOP = BumpStop(jounce=0.05, rebound=0.06, stiffness=2.0e5)
PARTS = dict(damper=DAMPER, bump_stop=STOP, tire_lift_off=True)
HUMP = roads.bump(0.1, 3.7)
HUMP_SPEED = 30 / 3.6
POTHOLE_SPEED = 40 / 3.6
LIMITS = {"quarter car": 20.0, "half car": 50.0}


def pothole_at(speed: float, start: float = 1.0, length: float = 0.6, depth: float = 0.1):
    """A sharp-edged hole met at t = start / speed [s], as a time profile with its edges."""
    t0, t1 = start / speed, (start + length) / speed
    return TimeProfile(lambda t: np.where((t >= t0) & (t < t1), -depth, 0.0),
                       breakpoints=(t0, t1), description=f"pothole {depth} m deep")


def runs():
    """``{name: (model family, function of a car -> result)}``."""
    hole = pothole_at(POTHOLE_SPEED)
    return {
        "quarter car, hump": ("quarter car", QuarterCar.seed(),
                              lambda car: car.simulate(HUMP.at_speed(HUMP_SPEED), 5.0, **PARTS)),
        "quarter car, pothole": ("quarter car", QuarterCar.seed(),
                                 lambda car: car.simulate(hole, 5.0, **PARTS)),
        "half car, hump": ("half car", HalfCar.seed(),
                           lambda car: car.simulate(HUMP, speed=HUMP_SPEED, t_end=5.0, **PARTS)),
        "half car, pothole": ("half car", HalfCar.seed(),
                              lambda car: car.simulate(hole, rear=None, t_end=5.0, **PARTS)),
    }


def time_run(car, run, repeats: int, cold: bool) -> tuple[float, float, object]:
    """Median wall-clock and CPU time [ms] of ``run`` and its last result."""
    wall, cpu = [], []
    result = None
    for i in range(repeats):
        # A changed copy that equals the car to 1e-12: nothing is reused from before.
        first = car.parameter_names()[0]
        fresh = car.replace(**{first: getattr(car, first) * (1 + 1e-12 * (i + 1))})
        target = fresh if cold else car
        start, start_cpu = time.perf_counter(), time.process_time()
        result = run(target)
        wall.append((time.perf_counter() - start) * 1e3)
        cpu.append((time.process_time() - start_cpu) * 1e3)
    return statistics.median(wall), statistics.median(cpu), result


def main(repeats: int = 15) -> dict:
    out = {}
    print(f"load average before: {os.getloadavg()[0]:.2f} (1 min), {os.cpu_count()} cores")
    for name, (family, car, run) in runs().items():
        run(car)  # warm: lambdified matrices, the car's regimes
        cold, cold_cpu, res = time_run(car, run, repeats, cold=True)
        warm, warm_cpu, _ = time_run(car, run, repeats, cold=False)
        tires = [p for p in ("tire", "tire_front", "tire_rear") if res.event_times(p, "air").size]
        flight = ", ".join(f"{p} off {res.event_times(p, 'air')[0]:.4f} s" for p in tires)
        limit = LIMITS[family]
        verdict = "OK" if max(cold, warm) < limit else ("OK warm" if warm < limit else "TOO SLOW")
        print(f"{name:<22} cold {cold:6.1f} ms (cpu {cold_cpu:5.1f})   warm {warm:6.1f} ms "
              f"(cpu {warm_cpu:5.1f})   {len(res.events)} events; {flight or 'no lift-off'}   "
              f"limit {limit:.0f} ms: {verdict}")
        out[name] = {"cold_ms": cold, "warm_ms": warm, "cold_cpu_ms": cold_cpu,
                     "warm_cpu_ms": warm_cpu, "events": len(res.events)}
    print(f"load average after: {os.getloadavg()[0]:.2f} (1 min)")
    return out


if __name__ == "__main__":
    main()
