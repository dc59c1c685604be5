#!/usr/bin/env python3
"""What the Python module costs on top of the C++ (run by hand; numbers in docs/results.md).

    PYTHONPATH=build/cli/python /usr/bin/python3 bench/bench_python.py [--robot models/asimo] [--steps 1000000]

1. Loop.step from Python vs the same steps in C++: two loops run the same
   Fig. 6 episode (deterministic, so the same work step for step), one
   stepped from Python, one by sca._reference_steps (n Loop::step calls timed
   in C++); the difference per step is the binding's overhead. Also
   Loop.tick(q) + position_command() from Python (the robot interface, two
   arrays out and one in per step). For reference `sca bench` prints the C++
   control step median (build/cli/sca bench --robot models/asimo).
2. Backend.min_distances for 10,000 random postures vs
   sca._reference_min_distances (the same loop over postures held in C++
   vectors, timed in C++).
3. RSS before/after 1,000,000 Loop.step calls (and 100,000 tick calls).
"""
import argparse
import gc
import json
import os
import statistics
import time

import numpy as np

import sca

FIG6_TARGET = np.array([0.38, -0.25, 1.20])
EPISODE_STEPS = 1200


def rss_kib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return -1


def fresh_loop(robot):
    loop = sca.Loop(robot)
    loop.reset()
    loop.set_target("l_hand", FIG6_TARGET)
    return loop


def step_overhead(robot, repeats):
    py, cpp, tick = [], [], []
    for _ in range(repeats):
        a, b, c = fresh_loop(robot), fresh_loop(robot), fresh_loop(robot)
        step = a.step
        t0 = time.perf_counter()
        for _ in range(EPISODE_STEPS):
            step()
        py.append((time.perf_counter() - t0) / EPISODE_STEPS)
        cpp.append(sca._reference_steps(b, EPISODE_STEPS) / EPISODE_STEPS)
        q = robot.rest_posture.copy()
        t0 = time.perf_counter()
        for _ in range(EPISODE_STEPS):
            c.tick(q)
            q = c.position_command()
        tick.append((time.perf_counter() - t0) / EPISODE_STEPS)
        assert np.array_equal(a.q, b.q) and np.array_equal(a.q, q)
    diffs = [p - c for p, c in zip(py, cpp)]
    return {
        "python_step_us": statistics.median(py) * 1e6,
        "cpp_step_us": statistics.median(cpp) * 1e6,
        "overhead_us": statistics.median(diffs) * 1e6,
        "python_tick_position_command_us": statistics.median(tick) * 1e6,
        "tick_overhead_us": (statistics.median(tick) - statistics.median(cpp)) * 1e6,
    }


def min_distances(robot, n, repeats):
    rng = np.random.default_rng(1)
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    Q = lo + (hi - lo) * rng.random((n, robot.nq))
    b = sca.Backend(robot)
    py, cpp = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        d = b.min_distances(Q)
        py.append(time.perf_counter() - t0)
        ref, seconds = sca._reference_min_distances(b, Q)
        cpp.append(seconds)
        assert np.array_equal(d, ref)
    p, c = statistics.median(py), statistics.median(cpp)
    return {"postures": n, "python_ms": p * 1e3, "cpp_ms": c * 1e3, "ratio": p / c, "per_posture_us": p / n * 1e6}


def memory(robot, steps):
    loop = fresh_loop(robot)
    loop.step(2000)  # warm: every buffer and the target reached
    gc.collect()
    before = rss_kib()
    step = loop.step
    for i in range(steps):
        if i % EPISODE_STEPS == 0:  # keep moving: a new episode every 1200 steps
            loop.reset()
            loop.set_target("l_hand", FIG6_TARGET)
        step()
    gc.collect()
    after = rss_kib()
    q = robot.rest_posture.copy()
    for i in range(steps // 10):
        loop.tick(q)
        q = loop.position_command()
        _ = loop.diagnostics
    gc.collect()
    after_tick = rss_kib()
    return {"steps": steps, "rss_before_kib": before, "rss_after_kib": after,
            "tick_calls": steps // 10, "rss_after_tick_kib": after_tick}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robot", default=os.path.join(os.path.dirname(__file__), "..", "models", "asimo"))
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--postures", type=int, default=10000)
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--json", help="also write the numbers to this file")
    a = ap.parse_args()
    robot = sca.load_robot(a.robot)
    res = {"robot": robot.name, "sca": sca.__version__}
    res["step"] = step_overhead(robot, a.repeats)
    s = res["step"]
    print(f"Loop.step from Python {s['python_step_us']:.3f} us, C++ {s['cpp_step_us']:.3f} us: "
          f"overhead {s['overhead_us']:.3f} us per step (median of {a.repeats} Fig. 6 episodes)")
    print(f"Loop.tick(q) + position_command() from Python {s['python_tick_position_command_us']:.3f} us "
          f"({s['tick_overhead_us']:.3f} us above the C++ step)")
    res["min_distances"] = min_distances(robot, a.postures, a.repeats)
    m = res["min_distances"]
    print(f"min_distances({m['postures']}): Python {m['python_ms']:.3f} ms, C++ {m['cpp_ms']:.3f} ms, "
          f"ratio {m['ratio']:.4f} ({m['per_posture_us']:.3f} us per posture)")
    res["memory"] = memory(robot, a.steps)
    r = res["memory"]
    print(f"RSS {r['rss_before_kib']} KiB before, {r['rss_after_kib']} KiB after {r['steps']} Loop.step calls, "
          f"{r['rss_after_tick_kib']} KiB after {r['tick_calls']} more tick/position_command/diagnostics calls")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=2)


if __name__ == "__main__":
    main()
