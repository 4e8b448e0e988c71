"""dagger_lab.train on one env against the same env as a gymnasium AsyncVectorEnv.

    python benchmarks/vector_env_speed.py [--runs 3] [--envs 4] [--wait 0.002]

The env is a walk on a line (the test suite's), each step taking ``--wait`` seconds of its own:
``sleep`` (an env that waits on something outside Python: a simulator's process, a device)
and ``spin`` (one that computes, holding a core). DAgger, 3 iterations of 300 labelled states,
scored on 20 test and picked on 10 validation episodes. With the vector env the episodes on
its ``--envs`` sub-envs step together, each sub-env in a process of its own. Prints the
medians over ``--runs`` (in turns) and the ratio, and checks that both give the same scores.
"""

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np
from gymnasium import spaces

import dagger_lab


class SlowLine(gym.Env):
    """A walk on a line: start in -5..5, 20 steps, reward 1 a step at 0; a step takes ``wait``
    seconds (slept, or spun on a core)."""

    def __init__(self, wait=0.002, spin=False):
        self.wait, self.spin = wait, spin
        self.action_space = spaces.Discrete(3, start=-1)
        self.observation_space = spaces.Box(-10, 10, shape=(1,), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.steps = float(self.np_random.integers(-5, 6)), 0
        return np.array([self.x], dtype=np.float32), {}

    def step(self, action):
        if self.spin:
            end = time.perf_counter() + self.wait
            while time.perf_counter() < end:
                pass
        else:
            time.sleep(self.wait)
        self.x = float(np.clip(self.x + int(action) + self.np_random.choice([-1, 0, 0, 0, 1]), -10, 10))
        self.steps += 1
        return np.array([self.x], dtype=np.float32), float(abs(self.x) < 0.5), False, self.steps >= 20, {}


def expert(obs):
    return -int(np.sign(obs[0]))


def timed(env):
    start = time.perf_counter()
    result = dagger_lab.train(env, expert, ["dagger"], iterations=3, points=300, test=20, validation=10)
    return time.perf_counter() - start, result.runs[0].iterations["scores"].tolist()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--envs", type=int, default=4)
    parser.add_argument("--wait", type=float, default=0.002)
    args = parser.parse_args()
    print(f"| step ({args.wait * 1000:g} ms) | one env | AsyncVectorEnv of {args.envs} | ratio | same scores |")
    print("|---|---|---|---|---|")
    for spin in [False, True]:
        make = lambda: SlowLine(args.wait, spin)  # noqa: E731
        single, vector, same = [], [], True
        for _ in range(args.runs):
            seconds, scores = timed(make)
            single.append(seconds)
            venv = gym.vector.AsyncVectorEnv([make] * args.envs)
            try:
                seconds, vector_scores = timed(venv)
            finally:
                venv.close()
            vector.append(seconds)
            same = same and vector_scores == scores
        a, b = statistics.median(single), statistics.median(vector)
        print(f"| {'spin' if spin else 'sleep'} | {a:.2f} s | {b:.2f} s | {a / b:.1f}x | {same} |")


if __name__ == "__main__":
    main()
