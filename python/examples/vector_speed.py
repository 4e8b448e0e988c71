"""Decisions a second: the single platformer env (dense observations) against PlatformerVec(n),
random buttons, median of 5 runs of 2,000 decisions each.

    python examples/vector_speed.py [n ...]
"""

import statistics
import sys
import time

import gymnasium as gym
import numpy as np

import dagger_lab
from dagger_lab.vector import PlatformerVec

DECISIONS = 2_000


def single():
    env = gym.make("dagger_lab/Platformer-v0").unwrapped
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 2, size=(DECISIONS, 4))
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return DECISIONS / (time.perf_counter() - start)


def vector(n):
    games = PlatformerVec(n)
    games.reset(seed=0)
    rng = np.random.default_rng(0)
    steps = DECISIONS // n
    actions = rng.integers(0, 2, size=(steps, n, 4)).astype(np.uint8)
    start = time.perf_counter()
    for a in actions:
        games.step(a)
    return steps * n / (time.perf_counter() - start)


def main():
    sizes = [int(a) for a in sys.argv[1:]] or [1, 2, 4, 8]
    base = statistics.median(single() for _ in range(5))
    print(f"{'env':>16}  decisions/s  vs single")
    print(f"{'PlatformerEnv':>16}  {base:11.0f}  {1.0:8.2f}")
    for n in sizes:
        rate = statistics.median(vector(n) for _ in range(5))
        print(f"{f'PlatformerVec({n})':>16}  {rate:11.0f}  {rate / base:8.2f}")


if __name__ == "__main__":
    main()
