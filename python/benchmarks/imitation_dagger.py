"""The `imitation` library's SimpleDAggerTrainer on train_speed.py's CartPole protocol.

    python benchmarks/imitation_dagger.py [--runs 3]

Run it with a Python where `pip install imitation` works (it pins gymnasium 0.29 and needs
torch and stable-baselines3; it does not install beside dagger_lab's gymnasium >= 1.0):
DAgger for 8 rounds of 500 expert-labelled timesteps, its default learner (behaviour cloning
of an MLP, 4 epochs a round), each round's policy scored on 20 test episodes and picked on 10
validation ones, as train_speed.py does for dagger_lab.train and the plain loop. Its expert
must be a stable-baselines3 policy (a plain callable is refused, its issue #693), so the
linear controller is wrapped in one.
"""

import argparse
import statistics
import tempfile
import time

import gymnasium as gym
import numpy as np
import torch as th
from imitation.algorithms import bc
from imitation.algorithms.dagger import SimpleDAggerTrainer
from imitation.data.wrappers import RolloutInfoWrapper
from imitation.util import logger as imitation_logger
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.vec_env import DummyVecEnv

GAINS = [0.5, 1.0, 20.0, 3.0]
ROUNDS, POINTS, VALIDATION, TEST = 8, 500, 10, 20


class LinearExpert(BasePolicy):
    """train_speed.py's CartPole controller as the policy class imitation asks for."""

    def _predict(self, observation, deterministic=False):
        return (observation @ th.tensor(GAINS, dtype=observation.dtype) > 0).long()


def score(policy, env, seeds):
    total = []
    for s in seeds:
        obs, _ = env.reset(seed=int(s))
        ret, done = 0.0, False
        while not done:
            action, _ = policy.predict(obs, deterministic=True)
            obs, r, term, trunc, _ = env.step(int(action))
            ret, done = ret + r, term or trunc
        total.append(ret)
    return float(np.mean(total))


def run(seed=1):
    rng = np.random.default_rng(seed)
    venv = DummyVecEnv([lambda: RolloutInfoWrapper(gym.make("CartPole-v1"))])
    venv.seed(seed)
    expert = LinearExpert(venv.observation_space, venv.action_space)
    quiet = imitation_logger.configure(format_strs=[])  # no tables on stdout
    learner = bc.BC(observation_space=venv.observation_space, action_space=venv.action_space, rng=rng, custom_logger=quiet)
    env = gym.make("CartPole-v1")
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as scratch:
        trainer = SimpleDAggerTrainer(venv=venv, scratch_dir=scratch, expert_policy=expert, bc_trainer=learner, rng=rng, custom_logger=quiet)
        best = (-np.inf, 0.0)
        for _ in range(ROUNDS):  # one round of at least POINTS timesteps a call
            trainer.train(POINTS, rollout_round_min_episodes=1, rollout_round_min_timesteps=POINTS, bc_train_kwargs={"progress_bar": False})
            validation = score(trainer.policy, env, range(10_000, 10_000 + VALIDATION))
            test = score(trainer.policy, env, range(20_000, 20_000 + TEST))
            if validation > best[0]:
                best = (validation, test)
    return time.perf_counter() - started, best[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    runs = [run() for _ in range(args.runs)]
    seconds = statistics.median(t for t, _ in runs)
    print("| env | imitation SimpleDAggerTrainer s | score |\n|---|---|---|")
    print(f"| CartPole-v1 | {seconds:.2f} | {runs[0][1]:.1f} |")


if __name__ == "__main__":
    main()
