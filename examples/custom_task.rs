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
    Action, ActionSpace, Algorithm, Budget, Env, EpisodeMetric, EpisodeSpec, Expert, FeatureSpace,
    Features, Progress, Summary, TrainConfig,
};

/// Steps of a walk, and how far off the middle is a fall.
const STEPS: u32 = 60;
const EDGE: i32 = 4;

/// The game: no data of its own; everything about a walk is in its state.
struct CliffPath;

/// One walk: where you stand, how far you got, and the seed its bends and gusts come from.
#[derive(Clone)]
struct Walk {
    offset: i32,
    step: u32,
    seed: u64,
    fell: bool,
}

impl Walk {
    /// The bend under step `step`: -1, 0 or 1 (a function of the walk's seed).
    fn bend(&self, step: u32) -> i32 {
        (derive(self.seed, &[u64::from(step), 1]) % 3) as i32 - 1
    }

    /// The gust at step `step`: one time in three, a step left or right.
    fn gust(&self, step: u32) -> i32 {
        match derive(self.seed, &[u64::from(step), 2]) % 6 {
            0 => -1,
            1 => 1,
            _ => 0,
        }
    }
}

impl Env for CliffPath {
    type State = Walk;

    fn feature_space(&self) -> FeatureSpace {
        let offsets = (2 * EDGE - 1) as usize;
        FeatureSpace::SparseBinary { dim: offsets * 3 }
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Classes(5)
    }

    fn metric_name(&self) -> &'static str {
        "steps"
    }

    fn higher_is_better(&self) -> bool {
        true
    }

    fn reset(&self, episode: &EpisodeSpec) -> Walk {
        Walk {
            offset: 0,
            step: 0,
            seed: episode.seed,
            fell: false,
        }
    }

    fn observe(&self, walk: &Walk, features: &mut Features) {
        let Features::Sparse(set) = features else {
            unreachable!("sparse features")
        };
        // One feature for the pair (where you stand, the next bend).
        let cell = (walk.offset + EDGE - 1) as u32 * 3 + (walk.bend(walk.step) + 1) as u32;
        set.clear();
        set.push(cell);
    }

    fn step(&self, walk: &mut Walk, action: Action) -> Progress {
        let Action::Class(class) = action else {
            panic!("a class action, not {action:?}")
        };
        let moved = class as i32 - 2;
        walk.offset += moved - walk.bend(walk.step) + walk.gust(walk.step);
        walk.step += 1;
        walk.fell = walk.offset.abs() >= EDGE;
        if walk.fell || walk.step == STEPS {
            Progress::Done
        } else {
            Progress::Running
        }
    }

    fn metric(&self, walk: &Walk) -> EpisodeMetric {
        EpisodeMetric {
            value: f64::from(walk.step),
            weight: 1.0,
        }
    }

    fn outcome(&self, walk: &Walk) -> Option<&'static str> {
        Some(if walk.fell { "fell" } else { "walked" })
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
    let learner = learners::Multiclass::default();
    let config = TrainConfig {
        iterations: 8,
        budget: Budget::Points(300),
        validation: Budget::Episodes(50),
        test: Budget::Episodes(200),
        diagnostics: Budget::Episodes(0),
        seed: 1,
        eval_seed: None,
        mixture: Default::default(),
        update: imitation::Update::Refit,
    };
    let mut rows = Vec::new();
    for name in ["sup", "dagger"] {
        let algorithm: Algorithm = name.parse()?;
        let trained = imitation::train(&env, &expert, &learner, &algorithm, &config)?;
        let test = |k: usize| trained.records[k].test;
        let picked = trained.selected_iteration;
        let scores = [
            test(0),
            test(trained.records.len() - 1),
            test(picked as usize - 1),
        ];
        rows.push((name, scores, picked));
    }
    Ok(rows)
}

fn main() -> anyhow::Result<()> {
    println!("| algorithm | iteration 1 | last iteration | returned (95% CI) |");
    println!("|---|---|---|---|");
    for (name, [first, last, returned], picked) in results()? {
        let (low, high) = (returned.ci_low, returned.ci_high);
        println!(
            "| {name} | {:.1} | {:.1} | {:.1} [{low:.1}, {high:.1}] (iteration {picked}) |",
            first.mean, last.mean, returned.mean
        );
    }
    Ok(())
}

#[test]
fn dagger_walks_the_path_where_supervised_learning_falls() {
    let rows = results().unwrap();
    let (sup, dagger) = (rows[0].1[2], rows[1].1[2]);
    assert!(
        dagger.ci_low > sup.ci_high,
        "sup {sup:?}, dagger {dagger:?}"
    );
}
