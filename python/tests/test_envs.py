"""The Gymnasium environments: Gymnasium's own checker, determinism, the experts, bad input."""

import numpy as np
import pytest
import gymnasium as gym
from gymnasium.utils.env_checker import check_env

import dagger_lab
from dagger_lab.vector import PlatformerVec


def play(env, seed, steps, policy):
    """Observations, rewards and flags of up to `steps` decisions from reset(seed)."""
    obs, _ = env.reset(seed=seed)
    trace = [obs.copy()]
    for _ in range(steps):
        obs, reward, terminated, truncated, _ = env.step(policy(env))
        trace.append((obs.copy(), reward, terminated, truncated))
        if terminated or truncated:
            break
    return trace


def same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        if isinstance(x, tuple):
            assert np.array_equal(x[0], y[0]) and x[1:] == y[1:]
        else:
            assert np.array_equal(x, y)


@pytest.mark.parametrize("observation", ["multibinary", "sparse"])
def test_the_platformer_passes_gymnasiums_checker(observation):
    env = gym.make("dagger_lab/Platformer-v0", observation=observation, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    obs, _ = env.reset(seed=1)
    if observation == "sparse":
        assert obs.ndim == 1 and np.all(np.diff(obs) > 0) and obs.max() < 27_152
    else:
        assert obs.shape == (27_152,) and set(np.unique(obs)) <= {0, 1}
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3


def test_the_kart_passes_gymnasiums_checker():
    env = gym.make("dagger_lab/Kart-v0", track="oval", render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    obs, info = env.reset(seed=1)
    assert obs.shape == (1_425,) and obs.dtype == np.float32
    assert info["falls"] == 0
    assert env.render().shape == (600, 800, 3)


def test_each_env_renders_at_its_games_decision_rate():
    # Declared once, by the game in Rust: 7 ticks of 30 ms the framework's, 5 Hz the kart's.
    fps = lambda name, **kw: gym.make(name, **kw).unwrapped.metadata["render_fps"]
    assert fps("dagger_lab/Platformer-v0") == pytest.approx(1000 / 210)
    assert fps("dagger_lab/Platformer-v0", game="framework") == pytest.approx(1000 / 210)
    assert fps("dagger_lab/Kart-v0", track="oval") == 5.0
    # The Rapier game: 6 steps of 1/30 s.
    assert fps("dagger_lab/Platformer-v0", game="rapier") == 5.0


def test_the_same_seed_gives_the_same_episode():
    def random_buttons(env):
        return env.action_space.sample()

    platformer = gym.make("dagger_lab/Platformer-v0")
    platformer.action_space.seed(5)
    first = play(platformer, 7, 60, random_buttons)
    platformer.action_space.seed(5)
    same(first, play(platformer, 7, 60, random_buttons))
    other = play(platformer, 8, 1, random_buttons)
    assert not np.array_equal(first[0], other[0]), "another seed, another stage"

    kart = gym.make("dagger_lab/Kart-v0", track="oval", random_start=True)
    expert = lambda env: env.unwrapped.expert_action()
    same(play(kart, 3, 15, expert), play(kart, 3, 15, expert))


def planner_episode(env, seed):
    """The planner plays the stage of `seed`: the last step's flags and info."""
    env.reset(seed=seed)
    for _ in range(400):
        _, _, terminated, truncated, info = env.step(env.unwrapped.expert_action())
        if terminated or truncated:
            break
    return terminated, truncated, info


def test_the_planner_wins_a_generated_stage_at_difficulty_1():
    terminated, truncated, info = planner_episode(gym.make("dagger_lab/Platformer-v0"), 11)
    assert info["outcome"] == "win", info
    assert terminated and not truncated


def test_the_framework_s_game_passes_the_checker_and_the_planner_wins_on_it():
    env = gym.make("dagger_lab/Platformer-v0", game="framework", render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    random_buttons = lambda env: env.action_space.sample()
    env.action_space.seed(3)
    first = play(env, 4, 40, random_buttons)
    env.action_space.seed(3)
    same(first, play(env, 4, 40, random_buttons))
    terminated, _, info = planner_episode(env, 11)
    assert terminated and info["outcome"] == "win", info
    assert info["distance"] == env.unwrapped._game.stage_length
    vector = PlatformerVec(3, game="framework")
    assert vector.reset(seed=2)[0].shape == (3, 27_152)


def test_the_physics_platformer_passes_the_checker_and_the_planner_wins_on_it():
    env = gym.make("dagger_lab/Platformer-v0", game="rapier", difficulty=3, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    random_buttons = lambda env: env.action_space.sample()
    env.action_space.seed(3)
    first = play(env, 4, 40, random_buttons)
    env.action_space.seed(3)
    same(first, play(env, 4, 40, random_buttons))
    terminated, _, info = planner_episode(env, 2)
    assert terminated and info["outcome"] == "win", info
    assert info["distance"] == env.unwrapped._game.stage_length
    vector = PlatformerVec(3, game="rapier")
    assert vector.reset(seed=2)[0].shape == (3, 27_152)


def test_pure_pursuit_drives_a_clean_lap():
    env = gym.make("dagger_lab/Kart-v0", track="oval")
    env.reset(seed=1)
    for _ in range(1_000):
        _, _, terminated, truncated, info = env.step(env.unwrapped.expert_action())
        if terminated or truncated:
            break
    assert terminated and info["falls"] == 0, info


@pytest.mark.parametrize(
    "kwargs, argument",
    [
        ({"difficulty": 11}, "difficulty"),
        ({"difficulty": -1}, "difficulty"),
        ({"difficulty": "hard"}, "difficulty"),
        ({"time_limit": 0}, "time_limit"),
        ({"start_power": "huge"}, "start_power"),
        ({"start_power": 2}, "start_power"),
        ({"observation": "pixels"}, "observation"),
        ({"planner_budget": 1}, "planner_budget"),
        ({"level": "/no/such/level.txt"}, "level"),
        ({"render_mode": "rgb"}, "render_mode"),
        ({"game": "nes"}, "game"),
        ({"game": 1}, "game"),
        ({"game": "ours"}, "game"),
    ],
)
def test_bad_platformer_kwargs_raise_value_error_naming_the_argument(kwargs, argument):
    with pytest.raises(ValueError, match=argument):
        gym.make("dagger_lab/Platformer-v0", **kwargs)
    with pytest.raises(ValueError, match=argument):
        dagger_lab.PlatformerEnv(**kwargs)


def test_the_old_platformer_is_refused_naming_the_games():
    # "ours", the lab's old platformer, was removed: the error names the games there are.
    for make in (
        lambda: gym.make("dagger_lab/Platformer-v0", game="ours"),
        lambda: dagger_lab.PlatformerEnv(game="ours"),
        lambda: PlatformerVec(2, game="ours"),
    ):
        with pytest.raises(ValueError, match="removed") as raised:
            make()
        assert "'framework'" in str(raised.value) and "'rapier'" in str(raised.value)


@pytest.mark.parametrize(
    "kwargs, argument",
    [
        ({"track": "moon"}, "track"),
        ({"track": 3}, "track"),
        ({"laps": 0}, "laps"),
        ({"random_start": "yes"}, "random_start"),
    ],
)
def test_bad_kart_kwargs_raise_value_error_naming_the_argument(kwargs, argument):
    with pytest.raises(ValueError, match=argument):
        gym.make("dagger_lab/Kart-v0", **kwargs)


def test_a_malformed_level_file_names_its_line(tmp_path):
    level = tmp_path / "broken.txt"
    level.write_text("this is not a level\n")
    with pytest.raises(ValueError, match="broken.txt"):
        gym.make("dagger_lab/Platformer-v0", level=str(level))


def test_bad_actions_raise_value_error():
    env = gym.make("dagger_lab/Platformer-v0").unwrapped
    env.reset(seed=1)
    with pytest.raises(ValueError, match="action"):
        env.step([1, 0])
    kart = gym.make("dagger_lab/Kart-v0", track="oval").unwrapped
    kart.reset(seed=1)
    with pytest.raises(ValueError, match="action"):
        kart.step([float("nan")])


def test_the_vector_steps_the_games_the_single_env_steps():
    n = 3
    games = PlatformerVec(n, difficulty=1)
    obs, _ = games.reset(seed=20)
    singles = [gym.make("dagger_lab/Platformer-v0").unwrapped for _ in range(n)]
    for k, env in enumerate(singles):
        single_obs, _ = env.reset(seed=20 + k)
        assert np.array_equal(obs[k], single_obs)
    # Random buttons until the first episode ends: every step the same as the single games'.
    rng = np.random.default_rng(0)
    for _ in range(300):
        actions = rng.integers(0, 2, size=(n, 4)).astype(np.uint8)
        obs, rewards, terminated, truncated, info = games.step(actions)
        ended = False
        for k, env in enumerate(singles):
            single_obs, reward, term, trunc, single_info = env.step(actions[k])
            assert (reward, term, trunc) == (rewards[k], terminated[k], truncated[k])
            if term or trunc:
                assert info["final_distance"][k] == single_info["distance"]
                ended = True
            else:
                assert np.isnan(info["final_distance"][k])
                assert np.array_equal(obs[k], single_obs)
        if ended:
            break
    assert ended, "random buttons end an episode within 300 decisions"
    with pytest.raises(ValueError, match="actions"):
        games.step(np.zeros((n + 1, 4)))
    with pytest.raises(ValueError, match="n"):
        PlatformerVec(0)


def test_the_dagger_example_runs_three_iterations():
    import pathlib
    import subprocess
    import sys

    example = pathlib.Path(__file__).parent.parent / "examples" / "dagger_sklearn.py"
    done = subprocess.run(
        [sys.executable, str(example), "3", "2"], capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "planner on the test stages: 4256", done.stdout
    for i in (1, 2, 3):
        assert any(line.startswith(f"DAgger iteration {i}: ") for line in lines), done.stdout


def test_the_python_page_examples_run_as_written():
    import contextlib
    import io
    import pathlib

    page = pathlib.Path(__file__).parent.parent.parent / "docs" / "python.md"
    blocks = [b.split("```", 1)[0] for b in page.read_text().split("```python\n")[1:]]
    printed = []
    for code in blocks:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(code, "docs/python.md", "exec"), {})
        printed.append(out.getvalue())
    # Training on CartPole: the table its comment quotes; then the planner playing a stage.
    assert printed == [
        "| algorithm | returned (95% CI) | expert labels |\n|---|---|---|\n"
        "| sup | 191.5 [131.7, 251.3] | 4000 |\n| dagger | 500.0 [500.0, 500.0] | 4000 |\n",
        "4248.0 win\n",
    ]


def test_start_power_sets_the_players_power_state_that_the_features_show():
    small = dagger_lab.PlatformerEnv(observation="sparse", start_power="small")
    fire = dagger_lab.PlatformerEnv(observation="sparse")  # fire, the default
    a, _ = small.reset(seed=3)
    b, _ = fire.reset(seed=3)
    assert set(a.tolist()) != set(b.tolist())
    games = PlatformerVec(2)  # fire, the default
    obs, _ = games.reset(seed=3)
    assert set(np.flatnonzero(obs[0]).tolist()) == set(b.tolist())
    with pytest.raises(ValueError, match="start_power"):
        PlatformerVec(2, start_power="huge")


@pytest.mark.parametrize("value", [2, -1, 0.5, float("nan"), 300])
def test_buttons_outside_the_space_raise_naming_the_value_and_the_space(value):
    env = dagger_lab.PlatformerEnv()
    env.reset(seed=1)
    with pytest.raises(ValueError, match="MultiBinary") as raised:
        env.step([value, 0, 0, 0])
    assert "action" in str(raised.value)
    games = PlatformerVec(2)
    games.reset(seed=1)
    actions = np.zeros((2, 4))
    actions[1, 2] = value
    with pytest.raises(ValueError, match="MultiBinary"):
        games.step(actions)


@pytest.mark.parametrize("value", [5.0, -1.5, float("inf"), float("nan"), "left"])
def test_steering_outside_the_space_raises_rather_than_being_clipped(value):
    kart = dagger_lab.KartEnv(track="oval")
    kart.reset(seed=1)
    with pytest.raises(ValueError, match="Box") as raised:
        kart.step([value])
    assert "steering" in str(raised.value)
    kart.step([1.0])  # the bounds themselves are in the space


def test_a_step_before_reset_or_after_the_end_raises():
    env = dagger_lab.PlatformerEnv(time_limit=1)
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0, 1, 0, 0])
    env.reset(seed=3)
    for _ in range(100):
        _, _, terminated, truncated, _ = env.step([0, 0, 0, 0])
        if terminated or truncated:
            break
    assert truncated, "standing still for a second runs out the time"
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0, 1, 0, 0])
    env.reset(seed=3)
    env.step([0, 1, 0, 0])
    with pytest.raises(RuntimeError, match="reset"):
        dagger_lab.KartEnv(track="oval").step([0.0])
    with pytest.raises(RuntimeError, match="reset"):
        PlatformerVec(2).step(np.zeros((2, 4)))


def test_unknown_reset_options_raise():
    for env in (dagger_lab.PlatformerEnv(), dagger_lab.KartEnv(track="oval")):
        with pytest.raises(ValueError, match="options"):
            env.reset(seed=1, options={"difficulty": 3})
        env.reset(seed=1, options={})
        env.reset(seed=1, options=None)


def test_numbers_past_64_bits_raise_value_error_naming_the_argument():
    for make, argument in (
        (lambda: dagger_lab.PlatformerEnv(difficulty=2**70), "difficulty"),
        (lambda: dagger_lab.PlatformerEnv(time_limit=-(2**70)), "time_limit"),
        (lambda: dagger_lab.PlatformerEnv(planner_budget=2**64), "planner_budget"),
        (lambda: PlatformerVec(2**70), "n"),
        (lambda: PlatformerVec(2, difficulty=2**70), "difficulty"),
        (lambda: dagger_lab.KartEnv(track="oval", laps=2**70), "laps"),
        (lambda: dagger_lab.PlatformerEnv().reset(seed=2**70), "seed"),
        (lambda: dagger_lab.PlatformerEnv().reset(seed=-1), "seed"),
        (lambda: PlatformerVec(2).reset(seed=2**64), "seed"),
    ):
        with pytest.raises(ValueError, match=argument):
            make()


def test_a_fifo_as_a_level_or_track_is_refused_as_not_a_regular_file(tmp_path):
    import os

    fifo = tmp_path / "level.fifo"
    os.mkfifo(fifo)
    for make in (
        lambda: dagger_lab.PlatformerEnv(level=fifo),
        lambda: dagger_lab.PlatformerEnv(level=fifo, game="rapier"),
        lambda: PlatformerVec(2, level=fifo),
        lambda: dagger_lab.KartEnv(track=fifo),
    ):
        with pytest.raises(ValueError, match="not a regular file"):
            make()


def test_the_defaults_are_the_rust_cores_own():
    import inspect

    from dagger_lab import _core

    for cls in (dagger_lab.PlatformerEnv, PlatformerVec):
        params = inspect.signature(cls.__init__).parameters
        assert params["difficulty"].default == _core.Platformer.DEFAULT_DIFFICULTY == 1
        assert params["time_limit"].default == _core.Platformer.DEFAULT_TIME_LIMIT == 60
        assert params["start_power"].default == _core.Platformer.DEFAULT_START_POWER == "fire"
        assert params["game"].default == _core.Platformer.DEFAULT_GAME == "framework"
    # The docstring's planner budgets are the Rust core's.
    framework = _core.Platformer.FRAMEWORK_PLANNER_BUDGET
    rapier = _core.Platformer.RAPIER_PLANNER_BUDGET
    doc = " ".join(dagger_lab.PlatformerEnv.__doc__.split())
    assert f"{framework} on the framework's game, {rapier} on the Rapier game" in doc, doc
