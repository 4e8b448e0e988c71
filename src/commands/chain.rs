//! `dagger-lab chain`: every algorithm on Kääriäinen's chain, as learning curves in the shared
//! results format. Seconds to run, so it is the quick way to see the trainers at work.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use imitation::theory::{Chain, ChainExpert, MajorityLearner};
use imitation::{Algorithm, Budget, Env, TrainConfig};

use crate::plot::{learning_curves, XAxis};
use crate::results::{print_table, write_results, ResultRow};
use crate::run_folder::claim_out_dir;

#[derive(Args, Debug)]
pub struct ChainArgs {
    /// Algorithms, comma-separated: sup, dagger, dagger:P, smile:A, searn:A, forward.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "sup,dagger,dagger:0.5,smile:0.1,searn:0.4,searn:1,forward"
    )]
    pub algos: Vec<Algorithm>,
    /// Length of the chain, 1 to 10000.
    #[arg(long, default_value_t = 40, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub horizon: u32,
    #[arg(long, default_value_t = 0.005, value_parser = super::theory::parse_epsilon)]
    pub epsilon: f64,
    /// Training iterations, 1 to 1000.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1_000))]
    pub iterations: u32,
    /// Labelled states collected per iteration, 1 to 10000000.
    #[arg(long, default_value_t = 20_000, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    pub points: u64,
    /// Test episodes for each iteration's policy, 2 to 1000000.
    #[arg(long, default_value_t = 4_000, value_parser = clap::value_parser!(u64).range(2..=1_000_000))]
    pub test_episodes: u64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder: writes results.csv and curves.png.
    #[arg(long)]
    pub out: PathBuf,
    /// Write into a folder that is not empty, replacing the files this command wrote there
    /// before (anything else is kept).
    #[arg(long)]
    pub overwrite: bool,
}

pub fn run(args: &ChainArgs) -> Result<()> {
    crate::tasks::refuse_repeats(&args.algos, "--algos")?;
    let chain = Chain::new(args.horizon, args.epsilon)?;
    claim_out_dir(
        &args.out,
        &["results.csv", "curves.png", "*.partial", "*.partial.png"],
        args.overwrite,
        "choose another --out",
    )?;
    let config = TrainConfig {
        iterations: args.iterations,
        budget: Budget::Points(args.points as usize),
        validation: Budget::Episodes((args.test_episodes as usize / 4).max(2)),
        test: Budget::Episodes(args.test_episodes as usize),
        diagnostics: Budget::Episodes(0),
        seed: args.seed,
        eval_seed: None,
        mixture: Default::default(),
        update: imitation::Update::Refit,
    };
    let mut rows = Vec::new();
    let mut table = Vec::new();
    let mut returned = Vec::new();
    for algo in &args.algos {
        let trained = imitation::train(&chain, &ChainExpert, &MajorityLearner, algo, &config)?;
        let name = algo.to_string();
        rows.extend(
            trained
                .records
                .iter()
                .map(|r| ResultRow::from_record(&name, chain.metric_name(), r)),
        );
        let last = trained.records.last().expect("at least one iteration");
        let selected = &trained.records[trained.selected_iteration as usize - 1];
        returned.push((name.clone(), trained.selected_iteration));
        table.push(vec![
            name,
            format!("{:.3}", trained.records[0].test.mean),
            format!("{:.3}", last.test.mean),
            format!("{:.3}", selected.test.mean),
            trained.selected_iteration.to_string(),
        ]);
    }
    let path = write_results(&args.out, &rows)?;
    let title = format!(
        "Kääriäinen's chain, T = {}, epsilon = {}",
        args.horizon, args.epsilon
    );
    learning_curves(
        &args.out.join("curves.png"),
        &rows,
        XAxis::DataPoints,
        &title,
        "mistakes per episode",
        &crate::plot::Marks {
            returned: &returned,
            reference: None,
        },
    )?;
    println!(
        "Kääriäinen's chain, T = {}, epsilon = {}: mistakes per episode",
        args.horizon, args.epsilon
    );
    print_table(
        &[
            "algo",
            "iteration 1",
            "last",
            "returned",
            "returned iteration",
        ],
        &table,
    );
    println!("wrote {}", path.display());
    Ok(())
}
