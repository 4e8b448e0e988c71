//! Supervised learning against DAgger on the Mario AI Framework's game (`platformer::framework`)
//! through the library alone: the lab's learner (4 linear SVMs, dual solver, lambda 1e-4, jump
//! weighted 4) and the planner, on generated stages at difficulty 1 started in fire, 60 s on
//! the framework's timer. Prints each iteration's test distance with its 95% interval.
//!
//!     cargo run --release --example framework_mario -- [iterations] [points] [test stages] [seed]

use imitation::{train, Algorithm, BetaSchedule, Budget, TrainConfig};
use learners::{LinearSvm, Solver, SvmParams};
use platformer::framework::FrameworkEnv;
use platformer::planner::Planner;

fn main() -> anyhow::Result<()> {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let arg = |i: usize, default: u64| args.get(i).copied().unwrap_or(default);
    let (iterations, points, test, seed) = (arg(0, 10), arg(1, 2_000), arg(2, 100), arg(3, 1));
    let env = FrameworkEnv::generated(1);
    let learner = LinearSvm {
        params: SvmParams {
            lambda: 1e-4,
            ..SvmParams::default()
        },
        solver: Solver::Dual {
            max_passes: 1000,
            eps: 1.0,
        },
        positive_weights: {
            let mut weights = [1.0; learners::svm::WEIGHTED_BUTTONS];
            weights[platformer::Buttons::JUMP_BIT] = 4.0;
            weights
        },
    };
    let config = TrainConfig {
        iterations: iterations as u32,
        budget: Budget::Points(points as usize),
        validation: Budget::Episodes(20),
        test: Budget::Episodes(test as usize),
        diagnostics: Budget::Episodes(0),
        seed,
        eval_seed: None,
        mixture: Default::default(),
        update: imitation::Update::Refit,
    };
    println!("algorithm  iteration  points  distance  95% interval  outcomes");
    for algorithm in [
        Algorithm::Supervised,
        Algorithm::Dagger(BetaSchedule::FirstOnly),
    ] {
        let trained = train(&env, &Planner::default(), &learner, &algorithm, &config)?;
        for r in &trained.records {
            let outcomes: Vec<String> =
                r.outcomes.iter().map(|(o, n)| format!("{o} {n}")).collect();
            println!(
                "{:>9}  {:>9}  {:>6}  {:>8.0}  [{:.0}, {:.0}]  {}",
                algorithm.to_string(),
                r.iteration,
                r.data_points,
                r.test.mean,
                r.test.ci_low,
                r.test.ci_high,
                outcomes.join(", ")
            );
        }
        println!(
            "{algorithm}: returned iteration {}",
            trained.selected_iteration
        );
    }
    Ok(())
}
