"""dagger_lab.train against the plain Python + scikit-learn DAgger loop, on the same protocol.

    python benchmarks/train_speed.py [--runs 3] [--envs CartPole-v1,MountainCar-v0,platformer]

Each env: DAgger (beta = I(i=1)) for ITERATIONS iterations of POINTS labelled states, every
iteration's policy scored on TEST fresh episodes and picked on VALIDATION ones; the expert a
hand-written controller (the platformer's: the lab's planner). The plain loop is what a user
writes without the lab: gymnasium for the episodes, scikit-learn's SGDClassifier (hinge loss:
a linear SVM, as the lab's learner) refitted on the aggregate, its ``predict`` at each step.
Prints a table of medians over ``--runs`` (wall seconds, returned policy's test score) and the
ratio; ``--json`` writes the rows too.
"""

import argparse
import json
import statistics
import time

import gymnasium as gym
import numpy as np
from scipy import sparse
from sklearn.base import clone
from sklearn.linear_model import SGDClassifier

import dagger_lab

ITERATIONS, POINTS, VALIDATION, TEST = 8, 500, 10, 20


def cartpole_expert(obs):
    """Pushes the cart under the pole: a linear controller of the four state values."""
    return int(np.dot([0.5, 1.0, 20.0, 3.0], obs) > 0)


def mountaincar_expert(obs):
    """Pumps energy: pushes the way the car is moving."""
    return 2 if obs[1] >= 0 else 0


class Platformer:
    """The lab's platformer (the framework's game) with its planner; short stages."""

    id = "dagger_lab/Platformer-v0"
    kwargs = {"time_limit": 20, "observation": "sparse"}

    @staticmethod
    def expert(obs, env):
        return env.unwrapped.expert_action()


SETUPS = {
    "CartPole-v1": (cartpole_expert, {}),
    "MountainCar-v0": (mountaincar_expert, {}),
    "platformer": (Platformer.expert, Platformer.kwargs),
}


def env_id(name):
    return Platformer.id if name == "platformer" else name


class Buttons:
    """One scikit-learn SVM per button; a button always the same in the data is a constant."""

    def __init__(self, svm, x, y):
        self.parts = [
            int(y[0, k]) if len(np.unique(y[:, k])) == 1 else clone(svm).fit(x, y[:, k])
            for k in range(y.shape[1])
        ]

    def predict(self, x):
        return [[p if isinstance(p, int) else int(p.predict(x)[0]) for p in self.parts]]


def plain_loop(name, seed=1):
    """DAgger written by hand with gymnasium and scikit-learn: (seconds, returned score)."""
    expert, kwargs = SETUPS[name]
    env = gym.make(env_id(name), **kwargs)
    reads_env = name == "platformer"
    n_obs = env.observation_space.feature_space.n if reads_env else None

    def row(obs):
        if reads_env:  # the indices set, as a sparse row (as examples/dagger_sklearn.py)
            ones = np.ones(len(obs))
            return sparse.csr_matrix((ones, (np.zeros(len(obs), dtype=int), obs)), shape=(1, n_obs))
        return np.asarray(obs, dtype=np.float32)[None, :]

    def label(obs):
        return expert(obs, env) if reads_env else int(expert(obs))

    def act(model, obs):
        if model is None:
            return expert(obs, env) if reads_env else expert(obs)
        a = model.predict(row(obs))[0]
        return np.asarray(a, dtype=np.int8) if reads_env else int(a)

    def score(model, seeds):
        total = []
        for s in seeds:
            obs, _ = env.reset(seed=int(s))
            ret, done = 0.0, False
            while not done:
                obs, r, term, trunc, _ = env.step(act(model, obs))
                ret, done = ret + r, term or trunc
            total.append(ret)
        return float(np.mean(total))

    started = time.perf_counter()
    xs, ys, model, best = [], [], None, (-np.inf, 0.0)
    rng = np.random.default_rng(seed)
    for i in range(ITERATIONS):
        got = 0
        while got < POINTS:
            obs, _ = env.reset(seed=int(rng.integers(2**31)))
            done = False
            while not done and got < POINTS:
                xs.append(row(obs))
                ys.append(label(obs))
                got += 1
                obs, _, term, trunc, _ = env.step(act(model if i > 0 else None, obs))
                done = term or trunc
        x, y = (sparse.vstack(xs).tocsr() if reads_env else np.vstack(xs)), np.array(ys)
        svm = SGDClassifier(loss="hinge", alpha=1e-4, max_iter=100, random_state=seed)
        # One linear SVM per button, as the lab's learner (a button the data always hold the
        # same way is a constant).
        model = Buttons(svm, x, y) if reads_env else svm.fit(x, y)
        validation = score(model, range(10_000, 10_000 + VALIDATION))
        test = score(model, range(20_000, 20_000 + TEST))
        if validation > best[0]:
            best = (validation, test)
    return time.perf_counter() - started, best[1]


def lab(name, seed=1):
    """The same protocol through dagger_lab.train: (seconds, returned score)."""
    expert, kwargs = SETUPS[name]
    started = time.perf_counter()
    result = dagger_lab.train(
        env_id(name), expert, ["dagger"], iterations=ITERATIONS, points=POINTS,
        validation=VALIDATION, test=TEST, seeds=[seed], env_kwargs=kwargs,
    )  # fmt: skip
    run = result.runs[0]
    return time.perf_counter() - started, float(run.iterations["mean"][run.selected_iteration - 1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--envs", default="CartPole-v1,MountainCar-v0,platformer")
    parser.add_argument("--json")
    args = parser.parse_args()
    rows = []
    print("| env | dagger_lab.train s | score | plain loop s | score | speed-up |")
    print("|---|---|---|---|---|---|")
    for name in args.envs.split(","):
        ours, theirs = [], []
        for _ in range(args.runs):  # in turns, so that a noisy machine hits both alike
            ours.append(lab(name))
            theirs.append(plain_loop(name))
        t_ours = statistics.median(t for t, _ in ours)
        t_theirs = statistics.median(t for t, _ in theirs)
        row = {
            "env": name, "lab_seconds": t_ours, "lab_score": ours[0][1],
            "plain_seconds": t_theirs, "plain_score": theirs[0][1], "speedup": t_theirs / t_ours,
        }  # fmt: skip
        rows.append(row)
        print(
            f"| {name} | {t_ours:.2f} | {row['lab_score']:.1f} | {t_theirs:.2f} | "
            f"{row['plain_score']:.1f} | {row['speedup']:.1f}x |"
        )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
