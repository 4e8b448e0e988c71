"""dagger_lab.train: the lab's trainers and learners on Gymnasium envs written in Python."""

import json

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import dagger_lab

GAINS = np.array([0.5, 1.0, 20.0, 3.0])


def cartpole_expert(obs):
    """A linear controller that balances CartPole-v1's 500 steps."""
    return int(np.dot(GAINS, obs) > 0)


class SplitCartPole(gym.ObservationWrapper):
    """CartPole with a Dict observation: the cart's two values and the pole's two."""

    def __init__(self, env):
        super().__init__(env)
        box = lambda: spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32)  # noqa: E731
        self.observation_space = spaces.Dict({"cart": box(), "pole": box()})

    def observation(self, obs):
        return {"cart": obs[:2], "pole": obs[2:]}


def split_cartpole():
    return SplitCartPole(gym.make("CartPole-v1"))


def dict_expert(obs):
    return cartpole_expert(np.concatenate([obs["cart"], obs["pole"]]))


def fresh_return(policy, make, episodes=30, first_seed=900_000):
    """The policy's mean return over episodes no run trained, validated or tested on."""
    env, total = make(), []
    for seed in range(first_seed, first_seed + episodes):
        obs, _ = env.reset(seed=seed)
        ret, done = 0.0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(policy.predict(obs))
            ret, done = ret + reward, terminated or truncated
        total.append(ret)
    return float(np.mean(total))


@pytest.mark.parametrize("make,expert", [(lambda: gym.make("CartPole-v1"), cartpole_expert), (split_cartpole, dict_expert)])
def test_dagger_balances_cartpole_with_a_linear_expert(make, expert):
    result = dagger_lab.train(make, expert, ["sup", "dagger"], iterations=8, points=500)
    assert fresh_return(result.policy("dagger"), make) >= 475
    curve = result.curve("dagger")
    assert list(curve.iteration) == list(range(1, 9))
    assert list(curve.expert_labels) == [500 * i for i in range(1, 9)]
    assert curve.scores.shape == (1, 8, 20)
    assert np.allclose(curve.mean, curve.scores[0].mean(axis=1))
    assert "| dagger |" in result.summary()


class Line(gym.Env):
    """A walk on a line: start somewhere in -5..5, 20 steps, reward 1 a step at 0. Actions
    (Discrete(3, start=-1), MultiBinary(2) left/right, or Box(1) a move) step towards 0."""

    def __init__(self, action="discrete", observation="box", fail_on_reset=None, nan_at=None):
        self.kind, self.fail_on_reset, self.nan_at, self.resets = action, fail_on_reset, nan_at, 0
        self.action_space = {
            "discrete": spaces.Discrete(3, start=-1),
            "multibinary": spaces.MultiBinary(2),
            "box": spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32),
        }[action]
        self.observation_space = {
            "box": spaces.Box(-10, 10, shape=(1,), dtype=np.float32),
            "discrete": spaces.Discrete(21, start=-10),
            "tuple": spaces.Tuple((spaces.Discrete(21, start=-10), spaces.MultiBinary(1))),
        }[observation]
        self.obs_kind, self.steps = observation, 0

    def _obs(self):
        x = int(round(self.x))
        if self.obs_kind == "box":
            return np.array([self.x], dtype=np.float32)
        if self.obs_kind == "discrete":
            return x
        return (x, np.array([x > 0], dtype=np.int8))

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.x, self.steps = float(self.np_random.integers(-5, 6)), 0
        self.resets += 1
        return self._obs(), {}

    def step(self, action):
        if self.resets == self.fail_on_reset and self.steps == 3:
            raise RuntimeError("the line broke")
        move = {"discrete": lambda a: int(a), "multibinary": lambda a: int(a[1]) - int(a[0]), "box": lambda a: float(np.asarray(a).reshape(-1)[0])}[self.kind](action)
        self.x = float(np.clip(self.x + move + self.np_random.choice([-1, 0, 0, 0, 1]), -10, 10))
        self.steps += 1
        obs = self._obs()
        if self.nan_at is not None and self.steps == self.nan_at:
            obs = np.array([np.nan], dtype=np.float32)
        return obs, float(abs(self.x) < 0.5), False, self.steps >= 20, {}


def line_expert(kind):
    def expert(obs):
        x = obs[0] if isinstance(obs, tuple) or np.ndim(obs) == 1 else obs
        step = -int(np.sign(x))
        if kind == "discrete":
            return step
        if kind == "multibinary":
            return np.array([step < 0, step > 0], dtype=np.int8)
        return np.array([-np.clip(float(x), -1, 1)], dtype=np.float32)

    return expert


ALGORITHMS = ["sup", "dagger", "dagger:0.5", "smile:0.1", "searn:0.4", "forward", "hg-dagger", "ensemble-dagger"]


@pytest.mark.parametrize("action,observation", [("discrete", "box"), ("multibinary", "discrete"), ("box", "tuple")])
def test_every_algorithm_learns_each_action_space(action, observation):
    make = lambda: Line(action, observation)  # noqa: E731
    result = dagger_lab.train(make, line_expert(action), ALGORITHMS, iterations=4, points=200, test=30)
    assert result.algorithms == ALGORITHMS
    for name in ALGORITHMS:
        assert len(result.curve(name).iteration) == 4, name
    # DAgger's policy comes near the expert (about 11 of 20: the line's noise), whatever the space.
    expert = line_expert(action)
    by_hand = type("ByHand", (), {"predict": staticmethod(expert)})()
    dagger = result.curve("dagger")
    assert dagger.mean[result.runs[1].selected_iteration - 1] > 0.85 * fresh_return(by_hand, make, 100), dagger.mean
    assert result.policy("dagger").algorithm == "dagger"


class Plane(gym.Env):
    """A walk on a plane: start somewhere in [-4, 4]^2, 20 steps, reward 1 a step near 0. The
    action, a Box of two numbers in [-1, 1], moves each coordinate (with noise)."""

    def __init__(self):
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_space = spaces.Box(-10, 10, shape=(2,), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.at, self.steps = self.np_random.uniform(-4, 4, size=2), 0
        return self.at.astype(np.float32), {}

    def step(self, action):
        move = np.asarray(action, dtype=np.float64).reshape(2)
        self.at = np.clip(self.at + move + self.np_random.normal(0, 0.3, size=2), -10, 10)
        self.steps += 1
        return self.at.astype(np.float32), float(np.abs(self.at).max() < 0.5), False, self.steps >= 20, {}


def plane_expert(obs):
    return np.clip(-np.asarray(obs, dtype=np.float32), -1, 1)


def test_a_box_action_of_several_numbers_is_learned_by_ridge_number_by_number(tmp_path):
    result = dagger_lab.train(Plane, plane_expert, ALGORITHMS, iterations=4, points=200, test=30)
    for name in ALGORITHMS:
        assert len(result.curve(name).iteration) == 4, name
    by_hand = type("ByHand", (), {"predict": staticmethod(plane_expert)})()
    expert_score = fresh_return(by_hand, Plane, 100)
    dagger = result.policy("dagger")
    assert fresh_return(dagger, Plane, 100) > 0.85 * expert_score, expert_score
    action = dagger.predict(np.array([3.0, -2.0], dtype=np.float32))
    assert action.shape == (2,) and action[0] < 0 < action[1]
    dagger.save(tmp_path / "plane.json")
    loaded = dagger_lab.load(tmp_path / "plane.json", Plane())
    assert np.array_equal(loaded.predict(np.array([3.0, -2.0], dtype=np.float32)), action)
    with pytest.raises(ValueError, match=r"learner \"svm\" does not fit the action space Reals\(2\)"):
        dagger_lab.train(Plane, plane_expert, ["dagger"], learner="svm")
    with pytest.raises(dagger_lab.TrainingError, match=r"the expert's action at training iteration 1, episode 0, step 0 is \[0. 0. 0.\]: 3 values for a Box of 2 numbers"):
        dagger_lab.train(Plane, lambda obs: np.zeros(3), ["dagger"], iterations=1, points=10, test=1)
    with pytest.raises(dagger_lab.TrainingError, match=r"entry 1 is 2, outside the Box's \[-1, 1\]"):
        dagger_lab.train(Plane, lambda obs: np.array([0.0, 2.0]), ["dagger"], iterations=1, points=10, test=1)


def test_the_same_seed_gives_the_same_run_on_1_2_and_3_threads():
    def run(threads):
        result = dagger_lab.train(lambda: Line(), line_expert("discrete"), ["dagger", "smile:0.1"], iterations=3, points=150, test=10, threads=threads, seeds=[4, 5])
        return [(r.algorithm, r.seed, r.iterations["scores"].tolist(), r.selected_iteration) for r in result.runs]

    one = run(1)
    assert run(2) == one and run(3) == one


def test_a_saved_policy_loads_and_acts_the_same(tmp_path):
    result = dagger_lab.train(lambda: Line(), line_expert("discrete"), ["dagger"], iterations=2, points=100)
    policy, path = result.policy("dagger"), tmp_path / "dagger.json"
    policy.save(path)
    document = json.loads(path.read_text())
    assert document["format"] == "dagger-lab policy" and document["algorithm"] == "dagger"
    loaded = dagger_lab.load(path, Line())
    for x in range(-10, 11):
        obs = np.array([x], dtype=np.float32)
        assert loaded.predict(obs) == policy.predict(obs)
    bare = dagger_lab.load(path)
    assert bare.predict_features(np.array([3.0])) == policy.predict(np.array([3.0], dtype=np.float32)) + 1
    with pytest.raises(RuntimeError, match="knows no observation space"):
        bare.predict(np.array([3.0]))
    with pytest.raises(ValueError, match="reads 1 features, the env's observations give 21"):
        dagger_lab.load(path, Line(observation="discrete"))
    path.write_text("{}")
    with pytest.raises(ValueError, match="dagger.json: not a dagger-lab policy file"):
        dagger_lab.load(path)


def test_the_lab_s_platformer_trains_with_its_planner():
    result = dagger_lab.train("dagger_lab/Platformer-v0", None, ["dagger"], iterations=2, points=60, validation=0, test=2, env_kwargs={"observation": "sparse", "time_limit": 10})
    curve = result.curve("dagger")
    assert curve.mean[-1] > 0 and result.policy("dagger").n_features == dagger_lab.PlatformerEnv().observation_space.n


def test_a_failing_env_names_the_algorithm_iteration_episode_and_step():
    # sup plays 20 episodes (2 iterations of 5 episodes' points, 5 test episodes each); the
    # env breaks at step 3 of the 25th: DAgger's first iteration.
    with pytest.raises(dagger_lab.TrainingError, match=r"dagger, seed 1: env.step raised at training iteration 1, episode \d+, step 3") as caught:
        dagger_lab.train(lambda: Line(fail_on_reset=25), line_expert("discrete"), ["sup", "dagger"], iterations=2, points=100, test=5, validation=0)
    assert isinstance(caught.value.__cause__, RuntimeError) and "the line broke" in str(caught.value.__cause__)
    assert caught.value.result.algorithms == ["sup"]


@pytest.mark.parametrize(
    "env,expert,message",
    [
        (lambda: Line(nan_at=4), line_expert("discrete"), r"sup, seed 1: the observation at training iteration 1, episode 0, step 4 holds NaN"),
        (lambda: Line(), lambda obs: 7, r"the expert's action at training iteration 1, episode 0, step 0 is 7: 7 is outside Discrete\(3, start=-1\)"),
        (lambda: Line(), lambda obs: 0.5, r"is 0.5: not a whole number"),
        (lambda: Line(), lambda obs: 1 / 0, r"the expert raised at training iteration 1, episode 0, step 0"),
    ],
)
def test_bad_values_raise_naming_where_and_what(env, expert, message):
    with pytest.raises(dagger_lab.TrainingError, match=message) as caught:
        dagger_lab.train(env, expert, ["sup", "dagger"], iterations=1, points=30, test=1, validation=0)
    assert caught.value.result.runs == []


def test_runs_finished_before_a_failure_are_kept():
    def expert(obs):
        expert.calls += 1
        if expert.calls > 250:  # sup asks 200 times
            raise ValueError("tired")
        return line_expert("discrete")(obs)

    expert.calls = 0
    with pytest.raises(dagger_lab.TrainingError, match="dagger, seed 1: the expert raised") as caught:
        dagger_lab.train(lambda: Line(), expert, ["sup", "dagger"], iterations=2, points=100, test=5, validation=0)
    kept = caught.value.result
    assert kept.algorithms == ["sup"] and len(kept.curve("sup").iteration) == 2


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"env": lambda: Line(action="box"), "learner": "svm"}, r'learner "svm" does not fit the action space Continuous'),
        ({"learner": "forest"}, r"learner must be 'ridge', 'svm', 'all-pairs' or 'one-vs-rest', got \"forest\""),
        ({"algos": ["dagger:2"]}, r"algos: "),
        ({"update": "sometimes"}, r"update must be 'refit' or 'online'"),
        ({"points": 0}, r"points must be a whole number of at least 1, got 0"),
        ({"lambda_": -1.0}, r"lambda"),
    ],
)
def test_bad_settings_raise_before_any_episode(kwargs, message):
    settings = {"env": lambda: Line(), "expert": line_expert("discrete"), "algos": ["dagger"], "iterations": 1, "points": 10, "test": 1, **kwargs}
    with pytest.raises(ValueError, match=message):
        dagger_lab.train(**settings)


def test_unsupported_spaces_are_named():
    class Wide(Line):
        def __init__(self, shape):
            super().__init__()
            self.action_space = spaces.Box(-1, 1, shape=shape)

    with pytest.raises(ValueError, match=r"the action space Box\(-1.0, 1.0, \(2, 3\), float32\) is not supported"):
        dagger_lab.train(lambda: Wide((2, 3)), line_expert("discrete"), ["dagger"])
    with pytest.raises(ValueError, match=r"the action space Box\(-1.0, 1.0, \(17,\), float32\) is not supported.*\(n,\) with n up to 16"):
        dagger_lab.train(lambda: Wide((17,)), line_expert("discrete"), ["dagger"])

    class Text(Line):
        def __init__(self):
            super().__init__()
            self.observation_space = spaces.Text(5)

    with pytest.raises(ValueError, match=r"the observation space Text\(1, 5, .*\) is not supported"):
        dagger_lab.train(Text, line_expert("discrete"), ["dagger"])


def test_a_features_callable_replaces_the_space():
    seen = []

    def features(obs):
        seen.append(obs)
        return [int(obs[0]) + 10]  # the index of x among 21 sparse features

    result = dagger_lab.train(lambda: Line(), line_expert("discrete"), ["dagger"], iterations=3, points=100, features=features, sparse_features=21, test=20)
    assert seen and result.policy("dagger").n_features == 21
    assert result.curve("dagger").mean[-1] > 9


def test_a_trainer_steps_through_the_run_train_makes():
    settings = {"iterations": 3, "points": 150, "test": 10}
    whole = dagger_lab.train(lambda: Line(), line_expert("discrete"), ["dagger"], seeds=[7], **settings).runs[0]
    trainer = dagger_lab.Trainer(lambda: Line(), line_expert("discrete"), "dagger", seed=7, **settings)
    assert trainer.policy is None and trainer.run is None
    means = []
    while (record := trainer.iteration()) is not None:
        means.append(record["mean"][0])
        assert trainer.policy.algorithm == "dagger"
        assert len(trainer.records["iteration"]) == len(means)
    assert means == list(whole.iterations["mean"])
    assert trainer.iteration() is None
    run = trainer.run
    assert run.selected_iteration == whole.selected_iteration
    assert np.array_equal(run.iterations["scores"], whole.iterations["scores"])
    for x in range(-10, 11):
        obs = np.array([x], dtype=np.float32)
        assert trainer.policy.predict(obs) == whole.policy.predict(obs)


def test_a_trainer_dropped_mid_run_stops_it_and_a_failure_raises():
    trainer = dagger_lab.Trainer(lambda: Line(), line_expert("discrete"), "dagger", iterations=5, points=50, test=2)
    trainer.iteration()
    del trainer  # its thread stops at the next iteration's start; nothing hangs
    failing = dagger_lab.Trainer(lambda: Line(nan_at=2), line_expert("discrete"), "sup", iterations=2, points=50, test=2)
    with pytest.raises(dagger_lab.TrainingError, match="sup, seed 1: the observation at training iteration 1, episode 0, step 2 holds NaN"):
        failing.iteration()
    assert failing.iteration() is None


def test_the_stubs_name_every_public_name_of_the_core():
    import ast
    import pathlib

    from dagger_lab import _core

    stub = ast.parse((pathlib.Path(dagger_lab.__file__).parent / "_core.pyi").read_text())
    declared = {}
    for node in stub.body:
        if isinstance(node, ast.ClassDef):
            declared[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} | {
                n.target.id for n in node.body if isinstance(n, ast.AnnAssign)
            }
        elif isinstance(node, ast.FunctionDef):
            declared[node.name] = set()
    public = [n for n in dir(_core) if not n.startswith("_")]
    assert sorted(n for n in public if n not in declared) == []
    for name in public:
        obj = getattr(_core, name)
        if isinstance(obj, type) and not issubclass(obj, BaseException):
            members = {m for m in vars(obj) if not m.startswith("_")}
            assert members <= declared[name], (name, members - declared[name])
    for name in dagger_lab.__all__:
        assert getattr(dagger_lab, name).__doc__, name


def lab_binary():
    """The `dagger-lab` binary to compare with: cargo's test of this suite names it."""
    import os

    path = os.environ.get("DAGGER_LAB_CLI")
    if not path or not os.access(path, os.X_OK):
        raise AssertionError(
            f"DAGGER_LAB_CLI must name the dagger-lab binary (got {path!r}): `cargo test --test "
            "python` sets it; by hand: cargo build --release && DAGGER_LAB_CLI=$PWD/target/release/"
            "dagger-lab bash python/test.sh"
        )
    return path


MARIO_SMALL = {"eval_stages": 3, "validation_stages": 2, "diagnostic_stages": 0, "time_limit": 10}


def test_a_python_run_of_the_lab_s_mario_writes_what_the_command_line_writes(tmp_path):
    import filecmp
    import subprocess

    flags = ["--eval-stages", "3", "--validation-stages", "2", "--diagnostic-stages", "0", "--time-limit", "10"]
    by_cli = tmp_path / "cli"
    subprocess.run(
        [lab_binary(), "mario", "--algos", "sup,dagger", "--iterations", "2", "--points", "300", "--out", str(by_cli), *flags],
        check=True, capture_output=True,
    )  # fmt: skip
    by_python = tmp_path / "python"
    result = dagger_lab.train("mario", None, ["sup", "dagger"], iterations=2, points=300, out=str(by_python), settings=MARIO_SMALL)
    assert result.folder == by_python
    compared = ["config.toml", "results.csv", "outcomes.csv", "policy-sup.json", "policy-dagger.json", "expert.csv"]
    for name in compared + [f"checkpoints/{n}" for n in ("sup.csv", "dagger.csv", "dagger.episodes.csv", "dagger.selected")]:
        assert (by_cli / name).exists(), name
        assert filecmp.cmp(by_cli / name, by_python / name, shallow=False), name
    assert (by_python / "report.html").exists()
    curve = result.curve("dagger")
    assert list(curve.iteration) == [1, 2] and list(curve.expert_labels) == [300, 600]
    # The returned policy acts on the Gymnasium env's observations.
    env = gym.make("dagger_lab/Platformer-v0", observation="sparse")
    obs, _ = env.reset(seed=3)
    action = result.policy("dagger").predict(obs)
    assert env.action_space.contains(action)


def test_the_lab_s_tasks_refuse_settings_of_a_gymnasium_run():
    with pytest.raises(ValueError, match=r"\['test'\] are settings of a Gymnasium env's run; the lab's 'mario' takes its own"):
        dagger_lab.train("mario", algos=["dagger"], test=5)
    with pytest.raises(RuntimeError, match="unexpected argument '--no-such-flag'"):
        dagger_lab.train("kart", algos=["dagger"], settings={"no_such_flag": 1}, out="/nonexistent/never")
    with pytest.raises(ValueError, match="settings= goes with the lab's own tasks"):
        dagger_lab.train(lambda: Line(), line_expert("discrete"), ["dagger"], settings={"x": 1})


def test_a_gymnasium_run_writes_its_folder_as_the_command_line_does(tmp_path):
    import csv

    out = tmp_path / "run"
    result = dagger_lab.train(lambda: Line(), line_expert("discrete"), ["sup", "dagger"], iterations=3, points=100, test=10, out=out)
    assert result.folder == out
    for name in ["config.toml", "results.csv", "curves.png", "curves-by-iteration.png", "outcomes.csv", "paired.csv", "policy-sup.json", "policy-dagger.json"]:
        assert (out / name).is_file(), name
    rows = list(csv.DictReader(open(out / "results.csv")))
    assert [r["algo"] for r in rows] == ["sup"] * 3 + ["dagger"] * 3 and {r["metric"] for r in rows} == {"return"}
    assert [float(r["mean"]) for r in rows[3:]] == list(result.curve("dagger").mean)
    assert 'learner = "all-pairs"' in (out / "config.toml").read_text()
    report = (out / "report.html").read_text()
    assert "<title>" in report and "return on 10 test episodes" in report and 'src="curves.png"' in report
    assert "<td>sup</td>" in report and "<td>dagger</td>" in report and 'learner = &quot;all-pairs&quot;' in report
    loaded = dagger_lab.load(out / "policy-dagger.json", Line())
    assert loaded.predict(np.array([4.0], dtype=np.float32)) == result.policy("dagger").predict(np.array([4.0], dtype=np.float32))
    with pytest.raises(ValueError, match=r"run is not empty \(checkpoints, config.toml, .*\): choose another folder, or give overwrite=True .*; or resume=True to go on with the run there"):
        dagger_lab.train(lambda: Line(), line_expert("discrete"), ["sup"], iterations=1, points=10, test=1, out=out)
    again = dagger_lab.train(lambda: Line(), line_expert("discrete"), ["dagger"], iterations=2, points=50, test=3, seeds=2, out=out, overwrite=True)
    assert again.folder == out and (out / "seed-1" / "results.csv").is_file() and (out / "seed-2" / "policy-dagger.json").is_file()


def test_a_failed_gymnasium_run_keeps_the_folder_of_what_it_finished(tmp_path):
    out = tmp_path / "run"
    with pytest.raises(dagger_lab.TrainingError, match="dagger, seed 1"):
        dagger_lab.train(lambda: Line(fail_on_reset=25), line_expert("discrete"), ["sup", "dagger"], iterations=2, points=100, test=5, validation=0, out=out)
    assert (out / "policy-sup.json").is_file() and not (out / "policy-dagger.json").exists()
    assert open(out / "results.csv").read().count("\nsup,") == 2


def test_a_stopped_gymnasium_run_resumes_to_the_files_of_one_never_stopped(tmp_path):
    import shutil

    settings = dict(iterations=2, points=100, test=5, validation=0)
    full = dagger_lab.train(lambda: Line(), line_expert("discrete"), ["sup", "dagger"], out=tmp_path / "full", **settings)
    out = tmp_path / "resumed"
    with pytest.raises(dagger_lab.TrainingError, match="dagger, seed 1"):
        dagger_lab.train(lambda: Line(fail_on_reset=25), line_expert("discrete"), ["sup", "dagger"], out=out, **settings)
    assert (out / "checkpoints" / "sup.toml").is_file() and not (out / "checkpoints" / "dagger.toml").exists()
    with pytest.raises(ValueError, match=r"made with other settings.*`iterations = 2`.*`iterations = 3`"):
        dagger_lab.train(lambda: Line(), line_expert("discrete"), ["sup", "dagger"], out=out, resume=True, **{**settings, "iterations": 3})
    # The expert is asked only for the run left to do: supervised learning's is read back.
    asked = []
    expert = line_expert("discrete")
    resumed = dagger_lab.train(lambda: Line(), lambda obs: asked.append(1) or expert(obs), ["sup", "dagger"], out=out, resume=True, **settings)
    assert 0 < len(asked) < 2 * 200
    for name in ["config.toml", "results.csv", "outcomes.csv", "paired.csv", "policy-sup.json", "policy-dagger.json", "curves.png", "report.html"]:
        assert (out / name).read_bytes() == (tmp_path / "full" / name).read_bytes(), name
    for algo in ["sup", "dagger"]:
        a, b = full.curve(algo), resumed.curve(algo)
        assert np.array_equal(a.scores, b.scores) and np.array_equal(a.mean, b.mean)
    assert [(r.algorithm, r.selected_iteration) for r in full.runs] == [(r.algorithm, r.selected_iteration) for r in resumed.runs]
    # Several seeds: each seed's folder keeps its own checkpoints.
    several = dict(settings, seeds=2)
    dagger_lab.train(lambda: Line(), line_expert("discrete"), ["sup", "dagger"], out=tmp_path / "two", **several)
    shutil.copytree(tmp_path / "two", tmp_path / "cut")
    (tmp_path / "cut" / "seed-2" / "checkpoints" / "dagger.toml").unlink()
    (tmp_path / "cut" / "seed-2" / "policy-dagger.json").unlink()
    dagger_lab.train(lambda: Line(), line_expert("discrete"), ["sup", "dagger"], out=tmp_path / "cut", resume=True, **several)
    for name in ["seed-1/results.csv", "seed-2/results.csv", "seed-2/policy-dagger.json", "seed-2/paired.csv"]:
        assert (tmp_path / "cut" / name).read_bytes() == (tmp_path / "two" / name).read_bytes(), name
    # A fresh folder is a fresh run; resume=True needs out, and goes without overwrite.
    fresh = dagger_lab.train(lambda: Line(), line_expert("discrete"), ["sup"], out=tmp_path / "new", resume=True, **settings)
    assert (tmp_path / "new" / "checkpoints" / "sup.toml").is_file() and fresh.curve("sup").mean[-1] == full.curve("sup").mean[-1]
    with pytest.raises(ValueError, match="resume=True goes on with the run in out=DIR"):
        dagger_lab.train(lambda: Line(), line_expert("discrete"), ["sup"], resume=True, **settings)
    with pytest.raises(ValueError, match="not overwrite=True"):
        dagger_lab.train(lambda: Line(), line_expert("discrete"), ["sup"], out=out, resume=True, overwrite=True, **settings)
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="resume=True goes on with a folder of dagger_lab.train's"):
        dagger_lab.train(lambda: Line(), line_expert("discrete"), ["sup"], out=tmp_path / "junk", resume=True, **settings)


@pytest.mark.parametrize("mode", list(gym.vector.AutoresetMode))
def test_a_vector_env_plays_each_episode_as_a_single_env_does(mode):
    settings = dict(iterations=3, points=150, test=10, validation=4)
    single = dagger_lab.train(lambda: Line(), line_expert("discrete"), ["sup", "dagger"], seeds=[2, 3], **settings)

    def runs(result):
        return [(r.algorithm, r.seed, r.iterations["scores"].tolist(), r.selected_iteration) for r in result.runs]

    # One episode a sub-env at a time (threads: the sub-envs' number by default, or fewer).
    for threads in [None, 1, 3]:
        venv = gym.vector.SyncVectorEnv([lambda: Line()] * 4, autoreset_mode=mode)
        vector = dagger_lab.train(venv, line_expert("discrete"), ["sup", "dagger"], seeds=[2, 3], threads=threads, **settings)
        assert runs(vector) == runs(single), (mode, threads)


def test_an_async_vector_env_steps_its_sub_envs_together_to_the_same_runs():
    settings = dict(iterations=2, points=100, test=6, validation=0)
    single = dagger_lab.train(lambda: Line(), line_expert("discrete"), ["dagger"], **settings)
    venv = gym.vector.AsyncVectorEnv([lambda: Line()] * 3)
    try:
        vector = dagger_lab.train(venv, line_expert("discrete"), ["dagger"], **settings)
    finally:
        venv.close()
    assert vector.runs[0].iterations["scores"].tolist() == single.runs[0].iterations["scores"].tolist()


def test_a_vector_env_s_failures_are_named():
    class Breaking(Line):
        def step(self, action):
            self.calls = getattr(self, "calls", 0) + 1
            if self.calls == 30:
                raise RuntimeError("the line broke")
            return super().step(action)

    venv = gym.vector.SyncVectorEnv([lambda: Breaking()] * 2)
    with pytest.raises(dagger_lab.TrainingError, match=r"dagger, seed 1: the vector env's step raised: RuntimeError: the line broke, at training iteration 1, episode \d+, step \d+"):
        dagger_lab.train(venv, line_expert("discrete"), ["dagger"], iterations=1, points=100, test=2)
    with pytest.raises(ValueError, match=r"an expert that reads the env \(expert\(obs, env\)\) cannot read a vector env's sub-envs"):
        dagger_lab.train(gym.vector.SyncVectorEnv([lambda: Line()] * 2), lambda obs, env: 0, ["dagger"])


class DrawnLine(Line):
    """The line walk, drawn: a 6 x 21 picture with the walker's column lit."""

    metadata = {"render_fps": 5}

    def __init__(self, flat=False):
        super().__init__()
        self.render_mode, self.flat = "rgb_array", flat

    def render(self):
        frame = np.zeros((6, 21, 3), dtype=np.uint8)
        frame[:, int(round(self.x)) + 10] = 255
        return frame[:, :, 0] if self.flat else frame


def test_an_env_that_renders_rgb_arrays_gets_its_animations_in_the_report(tmp_path):
    settings = dict(iterations=2, points=100, test=5, validation=0)
    for name in ["a", "b"]:
        dagger_lab.train(DrawnLine, line_expert("discrete"), ["sup", "dagger"], out=tmp_path / name, **settings)
    for who in ["expert", "sup", "dagger"]:
        gif = (tmp_path / "a" / "gifs" / f"{who}.gif").read_bytes()
        assert gif.startswith(b"GIF89a") and gif == (tmp_path / "b" / "gifs" / f"{who}.gif").read_bytes(), who
    report = (tmp_path / "a" / "report.html").read_text()
    assert "<h2>Behaviour</h2>" in report and all(f'src="gifs/{w}.gif"' in report for w in ["expert", "sup", "dagger"])
    # An env that does not render RGB arrays has none; one whose frames are not H x W x 3 is named.
    assert not (tmp_path / "none").exists()
    dagger_lab.train(lambda: Line(), line_expert("discrete"), ["sup"], out=tmp_path / "none", **settings)
    assert not (tmp_path / "none" / "gifs").exists() and "Behaviour" not in (tmp_path / "none" / "report.html").read_text()
    with pytest.raises(ValueError, match=r"env.render\(\) returned no height x width x 3 array of uint8"):
        dagger_lab.train(lambda: DrawnLine(flat=True), line_expert("discrete"), ["sup"], out=tmp_path / "flat", **settings)
