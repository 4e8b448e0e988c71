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
//! - `DIR/timings.csv` and `DIR/report.html`: where the time went, and the page of the run
//!   (these two hold times, so they differ from one run to the next).
//!
//! Every finished part (the expert's reference, each algorithm) ends with a sealed record of
//! its files' sizes and fingerprints (`checkpoints/expert.record`, `checkpoints/<algo>.selected`),
//! written last. Resuming an interrupted run keeps the parts whose records check out whole and
//! reruns the others from their start. Every algorithm is a deterministic function of the configuration, so the
//! resumed run's files are the uninterrupted run's, byte for byte.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use imitation::{Algorithm, Env, Expert, Learner, TrainConfig};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use learners::{model_file, SavedModel, SavedPolicy};

use crate::diagnostics::{outcome_bars, time_table};
use crate::plot::{learning_curves, Marks, XAxis};
use crate::results::{
    disagreement_rows, outcome_rows, summary_table, write_csv, write_results, DisagreementRow,
    Finished, OutcomeRow, ResultRow, SUMMARY_HEADER,
};
use crate::run_folder::{
    claim_out_dir, create_out_dir, file_stem, policy_path, remove_partials, saved_config,
    CONFIG_FILE, EXPERT_FILE, PAIRED_FILE, RUN_FILES, TIMINGS_FILE,
};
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

/// Why the run folder's `config.toml` (`saved`) is not the configuration read from it, written
/// back whole (`written`): the fields it lacks (a file cut short) or holds otherwise.
fn config_mismatch(path: &Path, saved: &str, written: &str) -> String {
    let changed = crate::config::changed_fields(saved, written);
    let saved_keys: Option<toml::Table> = saved.parse().ok();
    let (missing, other): (Vec<String>, Vec<String>) = changed.into_iter().partition(|field| {
        let top = field.split('.').next().unwrap_or(field);
        saved_keys.as_ref().is_some_and(|t| !t.contains_key(top))
    });
    let quoted = |fields: &[String]| {
        fields
            .iter()
            .map(|f| format!("`{f}`"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut why = Vec::new();
    if !missing.is_empty() {
        why.push(format!(
            "it lacks the field(s) {} (cut short? a run's config.toml holds every setting)",
            quoted(&missing)
        ));
    }
    if !other.is_empty() {
        why.push(format!(
            "it writes {} otherwise than the lab does",
            quoted(&other)
        ));
    }
    format!(
        "{} is not the whole configuration this run wrote: {}; put back the file the run \
         wrote, or start a fresh run",
        path.display(),
        why.join("; ")
    )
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
    let time = time_rows(&finished, started.elapsed());
    write_timings(out, &time)?;
    if let Some((person, _)) = person {
        person.write_summary(out)?;
    }
    crate::report::write_report(plan, out, &experiment.config_toml, &finished, &time)?;
    Ok(Ran { finished, time })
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

/// The algorithm the paired comparisons are against.
pub const BASELINE: &str = "sup";

/// One test episode's metric under an algorithm's returned policy.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeValue {
    /// The test episode's index.
    pub episode: usize,
    pub value: f64,
}

/// An algorithm's returned policy against the baseline's on the same test episodes.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairedRow {
    pub algo: String,
    pub baseline: String,
    /// The training seed, or `pooled` (every seed's episodes together) or `across seeds`
    /// (the per-seed mean differences, with a t interval over the seeds).
    pub seed: String,
    /// Mean of `algo - baseline` over the episodes.
    pub mean_difference: f64,
    pub ci_low: f64,
    pub ci_high: f64,
    /// Paired episodes (or seeds) behind the mean.
    pub n: usize,
}

/// Each algorithm's paired difference with [`BASELINE`] over the test episodes both played
/// (none without the baseline, or for an algorithm whose episodes are not known).
pub fn paired_rows(finished: &[Finished], seed: &str) -> Vec<PairedRow> {
    let Some(baseline) = finished.iter().find(|f| f.algo == BASELINE) else {
        return Vec::new();
    };
    finished
        .iter()
        .filter(|f| f.algo != BASELINE)
        .filter_map(|f| {
            let differences = paired_differences(&f.test_values, &baseline.test_values)?;
            Some(paired_row(&f.algo, seed, &differences))
        })
        .collect()
}

/// `ours - baseline`, episode by episode; `None` unless both played the same episodes.
pub fn paired_differences(ours: &[f64], baseline: &[f64]) -> Option<Vec<f64>> {
    (!ours.is_empty() && ours.len() == baseline.len())
        .then(|| ours.iter().zip(baseline).map(|(a, b)| a - b).collect())
}

/// The row of a paired comparison from its differences.
pub fn paired_row(algo: &str, seed: &str, differences: &[f64]) -> PairedRow {
    let s = imitation::Summary::of(differences);
    PairedRow {
        algo: algo.to_string(),
        baseline: BASELINE.to_string(),
        seed: seed.to_string(),
        mean_difference: s.mean,
        ci_low: s.ci_low,
        ci_high: s.ci_high,
        n: s.n,
    }
}

/// Test episodes the expert plays in an experiment, for the curves' reference line (a sweep
/// plays more: its figure compares the expert across difficulties).
pub const REFERENCE_EPISODES: usize = 16;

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
) -> Result<()> {
    let crate::config::Resolved {
        config,
        source,
        out,
        resume,
        overwrite,
    } = resolved;
    let plan = if resume {
        Plan::<T>::new(config, &source)?
    } else {
        Plan::<T>::fresh(config, &source)?
    };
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
    crate::results::print_table(&SUMMARY_HEADER, &summary_table(&finished));
    // The table timings.csv and the report hold, measured once.
    if !time.is_empty() {
        let trained = finished.iter().filter(|f| f.time.is_some()).count();
        println!("where the time went ({trained} algorithms trained in this run):");
        crate::results::print_table(&TIMINGS_HEADER, &time);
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

fn checkpoint_path(out: &Path, algo: &str) -> PathBuf {
    out.join("checkpoints")
        .join(format!("{}.csv", file_stem(algo)))
}

/// How the file that records a finished part's settings ends.
const SETTINGS_SUFFIX: &str = ".settings.toml";

/// `checkpoints/<name>.settings.toml`: the configuration a finished part was made with.
fn settings_path(out: &Path, name: &str) -> PathBuf {
    out.join("checkpoints")
        .join(format!("{}{SETTINGS_SUFFIX}", file_stem(name)))
}

/// `checkpoints/expert.record`: the sealed record of the expert's reference
/// ([`write_record`]).
fn expert_record_path(out: &Path) -> PathBuf {
    out.join("checkpoints").join("expert.record")
}

/// The files of the expert's reference, relative to the run folder `out`.
fn expert_files(out: &Path) -> Vec<String> {
    let settings = settings_path(out, "expert");
    let settings = settings.strip_prefix(out).expect("inside the run folder");
    vec![
        settings.to_string_lossy().into_owned(),
        EXPERT_FILE.to_string(),
    ]
}

/// The head of the expert's record.
const EXPERT_HEAD: &str = "expert";

/// Writes `checkpoints/expert.record`, last of the expert's reference ([`write_record`]).
fn write_expert_record(out: &Path) -> Result<()> {
    write_record(
        out,
        &expert_record_path(out),
        EXPERT_HEAD,
        &expert_files(out),
    )
}

/// Checks that the expert's reference in `out` is the one its record recorded
/// ([`check_record`]), the expert's record and not another's.
fn check_expert_whole(out: &Path) -> Result<()> {
    let record = expert_record_path(out);
    if check_record(out, &record, &expert_files(out))? != EXPERT_HEAD {
        bail!("{}: line 1: not the expert's record", record.display());
    }
    Ok(())
}

/// A checkpoint's companion file: `checkpoints/<algo>.<what>.csv`.
fn companion(checkpoint: &Path, what: &str) -> PathBuf {
    checkpoint.with_extension(format!("{what}.csv"))
}

fn read_rows<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<T>> {
    let mut reader =
        csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut rows = Vec::new();
    for (k, row) in reader.deserialize().enumerate() {
        rows.push(row.with_context(|| format!("{}: line {}", path.display(), k + 2))?);
    }
    Ok(rows)
}

/// The returned policy's metric on each test episode of `algo` in the run folder `out`, if
/// the run kept them.
pub fn read_test_values(out: &Path, algo: &str) -> Result<Option<Vec<f64>>> {
    let path = companion(&checkpoint_path(out, algo), "episodes");
    if !path.exists() {
        return Ok(None);
    }
    Ok(Some(
        read_rows::<EpisodeValue>(&path)?
            .into_iter()
            .map(|e| e.value)
            .collect(),
    ))
}

/// Checks that the part `name` (an algorithm, or `expert`) of the run in `out` was made with
/// `settings` (a configuration as [`crate::config::write`] writes it): a sweep's cell folder
/// moved or replaced by hand holds another cell's run.
pub fn check_made_with(out: &Path, name: &str, settings: &str) -> Result<()> {
    let path = settings_path(out, name);
    let recorded = imitation::files::read_text_bounded(&path, imitation::files::MAX_INPUT_BYTES)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    if recorded != settings {
        bail!(
            "{}: {name} was made with other settings than its cell's in the plan (was the \
             folder moved or replaced?)",
            path.display()
        );
    }
    Ok(())
}

/// A finished algorithm's rows in the run folder `out`, and the row of the iteration it returns.
pub fn read_returned(out: &Path, algo: &str) -> Result<(Vec<ResultRow>, ResultRow)> {
    let (rows, iteration) = check_whole(out, algo)?;
    let returned = rows
        .iter()
        .find(|r| r.iteration == iteration)
        .expect("check_whole checks it is there")
        .clone();
    Ok((rows, returned))
}

fn read_checkpoint(path: &Path) -> Result<Vec<ResultRow>> {
    let rows = read_rows(path)?;
    if rows.is_empty() {
        bail!("{}: no rows", path.display());
    }
    Ok(rows)
}

impl Experiment<'_> {
    /// Prepares the folder: a fresh run writes its configuration and drops old checkpoints; a
    /// resumed one checks that the configuration is the one saved there.
    fn prepare(&self) -> Result<()> {
        let config = self.out.join(CONFIG_FILE);
        if !self.options.resume {
            let again = format!(
                "give --resume {} to go on with the run there",
                self.out.display()
            );
            claim_out_dir(self.out, &RUN_FILES, self.options.overwrite, &again)?;
        }
        create_out_dir(self.out)?;
        if self.options.resume {
            // What a write cut short left beside its file: never read, rewritten as needed.
            for dir in [
                self.out.to_path_buf(),
                self.out.join("checkpoints"),
                self.out.join(crate::run_folder::PERSON_FOLDER),
            ] {
                remove_partials(&dir)?;
            }
            let (_, saved) = saved_config(self.out)?;
            if saved != self.config_toml {
                bail!("{}", config_mismatch(&config, &saved, &self.config_toml));
            }
            self.refuse_changed_settings()?;
        } else {
            imitation::files::write_atomically(&config, self.config_toml.as_bytes())
                .with_context(|| format!("cannot write {}", config.display()))?;
        }
        let checkpoints = self.out.join("checkpoints");
        std::fs::create_dir_all(&checkpoints)
            .with_context(|| format!("cannot create {}", checkpoints.display()))
    }

    /// Refuses a resume whose configuration differs from the one any finished part (the
    /// expert's reference, an algorithm) was made with: each recorded its settings beside its
    /// checkpoint, and a setting edited in `config.toml` since would mix runs.
    fn refuse_changed_settings(&self) -> Result<()> {
        let dir = self.out.join("checkpoints");
        let Ok(entries) = std::fs::read_dir(&dir) else {
            return Ok(());
        };
        // Only the parts that finished whole count: one cut short or damaged is made again
        // anyway (and its recorded settings may be the damage).
        let finished = |stem: &str| {
            if stem == "expert" {
                check_expert_whole(self.out).is_ok()
            } else {
                check_whole(self.out, stem).is_ok()
            }
        };
        let mut recorded: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .and_then(|n| n.strip_suffix(SETTINGS_SUFFIX))
                    .is_some_and(finished)
            })
            .collect();
        recorded.sort();
        for path in recorded {
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            let changed = crate::config::changed_fields(&text, &self.config_toml);
            if !changed.is_empty() {
                bail!(
                    "{} was changed since {} was recorded: {} differ{} from the settings the \
                     finished part was made with; put {} back, or start a new run",
                    self.out.join(CONFIG_FILE).display(),
                    path.display(),
                    changed.join(", "),
                    if changed.len() == 1 { "s" } else { "" },
                    if changed.len() == 1 { "it" } else { "them" },
                );
            }
        }
        Ok(())
    }

    /// Records the settings a finished part (`name`: an algorithm, or `expert`) was made with.
    fn record_settings(&self, name: &str) -> Result<()> {
        let path = settings_path(self.out, name);
        imitation::files::write_atomically(&path, self.config_toml.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))
    }

    /// Runs every algorithm not already checkpointed, writing files as it goes (a person's
    /// page is served once the folder is claimed, before any episode is played).
    pub fn run<E, X, L>(
        &self,
        env: &E,
        expert: &X,
        learner: &L,
        algos: &[Algorithm],
        config: &TrainConfig,
    ) -> Result<Vec<Finished>>
    where
        E: Env,
        X: Expert<E>,
        L: Learner,
        L::Model: Into<SavedModel>,
    {
        // The page's address first: a taken one leaves nothing written.
        let listener = self.person.as_ref().map(|p| p.serving.bind()).transpose()?;
        self.prepare()?;
        if let (Some(person), Some(listener)) = (&self.person, listener) {
            let address = person.sitting.open(
                self.out,
                listener,
                &person.serving,
                config.iterations,
                person.rate,
                env.action_space(),
            )?;
            println!(
                "person: open {} in a browser: the run waits for your actions there",
                person.serving.url(address)
            );
        }
        let metric = env.metric_name();
        let expert_file = self.out.join(EXPERT_FILE);
        let expert_kept = self.options.resume
            && expert_file.exists()
            && check_expert_whole(self.out)
                .map_err(|e| eprintln!("expert: {e:#}; playing it again"))
                .is_ok();
        if self.options.expert_episodes > 0 && !expert_kept {
            if let Some(person) = &self.person {
                person.sitting.starting("expert");
            }
            let played = imitation::play::<_, _, L::Model>(
                env,
                expert,
                None,
                imitation::Split::Test,
                imitation::Budget::Episodes(self.options.expert_episodes),
                config.eval_seed(),
            );
            let metrics: Vec<imitation::EpisodeMetric> = played.iter().map(|e| e.metric).collect();
            let summary = imitation::summarise(&metrics);
            write_csv(
                &expert_file,
                &[ResultRow::new("expert", 0, 0, metric, &summary)],
            )?;
            self.record_settings("expert")?;
            write_expert_record(self.out)?;
        }
        let mut finished: Vec<Finished> = Vec::new();
        // Whether results.csv and curves.png show every algorithm in `finished`.
        let mut up_to_date = false;
        for algo in algos {
            let name = algo.to_string();
            let (checkpoint, policy) = (
                checkpoint_path(self.out, &name),
                policy_path(self.out, &name),
            );
            if self.options.resume
                && checkpoint.exists()
                && policy.exists()
                && selected_path(&checkpoint).exists()
                && companion(&checkpoint, "outcomes").exists()
                && companion(&checkpoint, "disagreement").exists()
            {
                // A checkpoint that does not read back (a write cut short by an older version,
                // a file edited by hand) is unfinished work: the algorithm trains again.
                match kept(self.out, &name, &checkpoint, &policy) {
                    Ok(done) => {
                        finished.push(done);
                        up_to_date = false;
                        if self.options.progress {
                            eprintln!(
                                "{name}: finished before, kept from {}",
                                checkpoint.display()
                            );
                        }
                        continue;
                    }
                    Err(e) => eprintln!("{name}: {e:#}; training it again"),
                }
            }
            if let Some(person) = &self.person {
                person.sitting.starting(&name);
            }
            let bar = self.bar(&name, config.iterations);
            let started = Instant::now();
            let trained = imitation::train_with(env, expert, learner, algo, config, &mut |r| {
                bar.set_message(format!("{metric} {:.2}", r.test.mean));
                bar.inc(1);
            })
            .with_context(|| format!("training {name}"))?;
            bar.finish_and_clear();
            let rows: Vec<ResultRow> = trained
                .records
                .iter()
                .map(|r| ResultRow::from_record(&name, metric, r))
                .collect();
            let outcomes: Vec<OutcomeRow> = trained
                .records
                .iter()
                .flat_map(|r| outcome_rows(&name, r))
                .collect();
            let disagreement: Vec<DisagreementRow> = trained
                .records
                .iter()
                .flat_map(|r| disagreement_rows(&name, r))
                .collect();
            let test_values = trained
                .records
                .iter()
                .find(|r| r.iteration == trained.selected_iteration)
                .map(|r| r.test_values.clone())
                .unwrap_or_default();
            let episodes: Vec<EpisodeValue> = test_values
                .iter()
                .enumerate()
                .map(|(episode, &value)| EpisodeValue { episode, value })
                .collect();
            // The settings and the policy first, then the rows, then the returned iteration
            // (with every other file's size and fingerprint): a checkpoint counts only once
            // all of them are there, whole.
            self.record_settings(&name)?;
            model_file::save_policy(&policy, &SavedPolicy::of(&name, &trained.policy))?;
            write_csv(&companion(&checkpoint, "episodes"), &episodes)?;
            write_csv(&companion(&checkpoint, "outcomes"), &outcomes)?;
            write_csv(&companion(&checkpoint, "disagreement"), &disagreement)?;
            write_csv(&checkpoint, &rows)?;
            write_selected(self.out, &name, trained.selected_iteration)?;
            if self.options.progress {
                eprintln!(
                    "{name}: {} iterations in {:.0} s",
                    config.iterations,
                    started.elapsed().as_secs_f64()
                );
            }
            finished.push(Finished {
                algo: name,
                rows,
                outcomes,
                disagreement,
                time: Some(trained.time),
                selected_iteration: trained.selected_iteration,
                test_values,
            });
            self.write_outputs(&finished)?;
            up_to_date = true;
        }
        // A run whose last algorithms came from checkpoints has not written them yet.
        if !up_to_date {
            self.write_outputs(&finished)?;
        }
        Ok(finished)
    }

    fn bar(&self, name: &str, iterations: u32) -> ProgressBar {
        if !self.options.progress {
            return ProgressBar::hidden();
        }
        let bar = ProgressBar::with_draw_target(
            Some(u64::from(iterations)),
            ProgressDrawTarget::stderr(),
        );
        bar.set_style(
            ProgressStyle::with_template(
                "{prefix:>12} [{bar:30}] iteration {pos}/{len}  {elapsed_precise} elapsed, ETA {eta}  {msg}",
            )
            .expect("a valid template")
            .progress_chars("=> "),
        );
        bar.set_prefix(name.to_string());
        bar.tick();
        bar
    }

    fn write_outputs(&self, finished: &[Finished]) -> Result<()> {
        let rows: Vec<ResultRow> = finished.iter().flat_map(|f| f.rows.clone()).collect();
        write_results(self.out, &rows)?;
        let returned: Vec<(String, u32)> = finished
            .iter()
            .map(|f| (f.algo.clone(), f.selected_iteration))
            .collect();
        let expert = expert_reference(self.out)?;
        let label = expert
            .as_ref()
            .map(|e| format!("expert (first {} test episodes)", e.n));
        learning_curves(
            &self.out.join("curves.png"),
            &rows,
            XAxis::DataPoints,
            &self.title,
            self.y_label,
            &Marks {
                returned: &returned,
                reference: label.as_deref().zip(expert.as_ref().map(|e| e.mean)),
            },
        )?;
        let outcomes: Vec<OutcomeRow> = finished.iter().flat_map(|f| f.outcomes.clone()).collect();
        if !outcomes.is_empty() {
            write_csv(&self.out.join("outcomes.csv"), &outcomes)?;
            outcome_bars(
                &self.out.join("outcomes.png"),
                &outcomes,
                &format!("{}: how test episodes end", self.title),
            )?;
        }
        let disagreement: Vec<DisagreementRow> = finished
            .iter()
            .flat_map(|f| f.disagreement.clone())
            .collect();
        if !disagreement.is_empty() {
            write_csv(&self.out.join("disagreement.csv"), &disagreement)?;
        }
        let paired = paired_rows(finished, "run");
        if !paired.is_empty() {
            write_csv(&self.out.join(PAIRED_FILE), &paired)?;
        }
        Ok(())
    }
}

/// An algorithm finished before in the run folder `out`, read back from its checkpoint and
/// policy.
fn kept(out: &Path, name: &str, checkpoint: &Path, policy: &Path) -> Result<Finished> {
    let (rows, selected_iteration) = check_whole(out, name)?;
    let selected = model_file::load_policy(policy)?;
    if selected.algorithm != name {
        bail!(
            "{}: holds a policy of {}, not {name}",
            policy.display(),
            selected.algorithm
        );
    }
    // The record holds the test episodes' file, so it is there.
    let test_values = read_rows::<EpisodeValue>(&companion(checkpoint, "episodes"))?
        .into_iter()
        .map(|e| e.value)
        .collect();
    Ok(Finished {
        algo: name.to_string(),
        rows,
        outcomes: read_rows(&companion(checkpoint, "outcomes"))?,
        disagreement: read_rows(&companion(checkpoint, "disagreement"))?,
        time: None,
        selected_iteration,
        test_values,
    })
}

fn selected_path(checkpoint: &Path) -> PathBuf {
    checkpoint.with_extension("selected")
}

/// The files of `algo`'s checkpoint in the run folder `out`, as paths relative to it: the
/// policy, the rows and their companions.
fn checkpoint_files(out: &Path, algo: &str) -> Vec<String> {
    let checkpoint = checkpoint_path(out, algo);
    let files = [
        settings_path(out, algo),
        policy_path(out, algo),
        companion(&checkpoint, "episodes"),
        companion(&checkpoint, "outcomes"),
        companion(&checkpoint, "disagreement"),
        checkpoint,
    ];
    files
        .iter()
        .map(|f| {
            f.strip_prefix(out)
                .expect("inside the run folder")
                .to_string_lossy()
                .into_owned()
        })
        .collect()
}

/// Writes `checkpoints/<algo>.selected`, last of a checkpoint's files: the returned
/// iteration, then every other file of the checkpoint with its size and fingerprint
/// ([`write_record`]), so that a resume can tell a whole checkpoint from one cut short or
/// edited ([`check_whole`]).
fn write_selected(out: &Path, algo: &str, iteration: u32) -> Result<()> {
    let path = selected_path(&checkpoint_path(out, algo));
    write_record(
        out,
        &path,
        &iteration.to_string(),
        &checkpoint_files(out, algo),
    )
}

/// Checks that every file of `algo`'s checkpoint in `out` is the one its `.selected` file
/// recorded ([`check_record`]); returns the checkpoint's rows and the iteration it returns.
pub fn check_whole(out: &Path, algo: &str) -> Result<(Vec<ResultRow>, u32)> {
    let checkpoint = checkpoint_path(out, algo);
    let selected = selected_path(&checkpoint);
    let head = check_record(out, &selected, &checkpoint_files(out, algo))?;
    let rows = read_checkpoint(&checkpoint)?;
    let iteration: u32 = head
        .parse()
        .with_context(|| format!("{}: line 1: not an iteration number", selected.display()))?;
    if !rows.iter().any(|r| r.iteration == iteration) {
        bail!(
            "{}: iteration {iteration} is not in the checkpoint",
            selected.display()
        );
    }
    Ok((rows, iteration))
}

/// How a record's last line starts: the fingerprint of the lines above it.
const RECORD_SEAL: &str = "whole ";

/// Writes the record `path` of a finished part of the run in `out`: `head` (what it holds, as
/// the part's readers want it), then each of `files` (relative to `out`) with its size in bytes
/// and its [`imitation::files::content_hash`], then a seal, the fingerprint of all of that, so
/// that an edit of the record itself shows too.
fn write_record(out: &Path, path: &Path, head: &str, files: &[String]) -> Result<()> {
    let mut text = format!("{head}\n");
    for file in files {
        let at = out.join(file);
        let bytes = std::fs::read(&at).with_context(|| format!("cannot read {}", at.display()))?;
        let hash = imitation::files::content_hash(&bytes);
        text += &format!("{file} {} {hash}\n", bytes.len());
    }
    text += &format!(
        "{RECORD_SEAL}{}\n",
        imitation::files::content_hash(text.as_bytes())
    );
    imitation::files::write_atomically(path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Checks the record `path` ([`write_record`]): sealed, listing each of `files` once, each
/// with the size and content it records. Returns the record's head.
fn check_record(out: &Path, path: &Path, files: &[String]) -> Result<String> {
    let limit = imitation::files::MAX_INPUT_BYTES;
    let text = imitation::files::read_text_bounded(path, limit)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
    // The seal is the last line, exactly as written: nothing after it, not even a space.
    let body_end = text
        .strip_suffix('\n')
        .and_then(|t| t.rfind('\n'))
        .map_or(0, |k| k + 1);
    let (body, seal) = text.split_at(body_end);
    let hash = imitation::files::content_hash(body.as_bytes());
    if seal != format!("{RECORD_SEAL}{hash}\n") {
        bail!(
            "{}: not sealed as this version writes it (cut short, edited, or written by an \
             older version)",
            path.display()
        );
    }
    let mut lines = body.lines();
    let head = lines.next().unwrap_or("").to_string();
    let mut listed: Vec<&str> = Vec::new();
    for (k, line) in lines.enumerate() {
        let at = || format!("{}: line {}", path.display(), k + 2);
        let fields: Vec<&str> = line.split(' ').collect();
        let [file, size, hash] = fields[..] else {
            bail!("{}: not `file size hash`", at());
        };
        if !files.iter().any(|f| f == file) || listed.contains(&file) {
            bail!(
                "{}: `{file}` is not one of the files it records, once",
                at()
            );
        }
        listed.push(file);
        let size: usize = size
            .parse()
            .with_context(|| format!("{}: `{size}` is not a size", at()))?;
        let file_path = out.join(file);
        let bytes = imitation::files::read_bounded(&file_path, limit)
            .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", file_path.display()))?;
        if bytes.len() != size {
            bail!(
                "{}: {} bytes where {} recorded {size} (cut short or edited)",
                file_path.display(),
                bytes.len(),
                path.display()
            );
        }
        if imitation::files::content_hash(&bytes) != hash {
            bail!(
                "{}: not the content {} recorded (edited since)",
                file_path.display(),
                path.display()
            );
        }
    }
    if let Some(missing) = files.iter().find(|f| !listed.contains(&f.as_str())) {
        bail!("{}: does not record `{missing}`", path.display());
    }
    Ok(head)
}
