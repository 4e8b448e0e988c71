"""Type stubs of dagger_lab._core, the Rust half of the package (see python/src/)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

class Platformer:
    """The platformer: stages generated from seeds (or one level file), 4 buttons a decision,
    distance travelled; the planner as expert."""

    FEATURES: int
    DEFAULT_DIFFICULTY: int
    DEFAULT_TIME_LIMIT: int
    DEFAULT_START_POWER: str
    DEFAULT_GAME: str
    FRAMEWORK_PLANNER_BUDGET: int
    RAPIER_PLANNER_BUDGET: int
    def __init__(
        self,
        difficulty: int = ...,
        level: Optional[Union[str, PathLike]] = None,
        time_limit: int = ...,
        planner_budget: Optional[int] = None,
        start_power: str = ...,
        game: str = ...,
    ) -> None: ...
    def reset(self, seed: int) -> None:
        """Starts the stage `seed` generates (or the level file's stage)."""
    def observe(self) -> npt.NDArray[np.uint32]:
        """The indices of the features that are set, ascending."""
    def step(self, bits: int) -> Tuple[float, bool, bool]:
        """Holds the buttons `bits` for one decision: distance gained, terminated, truncated."""
    def expert_action(self) -> int:
        """The planner's buttons in the current state, as bits."""
    def render(self) -> npt.NDArray[np.uint8]:
        """The screen with its HUD, (height, width, 3)."""
    @property
    def distance(self) -> float: ...
    @property
    def outcome(self) -> Optional[str]: ...
    @property
    def stage_length(self) -> float: ...
    @property
    def decisions_per_second(self) -> Optional[float]: ...

class PlatformerVec:
    """`n` platformer games stepped together on Rust threads."""

    def __init__(
        self,
        n: int,
        difficulty: int = ...,
        level: Optional[Union[str, PathLike]] = None,
        time_limit: int = ...,
        start_power: str = ...,
        game: str = ...,
    ) -> None: ...
    def reset(self, seed: int, observations: npt.NDArray[np.uint8]) -> None: ...
    def step(
        self,
        actions: npt.NDArray[Any],
        observations: npt.NDArray[np.uint8],
        rewards: npt.NDArray[np.float64],
        terminated: npt.NDArray[np.bool_],
        truncated: npt.NDArray[np.bool_],
        final_distance: npt.NDArray[np.float64],
    ) -> None: ...

class Kart:
    """The kart: a track, rendered LAB features, steering; pure pursuit as expert."""

    FEATURES: int
    def __init__(self, track: str = ..., laps: int = 1, random_start: bool = False) -> None: ...
    def reset(self, seed: int) -> None: ...
    def observe(self) -> npt.NDArray[np.float32]: ...
    def step(self, steering: float) -> Tuple[float, bool, bool]: ...
    def expert_action(self) -> float: ...
    def render(self) -> npt.NDArray[np.uint8]: ...
    @property
    def falls(self) -> int: ...
    @property
    def progress(self) -> float: ...
    @property
    def adapter(self) -> str: ...
    @property
    def decisions_per_second(self) -> Optional[float]: ...

class TrainingError(RuntimeError):
    """A run stopped by its env, its expert or its data: the message names the algorithm,
    seed, iteration, episode, step and the offending value."""

    runs: List[Dict[str, Any]]
    result: Any

class Policy:
    """A returned policy: it acts on observations (encoded as in training) or feature rows."""

    @property
    def algorithm(self) -> str:
        """The algorithm that trained it, as results files write it."""
    @property
    def n_features(self) -> int:
        """The number of features it reads."""
    def predict(self, obs: Any, step: int = 0) -> Any:
        """The action for observation `obs` (at decision `step`: forward training's policy is
        one per step)."""
    def predict_features(self, row: Union[Sequence[float], Sequence[int], npt.NDArray[Any]], step: int = 0) -> Any:
        """The action for a feature row (dense values, or the indices set)."""
    def save(self, path: Union[str, PathLike]) -> None:
        """Writes the CLI's policy file, atomically."""

ActionKind = Tuple[Any, ...]

class Plan:
    """train's and Trainer's settings, checked (see dagger_lab.training._core_arguments)."""

    def __init__(
        self,
        factory: Optional[Callable[[], Any]],
        first: Any,
        encode: Callable[[Any], Any],
        dim: int,
        sparse: bool,
        actions: ActionKind,
        expert: Callable[..., Any],
        expert_reads_env: bool,
        algos: List[str],
        learner: Optional[str],
        lambda_: Optional[float],
        iterations: int,
        points: Optional[int],
        episodes: Optional[int],
        validation: int,
        test: int,
        seeds: List[int],
        update: str,
        max_steps: int,
        threads: Optional[int],
        vector: Optional[Tuple[Any, int, Callable[[Any], List[Any]], Callable[[List[Any]], Any], Any]] = None,
    ) -> None: ...

class Trainer:
    """One algorithm on one seed, an iteration at a time (see dagger_lab.Trainer)."""

    def __init__(self, plan: Plan) -> None: ...
    def iteration(self) -> Optional[Dict[str, List[Any]]]:
        """Runs the next iteration and returns its record, or None once all have run."""
    @property
    def policy(self) -> Optional[Policy]: ...
    @property
    def records(self) -> Dict[str, List[Any]]: ...
    @property
    def run(self) -> Optional[Dict[str, Any]]: ...

def train_gym(
    plan: Plan,
    out: Optional[str] = None,
    overwrite: bool = False,
    env_name: str = "",
    resume: bool = False,
) -> List[Dict[str, Any]]:
    """Every algorithm on every seed, in order (dagger_lab.train's core); with ``resume``,
    the runs ``out`` finished before are read back, not trained again."""

def load_policy(
    path: str,
    encode: Optional[Callable[[Any], Any]] = None,
    actions: Optional[ActionKind] = None,
    sparse: bool = False,
) -> Policy:
    """Reads a policy file (the CLI's or Policy.save's)."""

def cli(args: List[str]) -> None:
    """Runs the lab's command line (without the program's name) in this process."""

def summary(values: List[float]) -> Tuple[float, float, float]:
    """The mean of values and its two-sided 95% Student-t interval, as results files give them."""

def file_stem(algo: str) -> str:
    """The file-name-safe form of an algorithm's name in a run's files (smile:0.1 -> smile-0.1)."""
