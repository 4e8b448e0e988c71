//! Why SMILe falls as often as it does on the kart: a saved SMILe policy (a mixture of one
//! ridge model per iteration) on the test laps of a run (as `dagger-lab kart` numbers them),
//! played four ways: as the lab plays it (a component drawn at every decision); with one
//! component drawn per lap (the expected falls, from each component on every lap); steering
//! with the mixture's weighted mean; and each component alone, with its weight.
//!
//!     cargo run --release --example kart_smile -- results/kart/policy-smile-0.1.json [track] [laps] [seed]

use std::sync::Arc;

use imitation::{Budget, FeatureRow, LearnedPolicy, Policy, Split};
use kart::{KartEnv, PurePursuit, Track};
use learners::model_file::SavedModel;

/// The mixture's weighted mean steering.
struct Averaged(Vec<(f64, Arc<SavedModel>)>);

impl Policy for Averaged {
    fn act(&self, features: FeatureRow<'_>) -> imitation::Action {
        let steering: f64 = self
            .0
            .iter()
            .map(|(w, m)| w * f64::from(m.act(features).as_continuous().unwrap_or(0.0)))
            .sum();
        imitation::Action::Continuous(steering as f32)
    }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        anyhow::bail!("usage: kart_smile POLICY.json [track] [laps] [seed]");
    };
    let policy = learners::model_file::load_policy(std::path::Path::new(path))?.to_policy();
    let LearnedPolicy::Mixture(parts) = &policy else {
        anyhow::bail!("{path}: not a mixture (SMILe or SEARN) policy");
    };
    let track = Track::named_or_file(args.get(1).map_or("star", String::as_str))?;
    let laps: usize = args.get(2).map_or(Ok(6), |s| s.parse())?;
    let seed: u64 = args.get(3).map_or(Ok(1), |s| s.parse())?;
    let mut task = KartEnv::new(track, 1)?;
    task.random_starts = true;
    let expert = PurePursuit::default();
    let falls = |policy: &LearnedPolicy<SavedModel>| -> Vec<f64> {
        imitation::train::evaluate(
            &task,
            &expert,
            policy,
            Split::Test,
            Budget::Episodes(laps),
            seed,
        )
        .iter()
        .map(|m| m.value)
        .collect()
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    println!("{} components, {laps} test laps (seed {seed})", parts.len());
    println!(
        "drawn at every decision: {:.2} falls a lap",
        mean(&falls(&policy))
    );
    let mut per_lap = 0.0;
    let mut alone = Vec::new();
    for (k, (weight, model)) in parts.iter().enumerate() {
        let f = mean(&falls(&LearnedPolicy::Single(Arc::clone(model))));
        per_lap += weight * f;
        alone.push((k + 1, *weight, f));
    }
    println!("drawn once a lap (expected): {per_lap:.2} falls a lap");
    // The averaged policy is not a SavedModel: play it through a one-model mixture of its own.
    let averaged = Averaged(parts.clone());
    let metrics = imitation::train::evaluate(
        &task,
        &expert,
        &LearnedPolicy::Single(Arc::new(averaged)),
        Split::Test,
        Budget::Episodes(laps),
        seed,
    );
    let avg: Vec<f64> = metrics.iter().map(|m| m.value).collect();
    println!("weighted mean steering: {:.2} falls a lap", mean(&avg));
    println!("component  weight  falls a lap alone");
    for (k, w, f) in alone {
        println!("{k:9}  {w:6.3}  {f:6.2}");
    }
    Ok(())
}
