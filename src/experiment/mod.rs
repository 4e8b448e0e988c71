//! Running one experiment (a checked [`Plan`] of a task: its env, expert, learner and
//! algorithms) into an output folder, the way `mario`, `kart` and `sweep` do:
//!
//! - `DIR/config.toml`: the resolved configuration, written first;
//! - `DIR/checkpoints/<algo>.csv`: an algorithm's rows, written when it finishes, with
//!   `DIR/policy-<algo>.json`, the policy it returns, and `checkpoints/<algo>.episodes.csv`,
//!   that policy's metric on each test episode;
//! - `DIR/paired.csv`: each algorithm's returned policy against supervised learning's,
//!   episode by episode on the same test episodes (mean difference and its 95% interval);
//! - `DIR/results.csv` and `DIR/curves.png`: rewritten after every algorithm;
//! - `DIR/outcomes.csv`, `DIR/outcomes.png` and `DIR/disagreement.csv`, for tasks that name
//!   how episodes end and runs that measure disagreement (see [`crate::diagnostics`]);
//! - `DIR/timings.csv`, `DIR/timings.json` and `DIR/report.html`: where the time went (in
//!   all, and each algorithm's), and the page of the run (these hold times, so they differ
//!   from one run to the next).
//!
//! Every finished part (the expert's reference, each algorithm) ends with a sealed record of
//! its files' sizes and fingerprints (`checkpoints/expert.record`, `checkpoints/<algo>.selected`),
//! written last. Resuming an interrupted run keeps the parts whose records check out whole and
//! reruns the others from their start. Every algorithm is a deterministic function of the configuration, so the
//! resumed run's files are the uninterrupted run's, byte for byte.
//!
//! `runner` trains into the folder, `checkpoints` keeps and checks what finished, `paired`
//! compares each algorithm with supervised learning.

mod checkpoints;
mod paired;
mod runner;
pub use runner::write_outputs;

use checkpoints::{check_expert_whole, expert_record_path, read_rows, settings_path};
pub use checkpoints::{check_made_with, read_returned, read_test_values};
pub use paired::*;

use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context, Result};

use crate::diagnostics::{phases, seconds, time_table};
use crate::results::{summary_table, Finished, ResultRow};
use crate::run_folder::{EXPERT_FILE, TIMINGS_FILE, TIMINGS_JSON};
use crate::tasks::{Plan, Task};

/// How a run treats its folder and what it shows.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Keep the checkpoints found in the folder (a resumed run) rather than starting afresh.
    pub resume: bool,
    /// Starting afresh in a folder that is not empty, remove what the lab wrote there
    /// (otherwise such a folder is refused).
    pub overwrite: bool,
    /// Whether to show progress bars (off in quiet sub-runs).
    pub progress: bool,
    /// Test episodes the expert plays for a reference score (`DIR/expert.csv`,
    /// [`expert_reference`]); 0 for none.
    pub expert_episodes: usize,
    /// How to serve a person's page, for a run whose expert is a person (`None`: this run
    /// cannot have one, as a sweep's cell or one of `--seeds`).
    pub person: Option<crate::person::PersonOptions>,
}

/// Where an experiment writes and how it names things.
pub struct Experiment<'a> {
    pub out: &'a Path,
    /// How it treats `out` and what it shows.
    pub options: RunOptions,
    /// The resolved configuration, as TOML.
    pub config_toml: String,
    /// The plot's title and vertical axis.
    pub title: String,
    pub y_label: &'static str,
    /// The person, when the expert is one.
    pub person: Option<PersonRun<'a>>,
}

/// A person as a run's expert: who, how their page is served, the game's decision rate.
pub struct PersonRun<'a> {
    pub sitting: &'a dyn crate::person::Sitting,
    pub serving: crate::person::PersonOptions,
    pub rate: f64,
}

/// A run of a plan: its algorithms, and where the time went ([`time_rows`], what
/// `timings.csv` and the report hold).
pub struct Ran {
    pub finished: Vec<Finished>,
    pub time: Vec<Vec<String>>,
}

/// Runs a checked plan into `out`, as `options` say. A person as the expert is served the
/// page for the run's length, and the run is played on one thread, so that the person sees
/// one episode at a time, in order (the results do not depend on the thread count).
pub fn run_plan<T: Task>(plan: &Plan<T>, out: &Path, options: RunOptions) -> Result<Ran> {
    let Some(person) = T::person(&plan.parts().expert) else {
        return run_plan_on(plan, out, options, None);
    };
    let Some(serving) = options.person.clone() else {
        bail!(
            "a person labels in `{} --expert person` runs only, one run at a time: not in a \
             sweep, nor with --seeds",
            T::NAME
        );
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .context("cannot start the person's run")?;
    pool.install(|| run_plan_on(plan, out, options, Some((person, serving))))
}

fn run_plan_on<T: Task>(
    plan: &Plan<T>,
    out: &Path,
    options: RunOptions,
    person: Option<(&dyn crate::person::Sitting, crate::person::PersonOptions)>,
) -> Result<Ran> {
    // However the run ends, the page hears that it needs no more.
    let _closing = person
        .as_ref()
        .map(|(sitting, _)| crate::person::Closing(*sitting));
    let parts = plan.parts();
    let experiment = Experiment {
        out,
        options,
        config_toml: crate::config::write(plan.config()),
        title: T::title(plan.config()),
        y_label: T::Y_LABEL,
        person: match &person {
            Some((sitting, serving)) => Some(PersonRun {
                sitting: *sitting,
                serving: serving.clone(),
                rate: crate::tasks::decision_rate::<T>(&parts.env)?,
            }),
            None => None,
        },
    };
    let started = Instant::now();
    let finished = experiment.run(
        &parts.env,
        &parts.expert,
        &parts.learner,
        plan.algos(),
        plan.train(),
    )?;
    let run_time = started.elapsed();
    let time = time_rows(&finished, run_time);
    write_timings(out, &time)?;
    let reported = Instant::now();
    if let Some((person, _)) = person {
        person.write_summary(out)?;
    }
    crate::report::write_report(plan, out, &experiment.config_toml, &finished, &time)?;
    write_timings_json(out, &finished, run_time, reported.elapsed())?;
    Ok(Ran { finished, time })
}

/// Writes [`TIMINGS_JSON`]: the run's wall time (the expert's reference and every
/// algorithm), the report's, and each algorithm trained in this run's phases.
fn write_timings_json(
    out: &Path,
    finished: &[Finished],
    run: std::time::Duration,
    report: std::time::Duration,
) -> Result<()> {
    let algorithms: Vec<serde_json::Value> = finished
        .iter()
        .map(|f| match &f.time {
            Some(t) => {
                let mut entry = serde_json::json!({ "algo": f.algo, "kept": false });
                for p in phases(t) {
                    entry[p.key] = p.time.as_secs_f64().into();
                }
                entry
            }
            None => serde_json::json!({ "algo": f.algo, "kept": true }),
        })
        .collect();
    let json = serde_json::json!({
        "about": "wall seconds of this run (they differ from run to run: outside the \
                  byte-identical promise); kept: from a checkpoint, not trained in this run",
        "run_s": run.as_secs_f64(),
        "report_s": report.as_secs_f64(),
        "algorithms": algorithms,
    });
    let path = out.join(TIMINGS_JSON);
    let text = serde_json::to_string_pretty(&json).expect("plain JSON") + "\n";
    imitation::files::write_atomically(&path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Each algorithm trained in this run (from [`Finished::time`]) as a row of the table
/// `--verbose` prints: its name, then its [`phases`].
pub fn algorithm_time_rows(finished: &[Finished]) -> Vec<Vec<String>> {
    finished
        .iter()
        .filter_map(|f| {
            let t = f.time.as_ref()?;
            let times = phases(t).map(|p| seconds(p.time));
            Some(std::iter::once(f.algo.clone()).chain(times).collect())
        })
        .collect()
}

/// Prints, for `--verbose`, where each algorithm trained in this run spent its time.
pub fn print_algorithm_times(finished: &[Finished]) {
    let rows = algorithm_time_rows(finished);
    if !rows.is_empty() {
        println!("each algorithm's time (wall s, and thread s of the expert and the features):");
        let columns = phases(&imitation::TimeSpent::default()).map(|p| p.column);
        let header: Vec<&str> = std::iter::once("algo").chain(columns).collect();
        crate::results::print_table(&header, &rows);
    }
}

/// Writes [`TIMINGS_FILE`] from [`time_rows`] (only its header when every algorithm came from a
/// checkpoint). Like `report.html` it is outside the byte-identical promise.
fn write_timings(out: &Path, rows: &[Vec<String>]) -> Result<()> {
    crate::results::write_csv_with(&out.join(TIMINGS_FILE), csv::WriterBuilder::new(), |w| {
        w.write_record(TIMINGS_HEADER)?;
        rows.iter().try_for_each(|row| w.write_record(row))
    })
}

/// The columns of the time table, printed and in [`TIMINGS_FILE`].
const TIMINGS_HEADER: [&str; 2] = ["phase", "seconds"];

/// Test episodes the expert plays in an experiment, for the curves' reference line (a sweep
/// plays more: its figure compares the expert across difficulties).
pub const REFERENCE_EPISODES: usize = 16;

/// The curves' reference line for the expert in `out`: its legend and its score, if it
/// played the first test episodes there.
pub fn expert_line(out: &Path) -> Result<Option<(String, f64)>> {
    Ok(expert_reference(out)?.map(|e| (format!("expert (first {} test episodes)", e.n), e.mean)))
}

/// The expert's score on the first test episodes of a run in `out`, if it played them.
pub fn expert_reference(out: &Path) -> Result<Option<ResultRow>> {
    let path = out.join(EXPERT_FILE);
    let record = expert_record_path(out);
    if !path.exists() {
        if settings_path(out, "expert").exists() || record.exists() {
            bail!("{}: missing, though the run wrote it", path.display());
        }
        return Ok(None);
    }
    check_expert_whole(out)?;
    let rows: Vec<ResultRow> = read_rows(&path)?;
    match &rows[..] {
        [row] => Ok(Some(row.clone())),
        _ => bail!(
            "{}: {} rows where the run wrote one (cut short or edited)",
            path.display(),
            rows.len()
        ),
    }
}

/// Checks resolved settings, runs them and prints the summary table, as the experiment
/// commands do.
pub fn run_and_report<T: Task>(
    resolved: crate::config::Resolved<T::Config>,
    person: crate::person::PersonOptions,
    person_given: bool,
    verbose: bool,
) -> Result<()> {
    let crate::config::Resolved {
        config,
        source,
        out,
        resume,
        overwrite,
    } = resolved;
    let plan = Plan::<T>::for_run(config, &source, resume)?;
    // The expert's level on a few of the test episodes, for the plot's reference line.
    let expert_episodes = (T::protocol(plan.config()).test.value as usize).min(REFERENCE_EPISODES);
    if person_given && T::person(&plan.parts().expert).is_none() {
        bail!("{}", crate::person::FLAGS_NEED_PERSON);
    }
    // A resume without the page's flags serves it as the run did.
    let person = match resume && !person_given {
        true => crate::person::PersonOptions::saved(&out)?.unwrap_or(person),
        false => person,
    };
    let person = match T::person(&plan.parts().expert) {
        Some(_) => person.with_token()?,
        None => person,
    };
    let options = RunOptions {
        resume,
        overwrite,
        progress: true,
        expert_episodes,
        person: Some(person),
    };
    let Ran { finished, time } = run_plan(&plan, &out, options)?;
    println!("{}", plan.headline());
    let seconds_per_label = T::protocol(plan.config()).seconds_per_label;
    let (header, rows) = summary_table(&finished, seconds_per_label);
    crate::results::print_table(&header, &rows);
    // The table timings.csv and the report hold, measured once.
    if !time.is_empty() {
        let trained = finished.iter().filter(|f| f.time.is_some()).count();
        println!("where the time went ({trained} algorithms trained in this run):");
        crate::results::print_table(&TIMINGS_HEADER, &time);
    }
    if verbose {
        print_algorithm_times(&finished);
    }
    println!("wrote {}", out.join("results.csv").display());
    println!(
        "report: {}",
        out.join(crate::run_folder::REPORT_FILE).display()
    );
    Ok(())
}

/// Where the algorithms trained in this run spent their time, as table rows (none when every
/// algorithm came from a checkpoint).
pub fn time_rows(finished: &[Finished], total: std::time::Duration) -> Vec<Vec<String>> {
    let mut time = imitation::TimeSpent::default();
    let mut trained = 0;
    for t in finished.iter().filter_map(|f| f.time.as_ref()) {
        time.add(t);
        trained += 1;
    }
    if trained == 0 {
        return Vec::new();
    }
    time_table(&time, total)
}
