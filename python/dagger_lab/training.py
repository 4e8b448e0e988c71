"""Training from Python: the lab's trainers and learners on any Gymnasium env.

``train(env, expert, ...)`` runs each algorithm (the CLI's names: ``sup``, ``dagger``,
``dagger:0.5``, ``smile:0.1``, ``searn:0.4``, ``forward``, ``hg-dagger``, ...) on each seed, in
Rust with the GIL released; the env and the expert are called from Python. It returns a
:class:`Result`: each algorithm's learning curve and returned policy.

Observations become one feature row, in this order:

=============================  ==============================================================
space                          features
=============================  ==============================================================
``Box``                        its values, flattened in C order (float32)
``Discrete(n)``                ``n`` values, one-hot
``MultiBinary(n)``             its 0/1 values, flattened
``Dict``                       each sub-space's features in the space's key order (Gymnasium
                               sorts a plain ``dict``'s keys)
``Tuple``                      each sub-space's features in order
``Sequence(Discrete(n))``      sparse binary: the indices set, of ``n`` (the platformer's
                               ``sparse=True``)
=============================  ==============================================================

or whatever ``features(obs)`` returns (a float array of a fixed length, or with
``sparse_features=n`` a list of indices below ``n``). Actions: ``Discrete`` (all-pairs SVMs,
or one-vs-rest), ``MultiBinary`` (one linear SVM per button), a ``Box`` of one number (ridge
regression).
"""

from __future__ import annotations

import inspect
import pathlib
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from dagger_lab import _core

TrainingError = _core.TrainingError
Policy = _core.Policy

#: Decisions after which an episode is cut when the env sets no limit of its own.
MAX_STEPS = 10_000


def _space_error(space: spaces.Space, what: str) -> ValueError:
    return ValueError(
        f"the {what} space {space} is not supported: observations may be Box, Discrete, "
        "MultiBinary, Dict and Tuple of these, or Sequence(Discrete(n)) (sparse); actions "
        "Discrete, MultiBinary (up to 32) or a Box of shape (), (1,) or (n,) with n up to 16; or "
        "give features=callable"
    )


def _leaf(space: spaces.Space, path: str):
    """(size, encoder of one observation into a float32 vector) for a leaf space."""
    if isinstance(space, (spaces.Box, spaces.MultiBinary)):
        # Their values, flattened: a MultiBinary's 0/1 as numbers.
        shape = tuple(space.shape)
        size = int(np.prod(shape, dtype=np.int64))

        def flat(x):
            a = np.asarray(x, dtype=np.float32)
            if a.shape != shape:
                raise ValueError(f"observation{path} has shape {a.shape}, the space {space} {shape}")
            return a.reshape(-1)

        return size, flat
    if isinstance(space, spaces.Discrete):
        n, start = int(space.n), int(space.start)

        def one_hot(x):
            k = int(x) - start
            if not 0 <= k < n:
                raise ValueError(f"observation{path} is {x!r}, outside {space}")
            v = np.zeros(n, dtype=np.float32)
            v[k] = 1.0
            return v

        return n, one_hot
    if isinstance(space, (spaces.Dict, spaces.Tuple)):
        items = list(space.spaces.items()) if isinstance(space, spaces.Dict) else list(enumerate(space.spaces))
        parts = [(key, *_leaf(sub, f"{path}[{key!r}]")) for key, sub in items]
        size = sum(p[1] for p in parts)

        def joined(x):
            return np.concatenate([encode(x[key]) for key, _, encode in parts]) if parts else np.zeros(0, np.float32)

        return size, joined
    raise _space_error(space, "observation")


def observation_encoder(space: spaces.Space):
    """``(n_features, sparse, encode)`` for observations of ``space``: ``encode(obs)`` gives the
    feature row the learners read (see the module's table)."""
    if isinstance(space, spaces.Sequence) and isinstance(space.feature_space, spaces.Discrete):
        n = int(space.feature_space.n)
        return n, True, lambda x: np.asarray(x, dtype=np.int64).tolist()
    size, encode = _leaf(space, "")
    if size == 0:
        raise ValueError(f"the observation space {space} has no features")
    return size, False, encode


def action_kind(space: spaces.Space) -> tuple:
    """The action space as the core takes it."""
    if isinstance(space, spaces.Discrete):
        return ("discrete", int(space.n), int(space.start))
    if isinstance(space, spaces.MultiBinary) and np.ndim(space.n) == 0 and 1 <= int(space.n) <= 32:
        return ("multibinary", int(space.n))
    if isinstance(space, spaces.Box) and int(np.prod(space.shape)) == 1:
        return ("box", float(space.low.reshape(-1)[0]), float(space.high.reshape(-1)[0]), space.shape == ())
    if isinstance(space, spaces.Box) and len(space.shape) == 1 and 2 <= space.shape[0] <= 16:
        return ("box", [float(v) for v in space.low], [float(v) for v in space.high])
    raise _space_error(space, "action")


def _reads_env(expert: Callable) -> bool:
    """Whether ``expert`` takes the env too (``expert(obs, env)``)."""
    try:
        params = inspect.signature(expert).parameters.values()
    except (TypeError, ValueError):
        return False
    positional = [p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    return len(positional) >= 2 or any(p.kind == p.VAR_POSITIONAL for p in params)


def builtin_expert(obs: Any, env: gym.Env) -> Any:
    """The expert of the lab's own games: the platformer's planner, the kart's pure pursuit
    (``env.unwrapped.expert_action()``)."""
    return env.unwrapped.expert_action()


@dataclass
class Curve:
    """One algorithm's learning curve: per iteration, the mean test score over the seeds and its
    95% interval (over the seeds where there are several, else over the test episodes)."""

    algorithm: str
    iteration: np.ndarray
    expert_labels: np.ndarray
    mean: np.ndarray
    ci_low: np.ndarray
    ci_high: np.ndarray
    #: Every test episode's score: ``scores[seed, iteration, episode]`` (``None`` for the lab's
    #: own tasks: their run folders keep the returned policy's episodes only).
    scores: Optional[np.ndarray]


@dataclass
class Run:
    """One algorithm's run on one seed."""

    algorithm: str
    seed: int
    #: Per iteration (arrays): iteration, beta, data_points, expert_labels, mean, ci_low,
    #: ci_high, validation (NaN without validation), scores (iteration x episode).
    iterations: Dict[str, np.ndarray]
    selected_iteration: int
    policy: Policy
    seconds: float


def _interval(values: np.ndarray):
    """Mean and two-sided 95% Student-t interval of ``values`` (the value itself for one),
    as the command line computes them (``imitation::Summary``)."""
    return _core.summary([float(v) for v in values])


@dataclass
class Result:
    """What :func:`train` returns: every run, and per algorithm its curve and policy."""

    runs: List[Run] = field(default_factory=list)
    #: The run folder, for the lab's own tasks (``None`` for a Gymnasium env's run).
    folder: Optional[Any] = None

    @property
    def algorithms(self) -> List[str]:
        """The algorithms, in the order trained."""
        return list(dict.fromkeys(r.algorithm for r in self.runs))

    def _runs(self, algorithm: str) -> List[Run]:
        runs = [r for r in self.runs if r.algorithm == algorithm]
        if not runs:
            raise KeyError(f"no run of {algorithm!r}; the result has {self.algorithms}")
        return runs

    def policy(self, algorithm: str, seed: Optional[int] = None) -> Policy:
        """The policy ``algorithm`` returned (DAgger's best on validation, the others' last),
        for ``seed`` (the first seed's unless given)."""
        runs = self._runs(algorithm)
        if seed is None:
            return runs[0].policy
        for r in runs:
            if r.seed == seed:
                return r.policy
        raise KeyError(f"no run of {algorithm!r} with seed {seed}; seeds {[r.seed for r in runs]}")

    def curve(self, algorithm: str) -> Curve:
        """The learning curve of ``algorithm`` (see :class:`Curve`)."""
        runs = self._runs(algorithm)
        means = np.array([r.iterations["mean"] for r in runs])
        if len(runs) > 1:
            rows = [_interval(means[:, k]) for k in range(means.shape[1])]
            mean, low, high = (np.array(c) for c in zip(*rows))
        else:
            mean, low, high = (runs[0].iterations[k] for k in ("mean", "ci_low", "ci_high"))
        return Curve(
            algorithm=algorithm,
            iteration=runs[0].iterations["iteration"].astype(int),
            expert_labels=runs[0].iterations["expert_labels"].astype(int),
            mean=mean,
            ci_low=low,
            ci_high=high,
            scores=np.array([r.iterations["scores"] for r in runs]) if "scores" in runs[0].iterations else None,
        )

    def summary(self) -> str:
        """A table: each algorithm's returned policies' test score, its 95% interval over the seeds
        (over the test episodes for one seed) and the expert's labels."""
        lines = ["| algorithm | returned (95% CI) | expert labels |", "|---|---|---|"]
        for name in self.algorithms:
            runs = self._runs(name)
            at = [r.selected_iteration - 1 for r in runs]
            if len(runs) == 1:  # one seed: the interval over its test episodes
                mean, low, high = (runs[0].iterations[k][at[0]] for k in ("mean", "ci_low", "ci_high"))
            else:
                mean, low, high = _interval(np.array([r.iterations["mean"][k] for r, k in zip(runs, at)]))
            labels = int(np.mean([r.iterations["expert_labels"][-1] for r in runs]))
            lines.append(f"| {name} | {mean:.1f} [{low:.1f}, {high:.1f}] | {labels} |")
        return "\n".join(lines)


def _run_of(raw: dict) -> Run:
    iterations = {k: np.asarray(v, dtype=float) for k, v in raw["iterations"].items()}
    return Run(
        algorithm=raw["algorithm"],
        seed=int(raw["seed"]),
        iterations=iterations,
        selected_iteration=int(raw["selected_iteration"]),
        policy=raw["policy"],
        seconds=float(raw["seconds"]),
    )


def _vector(venv: gym.vector.VectorEnv) -> tuple:
    """What the core takes of a vector env: the env, its sub-envs' number, a splitter of its
    batched observations, a stacker of single actions, and the action an idle sub-env plays."""
    n = int(venv.num_envs)
    obs_space, act_space = venv.single_observation_space, venv.single_action_space
    utils = gym.vector.utils

    def split(batch):
        return list(utils.iterate(obs_space, batch))

    def stack(actions):
        return utils.concatenate(act_space, actions, utils.create_empty_array(act_space, n))

    if isinstance(act_space, spaces.Discrete):
        filler = int(act_space.start)
    elif isinstance(act_space, spaces.Box):
        filler = np.clip(np.zeros(act_space.shape), act_space.low, act_space.high).astype(act_space.dtype)
    else:
        filler = np.zeros(act_space.shape, dtype=act_space.dtype)
    return (venv, n, split, stack, filler)


class _Spaces:
    """A vector env's single sub-env, as far as the checks read it: its spaces and spec."""

    def __init__(self, venv: gym.vector.VectorEnv):
        self.observation_space = venv.single_observation_space
        self.action_space = venv.single_action_space
        self.spec = getattr(venv, "spec", None)
        self.unwrapped = self


def _factory(env: Union[str, gym.Env, Callable[[], gym.Env]], env_kwargs: dict):
    """(factory or None, first env)."""
    if isinstance(env, str):
        make = lambda: gym.make(env, **env_kwargs)  # noqa: E731
        return make, make()
    if isinstance(env, gym.Env):
        if env_kwargs:
            raise ValueError("env_kwargs go with an env id, not an env instance")
        return None, env
    if callable(env):
        first = env(**env_kwargs)
        if not isinstance(first, gym.Env):
            raise TypeError(f"the env factory returned {type(first).__name__}, not a gymnasium.Env")
        return (lambda: env(**env_kwargs)), first
    raise TypeError(f"env must be a Gymnasium env, an env id or a factory, got {type(env).__name__}")


def _check_whole(name: str, value: Any, low: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) < low:
        raise ValueError(f"{name} must be a whole number of at least {low}, got {value!r}")
    return int(value)


def train(
    env: Union[str, gym.Env, Callable[..., gym.Env]],
    expert: Optional[Callable] = None,
    algos: Sequence[str] = ("sup", "dagger"),
    *,
    learner: Optional[str] = None,
    lambda_: Optional[float] = None,
    iterations: Optional[int] = None,
    points: Optional[int] = None,
    episodes: Optional[int] = None,
    validation: Optional[int] = None,
    test: Optional[int] = None,
    seeds: Union[int, Sequence[int]] = 1,
    update: str = "refit",
    features: Optional[Callable[[Any], Any]] = None,
    n_features: Optional[int] = None,
    sparse_features: Optional[int] = None,
    max_steps: Optional[int] = None,
    threads: Optional[int] = None,
    env_kwargs: Optional[dict] = None,
    out: Optional[str] = None,
    overwrite: bool = False,
    resume: bool = False,
    settings: Optional[dict] = None,
) -> Result:
    """Trains each of ``algos`` on ``env`` with ``expert`` as the teacher.

    ``env``: a Gymnasium env id, a factory (called with ``env_kwargs``; episodes then run on
    several envs at once, one per thread), an env instance (one episode at a time), or a
    ``gymnasium.vector`` env (an episode a sub-env, stepped together: one ``step`` of the
    vector env for every episode in flight; each episode plays as on a single env, so the
    results are those of a single env's run).
    ``expert``: ``expert(obs)`` or ``expert(obs, env)`` (an expert that reads the env's state
    is asked at every state reached, as the state will not come back); ``None`` uses the lab's
    own games' experts (``env.unwrapped.expert_action()``). ``algos``: the CLI's names.
    ``learner``: ``"ridge"``, ``"svm"``, ``"all-pairs"`` or ``"one-vs-rest"`` (``None``: the
    action space's own), ``lambda_`` its regulariser (``None``: the CLI's default). Each
    iteration collects ``points`` labelled states (or ``episodes`` episodes); ``validation``
    episodes pick DAgger's returned policy, ``test`` episodes score every iteration. ``seeds``:
    a count (seeds 1 to n) or the seeds. ``update``: ``"refit"`` on the aggregate or
    ``"online"``. An episode's score is its return; an episode is cut after ``max_steps``
    decisions where the env sets no limit. ``threads`` (default 1, and always 1 for an env
    instance; for a vector env, its sub-envs' number) step that many envs at once: worth it
    where the env or the expert releases the GIL (the lab's platformer's planner does, an
    ``AsyncVectorEnv``'s processes do); the same seed gives the same result, whatever
    ``threads``.

    A failure (the env or expert raising, a NaN, an action outside the space, an observation
    of the wrong shape) raises :class:`TrainingError` naming the algorithm, seed, iteration,
    episode and step; its ``result`` attribute holds the runs finished before it. Defaults:
    8 iterations of 500 points, 10 validation and 20 test episodes.

    ``out``: a run folder, written as the command line writes one, after every finished run
    (config.toml with these settings, results.csv, the curves, outcomes.csv and its bars,
    paired.csv, each algorithm's policy-ALGO.json; ``out/seed-S`` for each of several seeds);
    refused if it holds anything, unless ``overwrite``. With ``resume=True`` a run goes on in
    the folder of a stopped one (the same settings, or a ``ValueError`` naming the lines that
    differ): the runs it finished (``checkpoints/ALGO.toml`` says which) are read back, not
    trained again, and the others are trained, to the same files as a run never stopped.

    ``env="mario"`` or ``"kart"`` runs the lab's own experiment, exactly as ``dagger-lab mario
    --out OUT ...`` does (the same code, the same files byte for byte: config.toml,
    results.csv, the policies, report.html): ``expert`` is then ``None`` or the CLI's
    ``--expert`` name, ``iterations``, ``points`` (mario), ``seeds``, ``update`` and
    ``threads`` map onto its flags, and ``settings`` gives any other flag by its name
    (``{"difficulty": 2, "eval_stages": 50}``); ``out`` is the run folder (a new temporary
    folder unless given; ``Result.folder`` names it); ``resume=True`` goes on with the stopped
    run there, with its own settings (``dagger-lab TASK --resume OUT``).
    """
    algos = [a for a in algos.split(",") if a] if isinstance(algos, str) else list(algos)
    if resume and (out is None or overwrite):
        raise ValueError("resume=True goes on with the run in out=DIR: give out, and not overwrite=True")
    if isinstance(env, str) and env in LAB_TASKS:
        given = {k: v for k, v in locals().items() if k in _GYM_ONLY and v is not None}
        if given:
            raise ValueError(
                f"{sorted(given)} are settings of a Gymnasium env's run; the lab's {env!r} takes "
                "its own, by the command line's names, in settings={...} (dagger-lab "
                f"{env} --help lists them)"
            )
        return _run_lab_task(env, expert, algos, iterations, points, seeds, update, threads, out, settings, resume)
    if settings is not None:
        raise ValueError(
            "settings= goes with the lab's own tasks (train('mario', ...), train('kart', ...)): "
            "a Gymnasium env's run takes train's own keyword arguments"
        )
    iterations = 8 if iterations is None else iterations
    points = 500 if points is None and episodes is None else points
    validation = 10 if validation is None else validation
    test = 20 if test is None else test
    seed_list = list(range(1, _check_whole("seeds", seeds) + 1)) if isinstance(seeds, (int, np.integer)) else [int(s) for s in seeds]
    if not seed_list or any(s < 0 for s in seed_list):
        raise ValueError(f"seeds must be a count or non-negative seeds, got {seeds!r}")
    args = _core_arguments(env, expert, algos, seed_list, locals())
    named = env if isinstance(env, gym.vector.VectorEnv) else args[1]
    name = env if isinstance(env, str) else getattr(getattr(args[1], "spec", None), "id", None) or type(named).__name__
    try:
        raw = _core.train_gym(_core.Plan(*args), None if out is None else str(out), bool(overwrite), str(name), bool(resume))
    except TrainingError as error:
        error.result = Result([_run_of(r) for r in getattr(error, "runs", [])], out)
        raise
    return Result([_run_of(r) for r in raw], None if out is None else pathlib.Path(out))


def _core_arguments(env, expert, algos, seeds, settings: dict) -> tuple:
    """``_core.Plan``'s arguments for ``train``'s (or ``Trainer``'s) settings, checked."""
    vector = None
    if isinstance(env, gym.vector.VectorEnv):
        if settings["env_kwargs"]:
            raise ValueError("env_kwargs go with an env id or a factory, not a vector env")
        factory, first, vector = None, _Spaces(env), _vector(env)
    else:
        factory, first = _factory(env, dict(settings["env_kwargs"] or {}))
    if expert is None:
        if not hasattr(first.unwrapped, "expert_action"):
            raise ValueError(
                f"{type(first.unwrapped).__name__} has no built-in expert (expert_action): "
                "give expert=callable(obs) or callable(obs, env)"
            )
        expert = builtin_expert
    if not callable(expert):
        raise TypeError(f"expert must be callable, got {type(expert).__name__}")
    features, n_features, sparse_features = (settings[k] for k in ("features", "n_features", "sparse_features"))
    if features is not None:
        if (n_features is None) == (sparse_features is None):
            raise ValueError("with features=callable give n_features (a dense row) or sparse_features (indices below it)")
        dim = _check_whole("n_features" if sparse_features is None else "sparse_features", n_features or sparse_features)
        sparse, encode = sparse_features is not None, features
    else:
        dim, sparse, encode = observation_encoder(first.observation_space)
    max_steps = settings["max_steps"]
    if max_steps is None:
        spec = getattr(first, "spec", None)
        limit = getattr(spec, "max_episode_steps", None) if spec is not None else None
        max_steps = MAX_STEPS if limit is None else max(int(limit), 1) + 1
    points, episodes = settings["points"], settings["episodes"]
    return (
        factory, first, encode, dim, sparse, action_kind(first.action_space), expert, _reads_env(expert),
        algos, settings["learner"], settings["lambda_"],
        _check_whole("iterations", settings["iterations"]),
        None if points is None else _check_whole("points", points),
        None if episodes is None else _check_whole("episodes", episodes),
        _check_whole("validation", settings["validation"], 0), _check_whole("test", settings["test"]),
        seeds, settings["update"], _check_whole("max_steps", max_steps), settings["threads"], vector,
    )  # fmt: skip


class Trainer:
    """One algorithm on one seed, an iteration at a time (``train``'s settings, one
    ``algorithm`` and one ``seed``)::

        trainer = dagger_lab.Trainer("CartPole-v1", expert, "dagger", iterations=8, points=500)
        while (record := trainer.iteration()) is not None:
            print(record["iteration"][0], record["mean"][0])
            obs_policy = trainer.policy      # the iteration's policy
        trainer.policy                       # the returned one (DAgger's best on validation)

    The run goes on in a thread of its own, waiting after each iteration; ``iteration()``
    lets it run the next. ``records`` holds the iterations so far (``train``'s columns), and
    ``run`` the finished :class:`Run`.
    """

    def __init__(
        self,
        env: Union[str, gym.Env, Callable[..., gym.Env]],
        expert: Optional[Callable] = None,
        algorithm: str = "dagger",
        *,
        seed: int = 1,
        learner: Optional[str] = None,
        lambda_: Optional[float] = None,
        iterations: int = 8,
        points: Optional[int] = 500,
        episodes: Optional[int] = None,
        validation: int = 10,
        test: int = 20,
        update: str = "refit",
        features: Optional[Callable[[Any], Any]] = None,
        n_features: Optional[int] = None,
        sparse_features: Optional[int] = None,
        max_steps: Optional[int] = None,
        threads: Optional[int] = None,
        env_kwargs: Optional[dict] = None,
    ):
        seed = _check_whole("seed", seed, 0)
        self._core = _core.Trainer(_core.Plan(*_core_arguments(env, expert, [algorithm], [seed], locals())))

    def iteration(self) -> Optional[Dict[str, np.ndarray]]:
        """Runs the next iteration and returns its record (``train``'s columns, one value
        each), or ``None`` once every iteration has run."""
        record = self._core.iteration()
        return None if record is None else {k: np.asarray(v) for k, v in record.items()}

    @property
    def policy(self) -> Optional[Policy]:
        """The latest iteration's policy; after the last, the one the algorithm returns."""
        return self._core.policy

    @property
    def records(self) -> Dict[str, np.ndarray]:
        """Every iteration so far, as ``train``'s runs give them."""
        return {k: np.asarray(v) for k, v in self._core.records.items()}

    @property
    def run(self) -> Optional[Run]:
        """The finished run (``None`` until ``iteration()`` has returned ``None``)."""
        raw = self._core.run
        return None if raw is None else _run_of(raw)


#: The lab's own tasks that ``train`` runs through the command line's code.
LAB_TASKS = ("mario", "kart")
#: ``train``'s settings that only a Gymnasium env's run takes.
_GYM_ONLY = ("learner", "lambda_", "episodes", "validation", "test", "features", "n_features", "sparse_features", "max_steps", "env_kwargs")


def cli(*args: str) -> None:
    """Runs the lab's command line in this process: ``dagger_lab.cli("kart", "--out", "runs/k")``
    does what ``dagger-lab kart --out runs/k`` does (the GIL released while it runs). A bad
    command line or a failed run raises ``RuntimeError`` with its message."""
    _core.cli([str(a) for a in args])


def _flag(name: str, value: Any) -> List[str]:
    flag = "--" + name.replace("_", "-")
    if isinstance(value, bool):
        return [flag] if value else []
    if isinstance(value, (list, tuple)):
        value = ",".join(str(v) for v in value)
    return [flag, str(value)]


def _lab_policy(task: str, path) -> Policy:
    """A policy of the lab's own task, acting on its Gymnasium env's observations."""
    if task == "mario":  # the platformer's sparse observation: the indices set
        space = spaces.Sequence(spaces.Discrete(_core.Platformer.FEATURES), stack=True)
        actions = ("multibinary", 4)
    else:
        space = spaces.Box(-128.0, 128.0, shape=(_core.Kart.FEATURES,), dtype=np.float32)
        actions = ("box", -1.0, 1.0, False)
    _, sparse, encode = observation_encoder(space)
    return _core.load_policy(str(path), encode, actions, sparse)


def _run_lab_task(task, expert, algos, iterations, points, seeds, update, threads, out, settings, resume=False) -> Result:
    import csv
    import pathlib
    import tempfile

    if expert is not None and not isinstance(expert, str):
        raise ValueError(f"the lab's {task!r} uses its own experts: expert must be None or its --expert name, got {expert!r}")
    if isinstance(seeds, (int, np.integer)):
        count, first = _check_whole("seeds", seeds), None
    elif len(list(seeds)) == 1:
        count, first = 1, int(list(seeds)[0])
    else:
        raise ValueError(f"the lab's {task!r} runs seeds 1 to n (seeds=n) or one seed (seeds=[s]), got {seeds!r}")
    folder = pathlib.Path(out) if out is not None else pathlib.Path(tempfile.mkdtemp(prefix=f"dagger-lab-{task}-"))
    args = [task, "--algos", ",".join(algos), "--out", str(folder)]
    for name, value in [("expert", expert), ("iterations", iterations), ("points", points), ("update", None if update == "refit" else update), ("threads", threads), ("seed", first)]:
        if value is not None:
            args += _flag(name, value)
    if count > 1:
        args += ["--seeds", str(count)]
    for name, value in (settings or {}).items():
        args += _flag(name, value)
    if resume:  # the folder's own settings, as the command line's --resume takes them
        args = [task, "--resume", str(folder)] + ([] if threads is None else _flag("threads", threads))
    cli(*args)
    runs = []
    for seed_folder, seed in ([(folder / f"seed-{k}", k) for k in range(1, count + 1)] if count > 1 else [(folder, first or 1)]):
        with open(seed_folder / "results.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        for name in algos:
            mine = [r for r in rows if r["algo"] == name]
            stem = _core.file_stem(name)
            selected = int((seed_folder / "checkpoints" / f"{stem}.selected").read_text().split()[0])
            columns = {k: np.array([float(r[k]) for r in mine]) for k in ("iteration", "data_points", "expert_labels", "mean", "ci_low", "ci_high")}
            runs.append(Run(name, seed, columns, selected, _lab_policy(task, seed_folder / f"policy-{stem}.json"), float("nan")))
    return Result(runs, folder)


def load(path: str, env: Optional[gym.Env] = None) -> Policy:
    """A policy file (``Policy.save``'s or the CLI's). Given an env (for its observation and
    action spaces), ``predict`` takes its observations; without one ``predict_features``
    takes feature rows."""
    if env is None:
        return _core.load_policy(str(path))
    dim, sparse, encode = observation_encoder(env.observation_space)
    policy = _core.load_policy(str(path), encode, action_kind(env.action_space), sparse)
    if policy.n_features != dim:
        raise ValueError(f"{path}: the policy reads {policy.n_features} features, the env's observations give {dim}")
    return policy
