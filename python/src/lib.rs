//! `dagger_lab._core`: the lab's simulators and experts for Python. The platformer (the Mario
//! AI Framework's game: its stages, 27,152 features, buttons and the planner) and the kart (its tracks, rendered 1,425 LAB
//! features, steering and pure pursuit), as the Rust crates define them; the Python package
//! beside this crate (`dagger_lab`) only wraps them in Gymnasium's API. Everything a game does
//! runs here: no game logic is copied into Python.

mod animate;
mod gym;
mod run_folder;
mod train;
mod trainer;
mod vector;

use std::path::PathBuf;

use imitation::{Action, Env, EpisodeSpec, Expert, Features, Progress, Split};
use kart::{KartEnv, KartState, PurePursuit, Track};
use numpy::{
    PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray2, PyReadwriteArray1, PyReadwriteArray2,
    PyUntypedArrayMethods,
};
use platformer::framework::{FrameworkEnv, Map, Maps};
use platformer::games::{MarioEnv, MarioEpisode};
use platformer::generator::TOP_DIFFICULTY;
use platformer::planner::Planner;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;

/// A `ValueError` naming the argument, what it must be and what it was.
fn bad(argument: &str, expected: &str, found: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{argument} must be {expected}, got {found}"))
}

fn in_range(argument: &str, value: i64, low: i64, high: i64) -> PyResult<i64> {
    if (low..=high).contains(&value) {
        Ok(value)
    } else {
        Err(bad(argument, &format!("{low} to {high}"), value))
    }
}

/// The episode a seed names: the stage or start Python's `reset(seed=...)` asks for.
fn episode(seed: u64, split: Split) -> EpisodeSpec {
    EpisodeSpec {
        split,
        iteration: 0,
        index: 0,
        seed,
    }
}

/// The lab's `mario` configuration's defaults, which the envs' keywords default to (declared
/// once, in the lab's settings).
fn mario_default() -> dagger_lab::MarioConfig {
    dagger_lab::MarioConfig::default()
}

/// The stages' difficulty unless `difficulty` says otherwise.
fn default_difficulty() -> i64 {
    i64::from(mario_default().difficulty)
}

/// Game seconds a stage lasts unless `time_limit` says otherwise.
fn default_time_limit() -> i64 {
    i64::from(mario_default().time_limit)
}

/// The player's power state when a stage starts unless `start_power` says otherwise (`fire`).
static START_POWER: std::sync::LazyLock<String> =
    std::sync::LazyLock::new(|| dagger_lab::choice_name(&mario_default().start_power));

/// The game played unless `game` says otherwise: the Mario AI Framework's.
static GAME: std::sync::LazyLock<String> =
    std::sync::LazyLock::new(|| dagger_lab::choice_name(&mario_default().game));

/// A platformer task from the keyword arguments of `Platformer-v0`: `game` is `"framework"`
/// (the Mario AI Framework's game) or `"rapier"` (the lab's physics platformer, which starts a
/// fire start big, as `mario --game rapier` does); `"ours"`, the lab's old platformer, was
/// removed.
fn platformer_task(
    difficulty: i64,
    level: Option<PathBuf>,
    time_limit: i64,
    start_power: &str,
    game: &str,
) -> PyResult<MarioEnv> {
    let difficulty = in_range("difficulty", difficulty, 0, i64::from(TOP_DIFFICULTY))?;
    let (low, high) = dagger_lab::TIME_LIMIT_RANGE.into_inner();
    let time_limit = in_range("time_limit", time_limit, low.into(), high.into())?;
    let Some(power) = dagger_lab::choice_named::<dagger_lab::StartPower>(start_power) else {
        let names = dagger_lab::choice_names::<dagger_lab::StartPower>();
        let names: Vec<String> = names.iter().map(|p| format!("'{p}'")).collect();
        return Err(PyValueError::new_err(format!(
            "start_power must be one of {}, got {start_power:?}",
            names.join(", ")
        )));
    };
    match (game, dagger_lab::choice_named::<dagger_lab::Game>(game)) {
        (_, Some(dagger_lab::Game::Framework)) => {}
        (_, Some(dagger_lab::Game::Rapier)) => {
            return rapier_task(difficulty, level, time_limit, power)
        }
        ("ours", None) => {
            return Err(PyValueError::new_err(
                "game 'ours', the lab's old platformer, was removed; the games are 'framework' \
                 (the Mario AI Framework's game) and 'rapier' (the lab's physics platformer, \
                 which replaces it)",
            ))
        }
        (_, None) => {
            return Err(PyValueError::new_err(format!(
                "game must be 'framework' (the Mario AI Framework's game) or 'rapier' (the lab's \
                 physics platformer), got {game:?}"
            )))
        }
    }
    let maps = match level {
        Some(path) => Maps::Fixed(std::sync::Arc::new(
            Map::load(&path, None).map_err(|e| PyValueError::new_err(format!("level: {e}")))?,
        )),
        // The framework's game plays the 2009 competition's stages, as `mario` does.
        None => Maps::Generated {
            difficulty: difficulty as u32,
            generator: platformer::generator::StageGenerator::Comp2009,
        },
    };
    Ok(MarioEnv::Framework(FrameworkEnv {
        maps,
        seconds: time_limit as i32,
        start_power: power.rank(),
    }))
}

/// The Rapier game's task: generated stages at `difficulty`, or one stage file.
fn rapier_task(
    difficulty: i64,
    level: Option<PathBuf>,
    time_limit: i64,
    start_power: dagger_lab::StartPower,
) -> PyResult<MarioEnv> {
    use platformer::rapier::{Physics, RapierEnv, RapierStages, Stage};
    let stages = match level {
        Some(path) => RapierStages::Fixed(std::sync::Arc::new(
            Stage::load(&path).map_err(|e| PyValueError::new_err(format!("level: {e}")))?,
        )),
        None => RapierStages::Generated {
            difficulty: difficulty as u32,
        },
    };
    Ok(MarioEnv::Rapier(RapierEnv {
        stages,
        physics: Physics::default(),
        start_power: dagger_lab::rapier_power(start_power),
        time_limit: Some(time_limit as u32),
    }))
}

/// The expert for `task`: `budget` children a decision, or the game's own number
/// (`platformer::planner::FRAMEWORK_BUDGET`, `platformer::rapier::env::RAPIER_BUDGET`).
fn planner(budget: Option<i64>, task: &MarioEnv) -> PyResult<Planner> {
    let planner = match task {
        MarioEnv::Framework(_) => Planner::default(),
        MarioEnv::Rapier(_) => platformer::rapier::env::planner(),
    };
    Ok(Planner {
        budget: match budget {
            Some(b) => {
                let range = platformer::planner::BUDGET_RANGE;
                let (low, high) = (*range.start() as i64, *range.end() as i64);
                in_range("planner_budget", b, low, high)? as usize
            }
            None => planner.budget,
        },
        ..planner
    })
}

/// How an episode of the platformer stands after a decision: the distance gained (the
/// reward), whether it ended by the game's rules (won, died: terminated) or by its clock
/// (timed out: truncated).
fn platformer_step(task: &MarioEnv, state: &mut MarioEpisode, bits: u32) -> (f64, bool, bool) {
    let before = task.metric(state).value;
    let progress = task.step(state, Action::Buttons(bits & 0b1111));
    let reward = task.metric(state).value - before;
    match progress {
        Progress::Running => (reward, false, false),
        Progress::Done => {
            let timed_out = matches!(task.outcome(state), Some("timeout" | "stuck"));
            (reward, !timed_out, timed_out)
        }
    }
}

/// The platformer's sparse features of `state`: the indices of the features that are set.
fn indices(task: &MarioEnv, state: &MarioEpisode) -> Vec<u32> {
    let mut features = task.feature_space().buffer();
    task.observe(state, &mut features);
    match features {
        Features::Sparse(indices) => indices,
        Features::Dense(_) => unreachable!("platformer features are sparse"),
    }
}

/// The platformer: stages generated from seeds (or one level file), 4 buttons a decision (7
/// ticks of the framework's game, 4.76 a second; 6 steps of the Rapier game, 5 a second),
/// distance travelled; the planner as expert.
#[pyclass(module = "dagger_lab._core")]
struct Platformer {
    task: MarioEnv,
    planner: Planner,
    state: Option<MarioEpisode>,
}

impl Platformer {
    fn state(&self) -> PyResult<&MarioEpisode> {
        self.state
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("call reset() before using the episode"))
    }
}

#[pymethods]
impl Platformer {
    /// Binary features of a state.
    #[classattr]
    const FEATURES: usize = platformer::features::DIM;
    /// The keyword arguments' defaults, for the Python classes' signatures (declared once,
    /// here).
    #[classattr]
    #[allow(non_snake_case)]
    fn DEFAULT_DIFFICULTY() -> i64 {
        default_difficulty()
    }
    #[classattr]
    #[allow(non_snake_case)]
    fn DEFAULT_TIME_LIMIT() -> i64 {
        default_time_limit()
    }
    #[classattr]
    #[allow(non_snake_case)]
    fn DEFAULT_START_POWER() -> &'static str {
        START_POWER.as_str()
    }
    #[classattr]
    #[allow(non_snake_case)]
    fn DEFAULT_GAME() -> &'static str {
        GAME.as_str()
    }
    /// The planner's children a decision when `planner_budget` is `None`, per game.
    #[classattr]
    const FRAMEWORK_PLANNER_BUDGET: usize = platformer::planner::FRAMEWORK_BUDGET;
    #[classattr]
    const RAPIER_PLANNER_BUDGET: usize = platformer::rapier::env::RAPIER_BUDGET;

    #[new]
    #[pyo3(signature = (difficulty = default_difficulty(), level = None, time_limit = default_time_limit(), planner_budget = None, start_power = START_POWER.as_str(), game = GAME.as_str()))]
    fn new(
        difficulty: i64,
        level: Option<PathBuf>,
        time_limit: i64,
        planner_budget: Option<i64>,
        start_power: &str,
        game: &str,
    ) -> PyResult<Self> {
        let task = platformer_task(difficulty, level, time_limit, start_power, game)?;
        Ok(Platformer {
            planner: planner(planner_budget, &task)?,
            task,
            state: None,
        })
    }

    /// Starts the stage `seed` generates (or the level file's stage).
    fn reset(&mut self, seed: u64) {
        self.state = Some(self.task.reset(&episode(seed, Split::Train)));
    }

    /// The indices of the features that are set, ascending.
    fn observe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<u32>>> {
        Ok(PyArray1::from_vec(py, indices(&self.task, self.state()?)))
    }

    /// Holds the buttons `bits` (1 left, 2 right, 4 jump, 8 speed) for one decision; returns
    /// the distance gained, terminated and truncated.
    fn step(&mut self, bits: u32) -> PyResult<(f64, bool, bool)> {
        self.state()?;
        let state = self.state.as_mut().expect("checked above");
        Ok(platformer_step(&self.task, state, bits))
    }

    /// The planner's buttons in the current state, as bits.
    fn expert_action(&self, py: Python<'_>) -> PyResult<u32> {
        let state = self.state()?.clone();
        let (task, planner) = (&self.task, &self.planner);
        let mut rng = imitation::seed::rng(0, &[]);
        let action = py.detach(|| planner.act(task, &state, &mut rng));
        match action {
            Action::Buttons(bits) => Ok(bits),
            other => Err(PyRuntimeError::new_err(format!(
                "the planner chose {other:?}"
            ))),
        }
    }

    /// The screen with its HUD, as an RGB array (height, width, 3).
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let state = self.state()?;
        let image = state.draw();
        let (h, w) = (image.height, image.width);
        PyArray1::from_vec(py, rgb_of_rgba(&image.pixels)).reshape([h, w, 3])
    }

    /// Distance travelled so far.
    #[getter]
    fn distance(&self) -> PyResult<f64> {
        Ok(self.task.metric(self.state()?).value)
    }

    /// How the episode ended (`win`, `pit`, `walker`, `timeout`, ...), or None while it runs.
    #[getter]
    fn outcome(&self) -> PyResult<Option<&'static str>> {
        Ok(self.task.outcome(self.state()?))
    }

    /// The stage's length (its distance when won).
    #[getter]
    fn stage_length(&self) -> PyResult<f64> {
        Ok(f64::from(self.state()?.stage_length()))
    }

    /// Decisions a second of game time, the game's own (Gymnasium's `render_fps`).
    #[getter]
    fn decisions_per_second(&self) -> Option<f64> {
        self.task.decisions_per_second()
    }
}

/// Games a thread steps at least: below this, waking threads costs more than a step.
const GAMES_PER_THREAD: usize = 4;

/// `n` platformer games stepped together on Rust threads, each restarted when its episode
/// ends, writing into arrays the caller allocated once. Game `k` of a vector reset with `seed`
/// plays the stages of seeds `seed + k`, `seed + k + n`, `seed + k + 2n`, ... in turn, whatever
/// the threads.
#[pyclass(module = "dagger_lab._core")]
struct PlatformerVec {
    task: MarioEnv,
    /// Each game and the episodes it has started.
    games: Vec<(MarioEpisode, u64)>,
    seed: u64,
}

impl PlatformerVec {
    /// The first state of game `k`'s episode `episode`.
    fn start(task: &MarioEnv, seed: u64, n: usize, k: usize, episode: u64) -> MarioEpisode {
        let seed = seed
            .wrapping_add(k as u64)
            .wrapping_add(episode.wrapping_mul(n as u64));
        task.reset(&self::episode(seed, Split::Train))
    }
}

#[pymethods]
impl PlatformerVec {
    #[new]
    #[pyo3(signature = (n, difficulty = default_difficulty(), level = None, time_limit = default_time_limit(), start_power = START_POWER.as_str(), game = GAME.as_str()))]
    fn new(
        n: i64,
        difficulty: i64,
        level: Option<PathBuf>,
        time_limit: i64,
        start_power: &str,
        game: &str,
    ) -> PyResult<Self> {
        let n = in_range("n", n, 1, 4096)? as usize;
        let task = platformer_task(difficulty, level, time_limit, start_power, game)?;
        let games = (0..n)
            .map(|k| (PlatformerVec::start(&task, 0, n, k, 0), 1))
            .collect();
        Ok(PlatformerVec {
            task,
            games,
            seed: 0,
        })
    }

    /// Starts game k on the stage of seed `seed + k`, writing every game's features.
    fn reset(
        &mut self,
        py: Python<'_>,
        seed: u64,
        mut observations: PyReadwriteArray2<'_, u8>,
    ) -> PyResult<()> {
        let n = self.games.len();
        let out = dense_rows(&mut observations, n)?;
        let task = &self.task;
        let games = &mut self.games;
        py.detach(|| {
            games
                .par_iter_mut()
                .zip(out.par_chunks_mut(platformer::features::DIM))
                .enumerate()
                .with_min_len(GAMES_PER_THREAD)
                .for_each(|(k, (game, row))| {
                    *game = (PlatformerVec::start(task, seed, n, k, 0), 1);
                    write_dense(task, &game.0, row);
                });
        });
        self.seed = seed;
        Ok(())
    }

    /// Steps every game with its buttons (`actions[k]`: 4 values, nonzero pressed, in the order
    /// left, right, jump, speed), writing each game's features, reward (distance gained),
    /// terminated, truncated and, where its episode ended, its final distance (NaN elsewhere);
    /// a game whose episode ended starts its next one, and its row of `observations` is that
    /// episode's first.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray2<'_, u8>,
        mut observations: PyReadwriteArray2<'_, u8>,
        mut rewards: PyReadwriteArray1<'_, f64>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
        mut final_distance: PyReadwriteArray1<'_, f64>,
    ) -> PyResult<()> {
        let n = self.games.len();
        if actions.shape() != [n, 4] {
            return Err(bad(
                "actions",
                &format!("an array of shape ({n}, 4)"),
                format!("{:?}", actions.shape()),
            ));
        }
        let actions = actions
            .as_slice()
            .map_err(|e| bad("actions", "a contiguous array", e))?;
        let out = dense_rows(&mut observations, n)?;
        let columns = [
            ("rewards", rewards.len()),
            ("terminated", terminated.len()),
            ("truncated", truncated.len()),
            ("final_distance", final_distance.len()),
        ];
        for (name, len) in columns {
            if len != n {
                return Err(bad(name, &format!("an array of {n}"), len));
            }
        }
        let contiguous = |name: &'static str| move |e| bad(name, "a contiguous array", e);
        let rewards = rewards.as_slice_mut().map_err(contiguous("rewards"))?;
        let terminated = terminated
            .as_slice_mut()
            .map_err(contiguous("terminated"))?;
        let truncated = truncated.as_slice_mut().map_err(contiguous("truncated"))?;
        let finals = final_distance
            .as_slice_mut()
            .map_err(contiguous("final_distance"))?;
        let (task, seed) = (&self.task, self.seed);
        let games = &mut self.games;
        py.detach(|| {
            games
                .par_iter_mut()
                .zip(out.par_chunks_mut(platformer::features::DIM))
                .zip(actions.par_chunks(4))
                .zip(rewards.par_iter_mut())
                .zip(terminated.par_iter_mut())
                .zip(truncated.par_iter_mut())
                .zip(finals.par_iter_mut())
                .enumerate()
                .with_min_len(GAMES_PER_THREAD)
                .for_each(
                    |(k, ((((((game, row), buttons), reward), term), trunc), last))| {
                        let bits = buttons
                            .iter()
                            .enumerate()
                            .fold(0, |bits, (b, &v)| bits | u32::from(v != 0) << b);
                        (*reward, *term, *trunc) = platformer_step(task, &mut game.0, bits);
                        *last = f64::NAN;
                        if *term || *trunc {
                            *last = task.metric(&game.0).value;
                            *game = (PlatformerVec::start(task, seed, n, k, game.1), game.1 + 1);
                        }
                        write_dense(task, &game.0, row);
                    },
                );
        });
        Ok(())
    }

    /// Games stepped together.
    fn __len__(&self) -> usize {
        self.games.len()
    }
}

/// The rows of an `(n, FEATURES)` array of bytes, checked.
fn dense_rows<'a>(array: &'a mut PyReadwriteArray2<'_, u8>, n: usize) -> PyResult<&'a mut [u8]> {
    let shape = array.shape().to_vec();
    if shape != [n, platformer::features::DIM] {
        return Err(bad(
            "observations",
            &format!(
                "a uint8 array of shape ({n}, {})",
                platformer::features::DIM
            ),
            format!("{shape:?}"),
        ));
    }
    array
        .as_slice_mut()
        .map_err(|e| bad("observations", "a contiguous array", e))
}

/// Writes `state`'s features into `row` as 0s and 1s.
fn write_dense(task: &MarioEnv, state: &MarioEpisode, row: &mut [u8]) {
    row.fill(0);
    for i in indices(task, state) {
        row[i as usize] = 1;
    }
}

/// The kart: laps of a track floating in space at fixed speed, steering at 5 Hz from the
/// rendered view's 1,425 LAB features, falls counted; pure pursuit as expert.
#[pyclass(module = "dagger_lab._core")]
struct Kart {
    task: KartEnv,
    expert: PurePursuit,
    state: Option<KartState>,
}

impl Kart {
    fn state(&self) -> PyResult<&KartState> {
        self.state
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("call reset() before using the episode"))
    }
}

#[pymethods]
impl Kart {
    /// Features of a state.
    #[classattr]
    const FEATURES: usize = kart::render::FEATURES;

    #[new]
    #[pyo3(signature = (track = "star".to_string(), laps = 1, random_start = false))]
    fn new(py: Python<'_>, track: String, laps: i64, random_start: bool) -> PyResult<Self> {
        let laps = in_range("laps", laps, 1, 100)?;
        let track = Track::named_or_file(&track)
            .map_err(|e| PyValueError::new_err(format!("track: {e}")))?;
        let mut task = py
            .detach(|| KartEnv::new(track, laps as u32))
            .map_err(|e| {
                PyRuntimeError::new_err(format!("cannot start the kart's renderer: {e}"))
            })?;
        task.random_starts = random_start;
        Ok(Kart {
            task,
            expert: PurePursuit::default(),
            state: None,
        })
    }

    /// Starts an episode: on the start line, or (with `random_start`) at a point of the track
    /// drawn from `seed`.
    fn reset(&mut self, seed: u64) {
        // Only validation and test episodes start off the line (see KartEnv::random_starts).
        self.state = Some(self.task.reset(&episode(seed, Split::Test)));
    }

    /// The rendered view's 1,425 LAB features.
    fn observe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let state = self.state()?.clone();
        let task = &self.task;
        let values = py.detach(|| {
            let mut features = task.feature_space().buffer();
            task.observe(&state, &mut features);
            match features {
                Features::Dense(values) => values,
                Features::Sparse(_) => unreachable!("kart features are dense"),
            }
        });
        Ok(PyArray1::from_vec(py, values))
    }

    /// Holds `steering` (in [-1, 1]) for one decision; returns minus the falls it caused,
    /// terminated (the laps are done) and truncated (three times a clean drive's decisions).
    fn step(&mut self, steering: f64) -> PyResult<(f64, bool, bool)> {
        if !steering.is_finite() {
            return Err(bad("steering", "a finite number", steering));
        }
        self.state()?;
        let state = self.state.as_mut().expect("checked above");
        let falls = state.kart.falls;
        let progress = self.task.step(state, Action::Continuous(steering as f32));
        let reward = -f64::from(state.kart.falls - falls);
        let done = progress == Progress::Done;
        let laps_done = state.kart.laps(&self.task.track) >= self.task.laps;
        Ok((reward, done && laps_done, done && !laps_done))
    }

    /// Pure pursuit's steering in the current state.
    fn expert_action(&self) -> PyResult<f64> {
        let mut rng = imitation::seed::rng(0, &[]);
        match self.expert.act(&self.task, self.state()?, &mut rng) {
            Action::Continuous(steering) => Ok(f64::from(steering)),
            other => Err(PyRuntimeError::new_err(format!(
                "pure pursuit chose {other:?}"
            ))),
        }
    }

    /// The 800x600 chase view, as an RGB array (600, 800, 3).
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let state = self.state()?.clone();
        let (w, h) = kart::render::FRAME;
        let task = &self.task;
        let rgba = py
            .detach(|| {
                task.renderer()
                    .render(&task.track, &state.kart, kart::render::FRAME)
            })
            .map_err(|e| PyRuntimeError::new_err(format!("rendering failed: {e}")))?;
        PyArray1::from_vec(py, rgb_of_rgba(&rgba)).reshape([h as usize, w as usize, 3])
    }

    /// Falls so far.
    #[getter]
    fn falls(&self) -> PyResult<u32> {
        Ok(self.state()?.kart.falls)
    }

    /// Metres driven along the centre line.
    #[getter]
    fn progress(&self) -> PyResult<f64> {
        Ok(self.state()?.kart.progress)
    }

    /// The graphics adapter the renderer found.
    #[getter]
    fn adapter(&self) -> String {
        self.task.renderer().adapter.clone()
    }

    /// Decisions a second of game time, the game's own (Gymnasium's `render_fps`).
    #[getter]
    fn decisions_per_second(&self) -> Option<f64> {
        self.task.decisions_per_second()
    }
}

/// RGB bytes of RGBA ones (the alpha dropped).
fn rgb_of_rgba(rgba: &[u8]) -> Vec<u8> {
    rgba.chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect()
}

/// Runs the lab's command line (`args` without the program's name) in this process, the GIL
/// released: what `dagger-lab ARGS...` does, the same files byte for byte. Its progress and
/// tables go to the process's stdout and stderr; an error raises `RuntimeError` with the
/// command line's message.
#[pyfunction]
fn cli(py: Python<'_>, args: Vec<String>) -> PyResult<()> {
    dagger_lab::rasterise_on_the_calling_thread();
    let line: Vec<String> = std::iter::once("dagger-lab".to_string())
        .chain(args)
        .collect();
    py.detach(|| dagger_lab::run_from(line, dagger_lab::Workers::Own))
        .map_err(|e| PyRuntimeError::new_err(format!("{e:#}")))
}

/// The file-name-safe form of an algorithm's name in a run's files (`smile:0.1` ->
/// `smile-0.1`).
#[pyfunction]
fn file_stem(algo: &str) -> String {
    dagger_lab::file_stem(algo)
}

/// The module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Platformer>()?;
    m.add_class::<PlatformerVec>()?;
    m.add_class::<Kart>()?;
    train::register(m)?;
    m.add_function(wrap_pyfunction!(cli, m)?)?;
    m.add_function(wrap_pyfunction!(file_stem, m)?)?;
    Ok(())
}
