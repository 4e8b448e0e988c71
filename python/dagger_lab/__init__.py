"""dagger-lab's simulators and experts as Gymnasium environments.

Importing the package registers ``dagger_lab/Platformer-v0`` and ``dagger_lab/Kart-v0``::

    import gymnasium as gym
    import dagger_lab

    env = gym.make("dagger_lab/Platformer-v0", difficulty=1)
    obs, info = env.reset(seed=3)
    action = env.unwrapped.expert_action()   # the planner's buttons

The games, their features and their experts run in Rust (``dagger_lab._core``); this package
only adapts them to Gymnasium's API.
"""

from gymnasium.envs.registration import register

from dagger_lab.envs import KartEnv, PlatformerEnv
from dagger_lab import vector

__all__ = ["PlatformerEnv", "KartEnv", "vector"]

register(id="dagger_lab/Platformer-v0", entry_point="dagger_lab.envs:PlatformerEnv")
register(id="dagger_lab/Kart-v0", entry_point="dagger_lab.envs:KartEnv")
