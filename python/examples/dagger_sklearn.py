"""DAgger from Python: dagger-lab's platformer, its planner as the expert, and scikit-learn's
SGDClassifier (a linear SVM per button, as the paper's learner) as the policy.

    python examples/dagger_sklearn.py [iterations] [stages per iteration]

Iteration 1 trains on the planner's own play; each later one plays the last policy, asks the
planner for the buttons in every state it reached, adds them to the data and refits. Every
iteration's policy is scored by the distance it travels on the same test stages.
"""

import sys

import gymnasium as gym
import numpy as np
from scipy import sparse
from sklearn.linear_model import SGDClassifier

import dagger_lab  # registers dagger_lab/Platformer-v0

FEATURES = dagger_lab.PlatformerEnv().observation_space.n


class Buttons:
    """One linear SVM per button (a button always the same in the data is a constant)."""

    def __init__(self, rows, labels):
        x = sparse.vstack(rows).tocsr()
        labels = np.array(labels)
        self.parts = []
        for k in range(4):
            y = labels[:, k]
            if len(np.unique(y)) == 1:
                self.parts.append(int(y[0]))
            else:
                svm = SGDClassifier(loss="hinge", alpha=1e-4, max_iter=20, tol=None, random_state=k)
                self.parts.append(svm.fit(x, y))

    def __call__(self, row):
        return np.array(
            [p if isinstance(p, int) else int(p.predict(row)[0]) for p in self.parts], dtype=np.int8
        )


def as_row(indices):
    """A sparse feature row from the indices of the set features."""
    return sparse.csr_matrix(
        (np.ones(len(indices)), (np.zeros(len(indices), dtype=int), indices)), shape=(1, FEATURES)
    )


def play(env, seed, policy=None, record=None):
    """Plays the stage of `seed` with `policy` (the planner if None); returns the distance.
    With `record`, appends every state's features and the planner's buttons there."""
    obs, info = env.reset(seed=seed)
    while True:
        expert = env.unwrapped.expert_action()
        row = as_row(obs)
        if record is not None:
            record[0].append(row)
            record[1].append(expert)
        action = expert if policy is None else policy(row)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return info["distance"]


def main():
    iterations = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    stages = int(sys.argv[2]) if len(sys.argv) > 2 else 4
    env = gym.make("dagger_lab/Platformer-v0", difficulty=1, observation="sparse")
    test_seeds = range(10_000, 10_008)
    data = ([], [])
    policy = None
    print(f"planner on the test stages: {np.mean([play(env, s) for s in test_seeds]):.0f}")
    for i in range(1, iterations + 1):
        for k in range(stages):
            play(env, 1_000 * i + k, policy, record=data)
        policy = Buttons(*data)
        distance = np.mean([play(env, s, policy) for s in test_seeds])
        print(f"DAgger iteration {i}: {len(data[1])} labelled states, distance {distance:.0f}")


if __name__ == "__main__":
    main()
