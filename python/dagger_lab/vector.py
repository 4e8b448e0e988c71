"""Many platformer games stepped together on Rust threads.

``PlatformerVec(n)`` steps ``n`` games at once (the GIL released, one Rust thread a game at a
time), writing their features, rewards and flags into arrays allocated once: the arrays a call
returns are the same objects every call (copy them to keep them). A game whose episode ends is
restarted at once (``info["final_distance"]`` holds the distance it reached, NaN for the
others), so ``step`` never needs a ``reset`` in between: after ``reset(seed)``, game ``k``
plays the stages of seeds ``seed + k``, ``seed + k + n``, ``seed + k + 2n``, ... in turn,
whatever the number of threads.
"""

from __future__ import annotations

import os
from typing import Optional

import numpy as np
from gymnasium import spaces

from dagger_lab import _core
from dagger_lab.envs import _check_game, _check_int, _check_seed, _check_start_power


class PlatformerVec:
    """``n`` platformer games (see :class:`dagger_lab.PlatformerEnv`), dense observations."""

    def __init__(
        self,
        n: int,
        difficulty: int = _core.Platformer.DEFAULT_DIFFICULTY,
        level: Optional[str | os.PathLike] = None,
        time_limit: int = _core.Platformer.DEFAULT_TIME_LIMIT,
        start_power: str = _core.Platformer.DEFAULT_START_POWER,
        game: str = _core.Platformer.DEFAULT_GAME,
    ):
        if level is not None and not isinstance(level, (str, os.PathLike)):
            raise ValueError(f"level must be a path to a level file, got {level!r}")
        self._games = _core.PlatformerVec(
            _check_int("n", n),
            difficulty=_check_int("difficulty", difficulty),
            level=None if level is None else os.fspath(level),
            time_limit=_check_int("time_limit", time_limit),
            start_power=_check_start_power(start_power),
            game=_check_game(game),
        )
        self.num_envs = int(n)
        features = _core.Platformer.FEATURES
        self.single_observation_space = spaces.MultiBinary(features)
        self.single_action_space = spaces.MultiBinary(4)
        self._observations = np.zeros((self.num_envs, features), dtype=np.uint8)
        self._rewards = np.zeros(self.num_envs, dtype=np.float64)
        self._terminated = np.zeros(self.num_envs, dtype=bool)
        self._truncated = np.zeros(self.num_envs, dtype=bool)
        self._final_distance = np.full(self.num_envs, np.nan, dtype=np.float64)
        self._reset = False

    def reset(self, seed: int = 0):
        """Starts game ``k`` on the stage of seed ``seed + k``; returns (observations, info)."""
        if seed is None:
            raise ValueError("seed must be a whole number from 0 to 2**64 - 1, got None")
        self._games.reset(_check_seed(seed), self._observations)
        self._reset = True
        return self._observations, {}

    def step(self, actions):
        """Steps every game with its 4 buttons (``actions``: shape (n, 4), each 0 or 1)."""
        given = np.asarray(actions)
        if given.shape != (self.num_envs, 4):
            raise ValueError(f"actions must have shape ({self.num_envs}, 4), got {given.shape}")
        bad = [row for row in given if not self.single_action_space.contains(row)]
        if bad:
            raise ValueError(
                f"actions must be each game's 4 buttons, each 0 or 1 (the action space "
                f"{self.single_action_space}), got {bad[0]!r}"
            )
        if not self._reset:
            raise RuntimeError("call reset() before step()")
        actions = np.ascontiguousarray(given, dtype=np.uint8)
        self._games.step(
            actions,
            self._observations,
            self._rewards,
            self._terminated,
            self._truncated,
            self._final_distance,
        )
        info = {"final_distance": self._final_distance}
        return self._observations, self._rewards, self._terminated, self._truncated, info
