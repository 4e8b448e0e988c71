"""dagger-lab's simulators and experts as Gymnasium environments.

Importing the package registers ``dagger_lab/Platformer-v0`` and ``dagger_lab/Kart-v0``::

    import gymnasium as gym
    import dagger_lab

    env = gym.make("dagger_lab/Platformer-v0", difficulty=1)
    obs, info = env.reset(seed=3)
    action = env.unwrapped.expert_action()   # the planner's buttons

``dagger_lab.train(env, expert, algos=["sup", "dagger"])`` trains the lab's algorithms and
learners on any Gymnasium env (see ``dagger_lab.training``).

The games, their features and their experts run in Rust (``dagger_lab._core``); this package
only adapts them to Gymnasium's API.
"""

from gymnasium.envs.registration import register

from dagger_lab.envs import KartEnv, PlatformerEnv
from dagger_lab import vector
from dagger_lab.training import Curve, Policy, Result, Run, Trainer, TrainingError, cli, load, train

__all__ = [
    "PlatformerEnv", "KartEnv", "vector",
    "train", "Trainer", "cli", "load", "Result", "Run", "Curve", "Policy", "TrainingError",
]

register(id="dagger_lab/Platformer-v0", entry_point="dagger_lab.envs:PlatformerEnv")
register(id="dagger_lab/Kart-v0", entry_point="dagger_lab.envs:KartEnv")
