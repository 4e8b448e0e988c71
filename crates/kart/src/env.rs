//! The kart as an imitation-learning environment: the state is the kart on a track, the
//! features are the rendered view's 1,425 LAB numbers, the action is the steering, and the
//! metric is falls per lap.

use std::sync::{Mutex, PoisonError, TryLockError};

use imitation::{
    Action, ActionSpace, Env, EpisodeMetric, EpisodeSpec, Expert, FeatureSpace, Features, Progress,
    Split,
};

use crate::render::{RenderError, Renderer, FEATURES};
use crate::sim::{decision_limit, Dynamics, HumanLike, Kart, PurePursuit, MAX_HUMAN_DELAY};
use crate::track::Track;

/// Laps on one track; every episode starts at the start line.
pub struct KartEnv {
    /// The track.
    pub track: Track,
    /// The kart's dynamics.
    pub dynamics: Dynamics,
    /// Laps an episode lasts.
    pub laps: u32,
    /// Whether validation and test episodes start at a point of the track drawn from the
    /// episode's seed (a little off the centre line and its heading), rather than on the start
    /// line. Training laps always start on the line, as the paper's demonstrations did.
    pub random_starts: bool,
    /// The renderer, and more for frames wanted while it is busy (one per worker thread at
    /// most): frames render side by side, about 1.5 times the feature vectors a second of one
    /// renderer on 2 cores (`bench kart`). Rendering is a pure function of the state, so which
    /// renderer draws a frame does not change it.
    renderer: Mutex<Renderer>,
    spares: Mutex<Vec<Renderer>>,
}

/// An episode: the kart, how many decisions it has made, and the karts before it (what a
/// human-like driver with a reaction time sees).
#[derive(Clone, Debug)]
pub struct KartState {
    /// The kart.
    pub kart: Kart,
    /// Decisions taken.
    pub decisions: u64,
    /// The kart 1, 2, ... decisions ago (the first kart of the episode before there were as
    /// many decisions).
    pub before: [Kart; MAX_HUMAN_DELAY],
}

impl KartState {
    /// The kart as it was `delay` decisions ago (0: now; at most [`MAX_HUMAN_DELAY`]).
    pub fn seen(&self, delay: usize) -> &Kart {
        match delay {
            0 => &self.kart,
            d => &self.before[d.min(MAX_HUMAN_DELAY) - 1],
        }
    }
}

impl KartEnv {
    /// A task of `laps` laps on `track`, with a renderer for its features.
    pub fn new(track: Track, laps: u32) -> Result<KartEnv, RenderError> {
        let renderer = Mutex::new(Renderer::new(&track)?);
        Ok(KartEnv {
            track,
            dynamics: Dynamics::default(),
            laps: laps.max(1),
            random_starts: false,
            renderer,
            spares: Mutex::new(Vec::new()),
        })
    }

    /// How many renderers the env has opened (one, and one more for each frame that was
    /// wanted while all were busy).
    pub fn renderers_opened(&self) -> usize {
        1 + self
            .spares
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .len()
    }

    /// The task's renderer (for full frames of an episode, as `frames kart` draws them).
    pub fn renderer(&self) -> std::sync::MutexGuard<'_, Renderer> {
        self.renderer
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Decisions after which an episode stops even if its laps are not done (3x a clean drive).
    fn max_decisions(&self) -> u64 {
        decision_limit(&self.track, &self.dynamics, self.laps)
    }
}

impl Env for KartEnv {
    type State = KartState;

    fn feature_space(&self) -> FeatureSpace {
        FeatureSpace::Dense { dim: FEATURES }
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Continuous
    }

    fn metric_name(&self) -> &'static str {
        "falls_per_lap"
    }

    fn higher_is_better(&self) -> bool {
        false
    }

    fn decisions_per_second(&self) -> Option<f64> {
        Some(crate::sim::CONTROL_HZ)
    }

    fn reset(&self, episode: &EpisodeSpec) -> KartState {
        let kart = if self.random_starts && episode.split != Split::Train {
            use rand::Rng as _;
            let mut rng = imitation::seed::rng(episode.seed, &[imitation::seed::salt::KART_START]);
            let k = rng.random_range(0..self.track.samples().len());
            let half = self.track.samples()[k].width / 2.0;
            Kart::at_sample(
                &self.track,
                k,
                rng.random_range(-0.3..=0.3) * half,
                rng.random_range(-0.1..=0.1),
            )
        } else {
            Kart::at_start(&self.track)
        };
        KartState {
            kart,
            decisions: 0,
            before: [kart; MAX_HUMAN_DELAY],
        }
    }

    fn observe(&self, state: &KartState, features: &mut Features) {
        let Features::Dense(values) = features else {
            unreachable!("kart features are dense")
        };
        let lab = match self.renderer.try_lock() {
            Ok(mut renderer) => renderer.features(&self.track, &state.kart),
            Err(TryLockError::Poisoned(poisoned)) => {
                poisoned.into_inner().features(&self.track, &state.kart)
            }
            Err(TryLockError::WouldBlock) => {
                let spare = self
                    .spares
                    .lock()
                    .unwrap_or_else(PoisonError::into_inner)
                    .pop();
                let mut renderer = match spare {
                    Some(r) => r,
                    None => Renderer::new(&self.track)
                        .unwrap_or_else(|e| panic!("opening another renderer failed: {e}")),
                };
                let lab = renderer.features(&self.track, &state.kart);
                self.spares
                    .lock()
                    .unwrap_or_else(PoisonError::into_inner)
                    .push(renderer);
                lab
            }
        }
        .unwrap_or_else(|e| panic!("rendering failed mid-episode: {e}"));
        values.copy_from_slice(&lab);
    }

    fn step(&self, state: &mut KartState, action: Action) -> Progress {
        let steering = action
            .as_continuous()
            .map(f64::from)
            .unwrap_or_else(|| panic!("the kart takes a steering number, not {action:?}"));
        state.before.rotate_right(1);
        state.before[0] = state.kart;
        state.kart.decide(&self.track, &self.dynamics, steering);
        state.decisions += 1;
        if state.kart.laps(&self.track) >= self.laps || state.decisions >= self.max_decisions() {
            Progress::Done
        } else {
            Progress::Running
        }
    }

    fn metric(&self, state: &KartState) -> EpisodeMetric {
        let laps = (state.kart.progress / self.track.length()).max(0.25);
        EpisodeMetric {
            value: f64::from(state.kart.falls) / laps,
            weight: 1.0,
        }
    }
}

impl Expert<KartEnv> for PurePursuit {
    fn act(&self, env: &KartEnv, state: &KartState, _: &mut imitation::seed::Rng) -> Action {
        Action::Continuous(self.steer(&env.track, &env.dynamics, &state.kart) as f32)
    }
}

impl Expert<KartEnv> for HumanLike {
    fn act(&self, env: &KartEnv, state: &KartState, rng: &mut imitation::seed::Rng) -> Action {
        let gauss = imitation::seed::normal(rng);
        let seen = state.seen(self.delay);
        Action::Continuous(self.steer(&env.track, &env.dynamics, seen, gauss) as f32)
    }

    /// Its aim: the steering of what it sees (late), before the hand's noise.
    fn intends(&self, env: &KartEnv, state: &KartState, _: &imitation::Query) -> Option<Action> {
        let seen = state.seen(self.delay);
        Some(Action::Continuous(
            self.steer(&env.track, &env.dynamics, seen, 0.0) as f32,
        ))
    }
}

/// Who labels the kart's states: the pure-pursuit controller (noise-free, the same lap every
/// time) or a human-like driver built on it (like the paper's demonstrator, a person).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Demonstrator {
    /// Pure pursuit of the centre line.
    Pursuit(PurePursuit),
    /// Pure pursuit seen late and steered with a noisy hand.
    Human(HumanLike),
}

impl Expert<KartEnv> for Demonstrator {
    fn act(&self, env: &KartEnv, state: &KartState, rng: &mut imitation::seed::Rng) -> Action {
        match self {
            Demonstrator::Pursuit(pursuit) => pursuit.act(env, state, rng),
            Demonstrator::Human(human) => human.act(env, state, rng),
        }
    }

    fn intends(
        &self,
        env: &KartEnv,
        state: &KartState,
        query: &imitation::Query,
    ) -> Option<Action> {
        match self {
            Demonstrator::Pursuit(_) => None,
            Demonstrator::Human(human) => human.intends(env, state, query),
        }
    }
}
