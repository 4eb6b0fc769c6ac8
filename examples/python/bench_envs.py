"""Environment steps a second: one env from a Python loop, the native vector env on 1 and on 2
threads, against the Rust-only rate of the same simulation, all measured in this one process.

    python examples/python/bench_envs.py [--seconds 20]

The environment is wlv/Level-v0 (learn-level: terrain 2 at 1.0 m/s with the robot's sensors
and AHRS; a step is 10 control periods of 1 ms, each one physics step). The Rust-only rate is the
same scenario and variant stepped in Rust (`wlv.Simulation.step(n)`, no Python between
steps): its physics steps a second over 10. The actions are zero (the controller alone), so every
figure times the same simulation. docs/benchmarks.md has the figures.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import wlv


def rust_only(seconds: float) -> float:
    """Env steps (10 physics steps) a second of a simulation stepped in Rust, no Python
    between its steps (`Simulation.step(n)`)."""
    scenario = wlv.load("learn-level", variant="attitude")
    done, wall = 0, 0.0
    while wall < seconds:
        sim = wlv.Simulation(scenario, "attitude")
        start = time.perf_counter()
        sim.step(5000)  # the scenario's 5 s
        wall += time.perf_counter() - start
        done += 5000 // 10
    return done / wall


def single(seconds: float) -> float:
    env = gym.make("wlv/Level-v0")
    env.reset(seed=0)
    a = np.zeros(env.action_space.shape, dtype=np.float32)
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        _, _, term, trunc, _ = env.step(a)
        n += 1
        if term or trunc:
            env.reset()
    return n / (time.perf_counter() - start)


def vector(seconds: float, num_envs: int, threads: int) -> float:
    venv = wlv.envs.WlvVectorEnv(num_envs, threads=threads)
    venv.reset(seed=0)
    a = np.zeros((num_envs, venv.single_action_space.shape[0]), dtype=np.float32)
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        venv.step(a)
        n += num_envs
    return n / (time.perf_counter() - start)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=20.0, help="per measurement")
    ap.add_argument("--envs", type=int, default=16)
    args = ap.parse_args()
    rust = rust_only(args.seconds)
    one = single(args.seconds)
    v1 = vector(args.seconds, args.envs, 1)
    v2 = vector(args.seconds, args.envs, 2)
    print(f"Rust-only run loop (1 core):            {rust:8.0f} env steps/s")
    print(f"one env, Python loop (1 core):          {one:8.0f} env steps/s  ({100 * one / rust:.0f} % of Rust-only)")
    print(f"vector env, {args.envs} envs, 1 thread:        {v1:8.0f} env steps/s  ({100 * v1 / rust:.0f} % of Rust-only)")
    print(f"vector env, {args.envs} envs, 2 threads:       {v2:8.0f} env steps/s  ({v2 / 2:.0f} a core; {v2 / v1:.2f}x 1 thread)")


if __name__ == "__main__":
    main()
