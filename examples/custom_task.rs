//! A task of your own in one file, through the library's public API: a small game, its expert,
//! a learner, and DAgger against supervised learning, as a results table.
//!
//! The game: walk a winding cliff path for 60 steps. Each step the path bends under you (left,
//! not at all, or right; you see the next bend coming) and one time in three a gust pushes you
//! a step aside; you step one or two steps left or right, or stay. Four steps off the middle,
//! you fall. The expert also feels the gust coming and never leaves the middle; the learner (a
//! linear SVM over one feature per pair of offset and bend) cannot feel it, and drifts.
//! Supervised learning trains only on the expert's states, all in the middle, so its player
//! does not know the way back from anywhere else; DAgger's trains where its own player drifted.
//!
//!     cargo run --release --example custom_task

use imitation::seed::{derive, Rng};
use imitation::{
    Action, ActionSpace, Budget, Env, EpisodeMetric, EpisodeSpec, Expert, FeatureSpace, Features,
    Progress, Summary, TrainConfig,
};

/// Steps of a walk, and how far off the middle is a fall.
const STEPS: u32 = 60;
const EDGE: i32 = 4;
/// A feature for each pair of offset (off the edge is a fall) and bend.
const CELLS: usize = (2 * EDGE as usize - 1) * 3;

/// The game: no data of its own; everything about a walk is in its state.
struct CliffPath;

/// One walk: where you stand, how far you got, and the seed its bends and gusts come from
/// (four steps off the middle, it has fallen).
#[derive(Clone, Default)]
struct Walk {
    offset: i32,
    step: u32,
    seed: u64,
}

impl Walk {
    /// The bend under step `step`: -1, 0 or 1 (a function of the walk's seed).
    fn bend(&self, step: u32) -> i32 {
        (derive(self.seed, &[u64::from(step), 1]) % 3) as i32 - 1
    }

    /// The gust at step `step`: one time in three, a step left or right.
    fn gust(&self, step: u32) -> i32 {
        [-1, 1, 0, 0, 0, 0][(derive(self.seed, &[u64::from(step), 2]) % 6) as usize]
    }
}

impl Env for CliffPath {
    type State = Walk;

    fn feature_space(&self) -> FeatureSpace {
        FeatureSpace::SparseBinary { dim: CELLS }
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Classes(5)
    }

    // The score is the steps walked: `metric_name` and `higher_is_better` keep their defaults
    // ("score", higher is better).
    fn reset(&self, episode: &EpisodeSpec) -> Walk {
        Walk {
            seed: episode.seed,
            ..Walk::default()
        }
    }

    fn observe(&self, walk: &Walk, features: &mut Features) {
        // One feature for the pair (where you stand, the next bend).
        let cell = (walk.offset + EDGE - 1) as u32 * 3 + (walk.bend(walk.step) + 1) as u32;
        *features = Features::Sparse(vec![cell]);
    }

    fn step(&self, walk: &mut Walk, action: Action) -> Progress {
        let moved = action.as_class().expect("a class action") as i32 - 2;
        walk.offset += moved - walk.bend(walk.step) + walk.gust(walk.step);
        walk.step += 1;
        Progress::done_if(walk.offset.abs() >= EDGE || walk.step == STEPS)
    }

    fn metric(&self, walk: &Walk) -> EpisodeMetric {
        EpisodeMetric::of(f64::from(walk.step))
    }

    fn outcome(&self, walk: &Walk) -> Option<&'static str> {
        let fell = walk.offset.abs() >= EDGE;
        Some(if fell { "fell" } else { "walked" })
    }
}

/// The expert sees the whole state, the coming gust too (the learner does not): it steps so
/// as to cancel the bend and the gust and head for the middle (it never leaves it).
struct Guide;

impl Expert<CliffPath> for Guide {
    fn act(&self, _: &CliffPath, walk: &Walk, _: &mut Rng) -> Action {
        let after = walk.offset - walk.bend(walk.step) + walk.gust(walk.step);
        Action::Class((2 - after).clamp(0, 4) as u32)
    }
}

/// Each algorithm's test score at its first and last iteration and for the policy it returns.
fn results() -> anyhow::Result<Vec<(&'static str, [Summary; 3], u32)>> {
    let (env, expert) = (CliffPath, Guide);
    imitation::check_env(&env, &expert, imitation::CheckSize::default())?;
    let config = TrainConfig {
        iterations: 8,
        budget: Budget::Points(300),
        validation: Budget::Episodes(50),
        test: Budget::Episodes(200),
        ..TrainConfig::default()
    };
    let learner = learners::Multiclass::default();
    ["sup", "dagger"]
        .into_iter()
        .map(|name| {
            let trained = imitation::train(&env, &expert, &learner, &name.parse()?, &config)?;
            let (tests, picked) = (&trained.records, trained.selected_iteration);
            let at = |k: usize| tests[k].test;
            let last = tests.len() - 1;
            Ok((name, [at(0), at(last), at(picked as usize - 1)], picked))
        })
        .collect()
}

fn main() -> anyhow::Result<()> {
    println!("| algorithm | iteration 1 | last iteration | returned (95% CI) |\n|---|---|---|---|");
    for (name, [first, last, returned], picked) in results()? {
        println!(
            "| {name} | {:.1} | {:.1} | {:.1} [{:.1}, {:.1}] (iteration {picked}) |",
            first.mean, last.mean, returned.mean, returned.ci_low, returned.ci_high
        );
    }
    Ok(())
}

#[test]
fn dagger_walks_the_path_where_supervised_learning_falls() {
    let rows = results().unwrap();
    let (sup, dagger) = (rows[0].1[2], rows[1].1[2]);
    assert!(dagger.ci_low > sup.ci_high, "{sup:?} {dagger:?}");
}
