"""The Gymnasium environments: thin wrappers of the Rust games in ``dagger_lab._core``."""

from __future__ import annotations

import os
from typing import Any, Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from dagger_lab import _core

_RENDER_MODES = ["rgb_array"]


def _check_render_mode(render_mode: Optional[str]) -> Optional[str]:
    if render_mode is not None and render_mode not in _RENDER_MODES:
        raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
    return render_mode


def _check_int(name: str, value: Any) -> int:
    # Whole and within 64 bits here (the Rust core checks each one's own range and names it):
    # 2**70 is a ValueError naming the argument, not an OverflowError from the binding.
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be a whole number, got {value!r}")
    if not -(2**63) <= int(value) < 2**63:
        raise ValueError(f"{name} must be a whole number within 64 bits, got {int(value)}")
    return int(value)


def _check_seed(seed: Any) -> Optional[int]:
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**64:
        raise ValueError(f"seed must be None or a whole number from 0 to 2**64 - 1, got {seed!r}")
    return int(seed)


def _check_options(options: Optional[dict]) -> None:
    # The envs take no reset options: an unknown one is a mistake, not something to ignore.
    if options:
        raise ValueError(f"reset takes no options, got {options!r}")


def _check_in_space(space: spaces.Space, value: np.ndarray, action: Any, what: str) -> None:
    if not space.contains(value):
        raise ValueError(f"action must be {what} (the action space {space}), got {action!r}")


class _Episodes:
    """Whether an episode is under way: a step before ``reset`` or after the episode ended
    raises (reset first), as Gymnasium's order checker expects."""

    _playing = False

    def _started(self) -> None:
        self._playing = True

    def _check_playing(self) -> None:
        if not self._playing:
            raise RuntimeError(
                "the episode has ended (or none has started): call reset() before step()"
            )

    def _ended(self, terminated: bool, truncated: bool) -> None:
        if terminated or truncated:
            self._playing = False


def _check_game(value: Any) -> str:
    # The type only: the Rust core checks the name and raises ValueError naming the argument
    # (and, for "ours", the lab's old platformer, that it was removed).
    if not isinstance(value, str):
        raise ValueError(
            "game must be 'framework' (the Mario AI Framework's game) or 'rapier' (the lab's "
            f"physics platformer), got {value!r}"
        )
    return value


def _check_start_power(value: Any) -> str:
    # The type only, as _check_int: the Rust core checks the name against the game's power
    # states and raises ValueError naming the argument.
    if not isinstance(value, str):
        raise ValueError(f"start_power must be a power state's name, got {value!r}")
    return value


class PlatformerEnv(_Episodes, gym.Env):
    """The lab's Mario games (``dagger_lab/Platformer-v0``): the Mario AI Framework's game, or the
    lab's physics platformer on rapier2d (``game="rapier"``).

    Keyword arguments: ``difficulty`` (0 to 10, stages generated from the reset seed),
    ``level`` (a level file to play instead), ``time_limit`` (game seconds, 1 to 999; running
    out truncates the episode), ``start_power`` (the player's power state when a stage starts:
    ``"small"``, ``"big"`` or ``"fire"``, the default, as the lab's ``mario --start-power``), ``observation`` (``"multibinary"``: the 27,152 binary features
    as a dense 0/1 vector; ``"sparse"``: the indices of the features that are set),
    ``planner_budget`` (the expert's children per decision; ``None``, the default, is the
    game's own: 6000 on the framework's game, 800 on the Rapier game), ``game``
    (``"framework"``, the default: the Mario AI Framework's game, tick for tick, decisions of 7
    of its ticks, the time limit on its timer, distances in its pixels; ``"rapier"``: the lab's
    physics platformer, decisions of 6 steps of 1/30 s, crates, seesaws, bridges, springs and
    boulders as rapier2d bodies, its own stage files as ``level``, ``"fire"`` starting big,
    distances in sixteenths of a tile; ``"ours"``, the lab's old platformer, was removed, and
    raises ``ValueError``) and ``render_mode``.

    Action: ``MultiBinary(4)``, held for one decision (4.76 a second on the framework's game, 5
    on the Rapier game): left, right, jump, speed.
    Reward: the distance gained. Terminated when the player wins or dies; truncated when time
    runs out. ``info`` holds ``distance`` and, at the end, ``outcome``.
    """

    # "render_fps" is set on each env from its game (the decision rate is declared once, in Rust).
    metadata = {"render_modes": _RENDER_MODES}

    def __init__(
        self,
        difficulty: int = _core.Platformer.DEFAULT_DIFFICULTY,
        level: Optional[str | os.PathLike] = None,
        time_limit: int = _core.Platformer.DEFAULT_TIME_LIMIT,
        observation: str = "multibinary",
        planner_budget: Optional[int] = None,
        render_mode: Optional[str] = None,
        start_power: str = _core.Platformer.DEFAULT_START_POWER,
        game: str = _core.Platformer.DEFAULT_GAME,
    ):
        if observation not in ("multibinary", "sparse"):
            raise ValueError(f"observation must be 'multibinary' or 'sparse', got {observation!r}")
        if level is not None and not isinstance(level, (str, os.PathLike)):
            raise ValueError(f"level must be a path to a level file, got {level!r}")
        self.render_mode = _check_render_mode(render_mode)
        self._game = _core.Platformer(
            difficulty=_check_int("difficulty", difficulty),
            level=None if level is None else os.fspath(level),
            time_limit=_check_int("time_limit", time_limit),
            planner_budget=None
            if planner_budget is None
            else _check_int("planner_budget", planner_budget),
            start_power=_check_start_power(start_power),
            game=_check_game(game),
        )
        self.metadata = {**type(self).metadata, "render_fps": self._game.decisions_per_second}
        self._sparse = observation == "sparse"
        n = _core.Platformer.FEATURES
        if self._sparse:
            self.observation_space = spaces.Sequence(spaces.Discrete(n), stack=True)
        else:
            self.observation_space = spaces.MultiBinary(n)
        self.action_space = spaces.MultiBinary(4)

    def _observation(self) -> np.ndarray:
        indices = self._game.observe().astype(np.int64)
        if self._sparse:
            return indices
        dense = np.zeros(_core.Platformer.FEATURES, dtype=np.int8)
        dense[indices] = 1
        return dense

    def _info(self) -> dict:
        info = {"distance": self._game.distance}
        if self._game.outcome is not None:
            info["outcome"] = self._game.outcome
        return info

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        seed = _check_seed(seed)
        _check_options(options)
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, 2**63))
        self._game.reset(int(seed))
        self._started()
        return self._observation(), self._info()

    def step(self, action):
        buttons = np.asarray(action)
        _check_in_space(
            self.action_space, buttons, action, "4 buttons (left, right, jump, speed), each 0 or 1"
        )
        self._check_playing()
        bits = sum(1 << k for k in range(4) if buttons[k])
        reward, terminated, truncated = self._game.step(bits)
        self._ended(terminated, truncated)
        return self._observation(), float(reward), terminated, truncated, self._info()

    def expert_action(self) -> np.ndarray:
        """The planner's buttons in the current state (it reads the whole game state)."""
        bits = self._game.expert_action()
        return np.array([(bits >> k) & 1 for k in range(4)], dtype=np.int8)

    def render(self):
        if self.render_mode == "rgb_array":
            return self._game.render()
        return None


class KartEnv(_Episodes, gym.Env):
    """The lab's kart racer (``dagger_lab/Kart-v0``).

    Keyword arguments: ``track`` (``"oval"``, ``"kidney"``, ``"star"`` or a track file),
    ``laps`` (an episode's laps), ``random_start`` (start at a point of the track drawn from
    the reset seed instead of the start line) and ``render_mode``.

    Observation: the rendered view's 1,425 LAB features (``Box``). Action: the steering,
    ``Box(-1, 1)``, held for one decision (5 a second). Reward: minus the falls off the track
    (the kart is put back on the centre line). Terminated when the laps are done; truncated
    after three times a clean drive's decisions. ``info`` holds ``falls`` and ``progress``.
    """

    # "render_fps" is set on each env from its game (the decision rate is declared once, in Rust).
    metadata = {"render_modes": _RENDER_MODES}

    def __init__(
        self,
        track: str | os.PathLike = "star",
        laps: int = 1,
        random_start: bool = False,
        render_mode: Optional[str] = None,
    ):
        if not isinstance(track, (str, os.PathLike)):
            raise ValueError(f"track must be a track name or file, got {track!r}")
        if not isinstance(random_start, (bool, np.bool_)):
            raise ValueError(f"random_start must be True or False, got {random_start!r}")
        self.render_mode = _check_render_mode(render_mode)
        self._game = _core.Kart(
            track=os.fspath(track), laps=_check_int("laps", laps), random_start=bool(random_start)
        )
        self.metadata = {**type(self).metadata, "render_fps": self._game.decisions_per_second}
        n = _core.Kart.FEATURES
        # CIELAB of sRGB colours: L in [0, 100], a and b within [-128, 128].
        self.observation_space = spaces.Box(-128.0, 128.0, shape=(n,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)

    def _info(self) -> dict:
        return {"falls": self._game.falls, "progress": self._game.progress}

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        seed = _check_seed(seed)
        _check_options(options)
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, 2**63))
        self._game.reset(int(seed))
        self._started()
        return self._game.observe(), self._info()

    def step(self, action):
        try:
            steering = np.asarray(action, dtype=np.float32)
        except (TypeError, ValueError):  # not a number at all (a string, a dict)
            steering = np.full(1, np.nan, dtype=np.float32)
        if steering.size == 1:  # 0.5, [0.5] and [[0.5]] alike
            steering = steering.reshape(1)
        _check_in_space(self.action_space, steering, action, "one steering value from -1 to 1")
        self._check_playing()
        reward, terminated, truncated = self._game.step(float(steering.reshape(-1)[0]))
        self._ended(terminated, truncated)
        return self._game.observe(), float(reward), terminated, truncated, self._info()

    def expert_action(self) -> np.ndarray:
        """Pure pursuit's steering in the current state (it reads the kart's position)."""
        return np.array([self._game.expert_action()], dtype=np.float32)

    def render(self):
        if self.render_mode == "rgb_array":
            return self._game.render()
        return None
