//! `dagger-lab ocr`: the paper's handwriting experiment on Taskar's OCR letters.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use imitation::{Algorithm, Budget, Split, Summary, TrainConfig};
use learners::{Multiclass, Reduction, Solver, SvmParams};
use ocr::{OcrEnv, TrueLabel};
use rayon::prelude::*;

use crate::plot::{learning_curves, XAxis};
use crate::results::{print_table, write_results, ResultRow};
use crate::run_folder::claim_out_dir;

/// An OCR algorithm: `none` (no structure: each letter alone) or one of the imitation algorithms.
#[derive(Clone, Debug)]
pub enum OcrAlgorithm {
    NoStructure,
    Imitation(Algorithm),
}

impl std::str::FromStr for OcrAlgorithm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim() {
            "none" => Ok(OcrAlgorithm::NoStructure),
            other => other
                .parse()
                .map(OcrAlgorithm::Imitation)
                .map_err(|e: imitation::AlgorithmError| format!("{e}; for OCR also `none`")),
        }
    }
}

impl std::fmt::Display for OcrAlgorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OcrAlgorithm::NoStructure => write!(f, "none"),
            OcrAlgorithm::Imitation(a) => write!(f, "{a}"),
        }
    }
}

#[derive(Args, Debug)]
pub struct OcrArgs {
    /// Taskar's letter.data or letter.data.gz.
    #[arg(long)]
    pub data: PathBuf,
    /// Test folds to run (the first K of the 10; each trains on the other 9).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u8).range(1..=10))]
    pub folds: u8,
    /// Training iterations, 1 to 1000.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=1_000))]
    pub iterations: u32,
    /// Algorithms, comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "none,sup,dagger,smile:0.1,searn:0.1,searn:0.8,searn:1,forward"
    )]
    pub algos: Vec<OcrAlgorithm>,
    /// Regularisation of the SVMs.
    #[arg(long, default_value_t = learners::SvmParams::DEFAULT_LAMBDA, value_parser = parse_positive)]
    pub lambda: f64,
    /// Most passes of the dual solver per binary SVM, 1 to 100000.
    #[arg(long, default_value_t = 1_000, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub max_passes: u32,
    /// Stopping tolerance of the dual solver (spread of projected gradients; LIBLINEAR's
    /// default is 0.1). 0.5 took 7% longer here for the same accuracy within fold noise.
    #[arg(long, default_value_t = 1.0, value_parser = parse_positive)]
    pub eps: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// How supervised learning and DAgger fit each iteration: refit (on all the data so far)
    /// or online (the last models updated with the new iteration's data alone).
    #[arg(long, value_enum, default_value_t = imitation::Update::Refit)]
    pub update: imitation::Update,
    /// Old rows the dual solver revisits per new row when it updates online (0: only the new
    /// rows).
    #[arg(long, default_value_t = SvmParams::default().online_replay)]
    pub online_replay: u32,
    /// Output folder: results.csv, curves.png.
    #[arg(long)]
    pub out: PathBuf,
    /// Write into a folder that is not empty, replacing the files this command wrote there
    /// before (anything else is kept).
    #[arg(long)]
    pub overwrite: bool,
}

fn parse_positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
        _ => Err(format!("must be a positive number, got `{text}`")),
    }
}

/// One algorithm on one fold: per iteration, (data points, expert labels, character accuracy).
fn run_fold(
    letters: &Arc<ocr::Letters>,
    fold: u8,
    algo: &OcrAlgorithm,
    args: &OcrArgs,
) -> Result<Vec<(usize, usize, f64)>> {
    let (algorithm, structured) = match algo {
        OcrAlgorithm::NoStructure => (Algorithm::Supervised, false),
        OcrAlgorithm::Imitation(a) => (a.clone(), true),
    };
    let task = OcrEnv::fold(Arc::clone(letters), fold, structured);
    let learner = Multiclass {
        reduction: Reduction::OneVsOne,
        params: SvmParams {
            lambda: args.lambda,
            online_replay: args.online_replay,
            ..SvmParams::default()
        },
        solver: Solver::Dual {
            max_passes: args.max_passes,
            eps: args.eps,
        },
    };
    let config = TrainConfig {
        iterations: args.iterations,
        budget: Budget::WholeSplit,
        validation: Budget::WholeSplit,
        test: Budget::WholeSplit,
        diagnostics: Budget::Episodes(0),
        seed: imitation::seed::derive(args.seed, &[u64::from(fold)]),
        eval_seed: None,
        mixture: Default::default(),
        update: args.update,
    };
    let trained = imitation::train(&task, &TrueLabel, &learner, &algorithm, &config)
        .with_context(|| format!("{algo} on fold {fold}"))?;
    Ok(trained
        .records
        .iter()
        .map(|r| (r.data_points, r.expert_labels, r.test.mean))
        .collect())
}

pub fn run(args: &OcrArgs) -> Result<()> {
    crate::tasks::refuse_repeats(&args.algos, "--algos")?;
    let started = Instant::now();
    let letters = Arc::new(ocr::load(&args.data)?);
    eprintln!(
        "{}: {} words, {} letters",
        args.data.display(),
        letters.words.len(),
        letters.letter_count()
    );
    // A fold with no test words (or nothing left to train on) would score NaN.
    for fold in 0..args.folds {
        let task = OcrEnv::fold(Arc::clone(&letters), fold, true);
        for (split, what) in [(Split::Test, "test"), (Split::Train, "training")] {
            if task.letters_in(split) == 0 {
                anyhow::bail!(
                    "{}: fold {fold} has no {what} letters (--folds {} needs words in folds 0 to {})",
                    args.data.display(),
                    args.folds,
                    args.folds - 1
                );
            }
        }
    }
    claim_out_dir(
        &args.out,
        &[
            "results.csv",
            "curves.png",
            crate::run_folder::REPORT_FILE,
            "*.partial",
            "*.partial.png",
        ],
        args.overwrite,
        "choose another --out",
    )?;
    let mut rows = Vec::new();
    let mut table = Vec::new();
    for algo in &args.algos {
        let algo_started = Instant::now();
        let per_fold: Vec<Vec<(usize, usize, f64)>> = (0..args.folds)
            .into_par_iter()
            .map(|fold| run_fold(&letters, fold, algo, args))
            .collect::<Result<_>>()?;
        let name = algo.to_string();
        for it in 0..args.iterations as usize {
            let accuracies: Vec<f64> = per_fold.iter().map(|f| f[it].2).collect();
            let points = per_fold.iter().map(|f| f[it].0).sum::<usize>() / per_fold.len();
            let labels = per_fold.iter().map(|f| f[it].1).sum::<usize>() / per_fold.len();
            rows.push(ResultRow::new(
                &name,
                it as u32 + 1,
                (points, labels),
                "char_accuracy",
                &Summary::of(&accuracies),
            ));
        }
        let last = rows.last().expect("one row per iteration");
        table.push(vec![
            name.clone(),
            format!("{:.2}%", 100.0 * last.mean),
            format!("[{:.2}, {:.2}]", 100.0 * last.ci_low, 100.0 * last.ci_high),
            format!("{:.0}", algo_started.elapsed().as_secs_f64()),
        ]);
        eprintln!(
            "{name}: {:.2}% after {} iterations ({:.0} s)",
            100.0 * last.mean,
            args.iterations,
            algo_started.elapsed().as_secs_f64()
        );
    }
    let path = write_results(&args.out, &rows)?;
    let curves = args.out.join("curves.png");
    let title = format!("Handwriting: character accuracy, {} folds", args.folds);
    learning_curves(
        &curves,
        &rows,
        XAxis::Iteration,
        &title,
        "character accuracy",
        &Default::default(),
    )?;
    println!(
        "OCR, {} folds, {} iterations: character accuracy of the last iteration's policy",
        args.folds, args.iterations
    );
    let header = ["algo", "accuracy", "95% CI", "seconds"];
    print_table(&header, &table);
    let mut body = crate::report::figure("curves.png", &title);
    body += "<h2>The last iteration's policy</h2>\n";
    body += &crate::report::table(&header, &table);
    body += &format!(
        "<h2>Settings</h2>\n<pre>{}</pre>\n<p>{} words, {} letters; {:.0} s.</p>\n",
        crate::report::escape(&format!("{args:#?}")),
        letters.words.len(),
        letters.letter_count(),
        started.elapsed().as_secs_f64()
    );
    let report = args.out.join(crate::run_folder::REPORT_FILE);
    imitation::files::write_atomically(&report, crate::report::page(&title, &body).as_bytes())
        .with_context(|| format!("cannot write {}", report.display()))?;
    println!(
        "wrote {} and {} in {:.0} s",
        path.display(),
        curves.display(),
        started.elapsed().as_secs_f64()
    );
    println!("report: {}", report.display());
    Ok(())
}
