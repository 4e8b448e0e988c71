//! `dagger-lab bench`: speed benchmarks that print a table or JSON lines.
//!
//! One module a bench (`framework`, `kart_frames`, `learner_fits`, `planner`, `platformer`); the
//! timing and the Java side they share are here.

mod framework;
mod kart_frames;
mod learner_fits;
mod planner;
mod platformer;
use framework::framework_bench;
pub use framework::FrameworkBenchArgs;
use kart_frames::kart_bench;
pub use kart_frames::KartBenchArgs;
use learner_fits::learners_bench;
pub use learner_fits::LearnerBenchArgs;

use std::time::Instant;

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};

use crate::results::median;

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchWhat,
}

#[derive(Subcommand, Debug)]
pub enum BenchWhat {
    /// Fit times of the base learners on synthetic data with a planted linear model.
    Learners(LearnerBenchArgs),
    /// Kart rendering: full 800x600 frames with readback, and complete feature vectors, per second.
    Kart(KartBenchArgs),
    /// The framework's Mario (our port) on one thread, beside the Java game with `--java`:
    /// ticks a second replaying recorded games, and clone-plus-tick a second.
    Framework(FrameworkBenchArgs),
    /// The planner's cost on one thread, ms a decision and a game second, on generated stages
    /// and level files, beside the framework's A* in the Java game with `--java`.
    Planner(planner::PlannerBenchArgs),
    /// The Mario games' speed on one thread, side by side: the Rapier game with and without
    /// its objects and the framework's, game frames a second and a state's copy (or restore)
    /// plus a step a second, on the planner's decisions.
    Platformer(platformer::PlatformerBenchArgs),
}

/// Checks, before anything is played, what `--java` needs: a checkout of the framework and the
/// lab's Java tool beside it (in `tools/marioai/`, found from the repository's root).
fn check_java_side(framework: &std::path::Path, tool: &std::path::Path) -> Result<()> {
    anyhow::ensure!(
        framework.join("src/engine").is_dir(),
        "{}/src/engine not found: --java takes a checkout of amidos2006/Mario-AI-Framework",
        framework.display()
    );
    anyhow::ensure!(
        tool.exists(),
        "{} not found: run from the repository's root",
        tool.display()
    );
    Ok(())
}

/// A scratch folder removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(prefix: &str) -> Result<TempDir> {
        let path = std::env::temp_dir().join(format!("{prefix}-{}", std::process::id()));
        std::fs::create_dir_all(&path)
            .with_context(|| format!("cannot create {}", path.display()))?;
        Ok(TempDir(path))
    }

    fn path(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

pub fn run(args: &BenchArgs) -> Result<()> {
    match &args.what {
        BenchWhat::Learners(a) => learners_bench(a),
        BenchWhat::Kart(a) => kart_bench(a),
        BenchWhat::Framework(a) => framework_bench(a),
        BenchWhat::Planner(a) => planner::run(a),
        BenchWhat::Platformer(a) => platformer::run(a),
    }
}

/// Times `fit` `repeats` times, returns the median seconds and the last model.
fn time<M>(repeats: u32, mut fit: impl FnMut() -> M) -> (f64, M) {
    let mut times = Vec::new();
    let mut model = None;
    for _ in 0..repeats {
        let start = Instant::now();
        model = Some(fit());
        times.push(start.elapsed().as_secs_f64());
    }
    (median(&mut times), model.expect("repeats >= 1"))
}
