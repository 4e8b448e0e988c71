//! `bench learners`: the base learners' fit times on synthetic data with a planted linear
//! model.

use ::learners::{
    synthetic, LinearSvm, Multiclass, Reduction, Ridge, RidgeStats, Solver, SvmParams,
};
use anyhow::Result;
use clap::Args;
use imitation::{Action, Dataset};
use serde_json::json;

use crate::results::print_table;

use super::*;

#[derive(Args, Debug)]
pub struct LearnerBenchArgs {
    /// Print one JSON object a line instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Fits per shape, 1 to 1000; the median time is reported.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1_000))]
    pub repeats: u32,
    /// Divide every n by this, 1 to 100 (for a quick look; the quoted figures use 1).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=100))]
    pub shrink: u64,
    /// Only these shapes, comma-separated.
    #[arg(long, value_delimiter = ',', value_parser = clap::builder::PossibleValuesParser::new(SHAPES))]
    pub only: Vec<String>,
}

/// The shapes `bench learners` times.
pub(super) const SHAPES: [&str; 4] = ["ridge", "ridge-refit", "svm-sparse-4", "ovo-26"];

pub(super) struct Measured {
    name: &'static str,
    n: usize,
    d: usize,
    seconds: f64,
    quality_key: &'static str,
    quality: f64,
}

/// Splits generated rows into the first `n` for fitting and the rest for measuring.
pub(super) fn split(data: Dataset, n: usize) -> (Dataset, Dataset) {
    let total = data.len();
    (data.select(0..n), data.select(n..total))
}

pub(super) fn learners_bench(args: &LearnerBenchArgs) -> Result<()> {
    let wanted = |name: &str| args.only.is_empty() || args.only.iter().any(|o| o == name);
    let shrink = args.shrink as usize;
    let mut results = Vec::new();
    if wanted("ridge") {
        let (n, d) = (20_000 / shrink, 1_425);
        let (data, _, _) = synthetic::regression(n + 2_000, d, 1.0, 1);
        let (fit, test) = split(data, n);
        let (seconds, model) = time(args.repeats, || {
            Ridge::default().fit(&fit).expect("ridge fits")
        });
        let quality = synthetic::r2(&test, |x| model.predict(x));
        results.push(Measured {
            name: "ridge",
            n,
            d,
            seconds,
            quality_key: "r2",
            quality,
        });
    }
    if wanted("ridge-refit") {
        // DAgger's refit: 19,000 rows already in the statistics, 1,000 new ones (one kart lap).
        let (n, d) = (20_000 / shrink, 1_425);
        let (data, _, _) = synthetic::regression(n + 2_000, d, 1.0, 1);
        let (fit, test) = split(data, n);
        let ridge = Ridge::default();
        let mut seen = RidgeStats::default();
        ridge
            .fit_incremental(&fit.select(0..n - n / 20), &mut seen)
            .expect("ridge fits");
        let (seconds, model) = time(args.repeats, || {
            let mut stats = seen.clone();
            ridge
                .fit_incremental(&fit, &mut stats)
                .expect("ridge refits")
        });
        let quality = synthetic::r2(&test, |x| model.predict(x));
        results.push(Measured {
            name: "ridge-refit",
            n,
            d,
            seconds,
            quality_key: "r2",
            quality,
        });
    }
    if wanted("svm-sparse-4") {
        let (n, d) = (100_000 / shrink, 27_152);
        let (fit, test) = split(synthetic::buttons(n + 10_000, d, 200, 4, 2), n);
        let learner = LinearSvm {
            params: SvmParams::default(),
            solver: learners::Solver::Sgd,
            ..LinearSvm::default()
        };
        let (seconds, model) = time(args.repeats, || {
            learner.fit_warm(&fit, &mut None, 1).expect("svm fits")
        });
        let quality = synthetic::bit_accuracy(&test, 4, |x| model.predict_bits(x));
        results.push(Measured {
            name: "svm-sparse-4",
            n,
            d,
            seconds,
            quality_key: "accuracy",
            quality,
        });
    }
    if wanted("ovo-26") {
        let (n, d) = (47_000 / shrink, 154);
        let (fit, test) = split(synthetic::classes(n + 5_000, d, 26, 0.3, 3), n);
        let learner = Multiclass {
            reduction: Reduction::OneVsOne,
            params: SvmParams::default(),
            solver: Solver::Sgd,
        };
        let (seconds, model) = time(args.repeats, || learner.fit(&fit, 1).expect("ovo fits"));
        let quality = synthetic::accuracy(&test, |x| Action::Class(model.predict(x)));
        results.push(Measured {
            name: "ovo-26",
            n,
            d,
            seconds,
            quality_key: "accuracy",
            quality,
        });
    }
    if args.json {
        for m in &results {
            let mut line = json!({"name": m.name, "n": m.n, "d": m.d, "seconds": m.seconds});
            line[m.quality_key] = json!(m.quality);
            println!("{line}");
        }
    } else {
        let rows: Vec<Vec<String>> = results
            .iter()
            .map(|m| {
                vec![
                    m.name.to_string(),
                    m.n.to_string(),
                    m.d.to_string(),
                    format!("{:.3}", m.seconds),
                    format!("{} {:.4}", m.quality_key, m.quality),
                ]
            })
            .collect();
        print_table(&["name", "n", "d", "median s", "held-out quality"], &rows);
    }
    Ok(())
}
