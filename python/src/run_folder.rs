//! A Gymnasium run's folder (`train(..., out=DIR)`): written as the command line writes a
//! run's (config.toml, results.csv, the curves, outcomes, paired comparisons, the policies,
//! report.html), with a checkpoint of each finished run (`checkpoints/ALGO.toml`: its records,
//! returned iteration and times) so that `resume=True` goes on where a stopped run left off,
//! to the same files.

use std::path::{Path, PathBuf};

use imitation::{Budget, Disagreement, IterationRecord, Summary, TimeSpent, Update};
use learners::model_file;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::{PyResult, Python};
use serde::{Deserialize, Serialize};

use crate::animate::{animate, animation_path, ANIMATION_DECISIONS};
use crate::gym::OUTCOMES;
use crate::train::{episodes_of, Plan, Run};

/// A run finished before, read back from its folder: its seed, its algorithm, the run.
pub(crate) type Finished = (u64, String, Run);

/// A Gymnasium run's folders: `out` itself for one seed, `out/seed-S` for each of several
/// (as the command line's `--seeds`), written as the command line writes a run's results.
pub(crate) struct RunFolders {
    out: PathBuf,
    several: bool,
    /// `config.toml`: the settings `train` was given.
    settings: String,
    title: String,
    /// `report.html`'s sentence under the title: the score and its test episodes.
    headline: String,
}

/// The settings of a Gymnasium run, as its `config.toml` keeps them (not the threads, which
/// change nothing in the results, as the command line's configuration does not).
#[derive(serde::Serialize)]
struct GymSettings<'a> {
    env: &'a str,
    algos: Vec<String>,
    learner: &'static str,
    lambda: f64,
    iterations: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    points: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    episodes: Option<usize>,
    validation: usize,
    test: usize,
    seeds: &'a [u64],
    update: &'static str,
}

impl RunFolders {
    /// Claims the folders for `plan`'s run, refused where one holds anything unless
    /// `overwrite`.
    fn claim(out: &Path, plan: &Plan, env: &str, overwrite: bool) -> PyResult<Self> {
        let fail = |e: String| {
            PyValueError::new_err(format!("{e}; or resume=True to go on with the run there"))
        };
        let folders = Self::of(out, plan, env)?;
        if folders.several {
            for &seed in &plan.seeds {
                dagger_lab::claim_run_folder(&folders.folder(seed), overwrite, "overwrite=True")
                    .map_err(|e| fail(format!("{e:#}")))?;
            }
        } else {
            dagger_lab::claim_run_folder(out, overwrite, "overwrite=True")
                .map_err(|e| fail(format!("{e:#}")))?;
        }
        Ok(folders)
    }

    /// The folders of `plan`'s run in `out`, with its settings as config.toml writes them.
    fn of(out: &Path, plan: &Plan, env: &str) -> PyResult<Self> {
        let several = plan.seeds.len() > 1;
        let folders = RunFolders {
            out: out.to_path_buf(),
            several,
            settings: toml::to_string(&GymSettings {
                env,
                algos: plan.algorithms.iter().map(ToString::to_string).collect(),
                learner: plan.learner.name(),
                lambda: plan.learner.lambda(),
                iterations: plan.config.iterations,
                points: match plan.config.budget {
                    Budget::Points(p) => Some(p),
                    _ => None,
                },
                episodes: match plan.config.budget {
                    Budget::Episodes(e) => Some(e),
                    _ => None,
                },
                validation: episodes_of(plan.config.validation),
                test: episodes_of(plan.config.test),
                seeds: &plan.seeds,
                update: match plan.config.update {
                    Update::Refit => "refit",
                    Update::Online => "online",
                },
            })
            .map_err(|e| PyRuntimeError::new_err(format!("cannot write the settings: {e}")))?,
            title: format!("{env} (dagger_lab.train)"),
            headline: format!(
                "{env} (dagger_lab.train): return on {} test episodes",
                episodes_of(plan.config.test)
            ),
        };
        Ok(folders)
    }

    fn folder(&self, seed: u64) -> PathBuf {
        if self.several {
            self.out.join(format!("seed-{seed}"))
        } else {
            self.out.clone()
        }
    }

    /// Writes seed `seed`'s folder with its runs among `written`.
    pub(crate) fn write(&self, seed: u64, written: &[(u64, String, Run)]) -> PyResult<()> {
        let runs: Vec<dagger_lab::ForeignRun<'_>> = written
            .iter()
            .filter(|(s, _, _)| *s == seed)
            .map(|(_, algo, run)| dagger_lab::ForeignRun {
                algo,
                records: &run.records,
                selected_iteration: run.selected_iteration,
                policy: &run.saved,
            })
            .collect();
        let folder = self.folder(seed);
        // The expert's animation and the runs', where the env drew them.
        let animations: Vec<(String, String)> = std::iter::once("expert")
            .chain(runs.iter().map(|r| r.algo))
            .filter(|who| animation_path(&folder, who).is_file())
            .map(|who| {
                let file = animation_path(&folder, who);
                let file = file.strip_prefix(&folder).expect("inside the folder");
                (file.to_string_lossy().into_owned(), who.to_string())
            })
            .collect();
        dagger_lab::write_run(
            &folder,
            &self.settings,
            &self.title,
            &self.headline,
            "return",
            &runs,
            &animations,
            ANIMATION_DECISIONS,
        )
        .map_err(|e| PyRuntimeError::new_err(format!("{}: {e:#}", folder.display())))
    }
}

impl RunFolders {
    /// The folders for `plan`'s run: claimed afresh (refused where one holds anything, unless
    /// `overwrite`), or with `resume`, gone on with: a folder of the same settings keeps the
    /// runs it finished (returned, in the plan's order), a folder without a run is claimed.
    pub(crate) fn open(
        out: &Path,
        plan: &Plan,
        env: &str,
        overwrite: bool,
        resume: bool,
    ) -> PyResult<(Self, Vec<Finished>)> {
        if !resume {
            return Ok((Self::claim(out, plan, env, overwrite)?, Vec::new()));
        }
        let folders = Self::of(out, plan, env)?;
        let mut finished = Vec::new();
        for &seed in &plan.seeds {
            let folder = folders.folder(seed);
            let config = folder.join("config.toml");
            match std::fs::read_to_string(&config) {
                Ok(text) if text == folders.settings => {}
                Ok(text) => {
                    return Err(PyValueError::new_err(format!(
                        "{}: the run there was made with other settings, and resume=True goes \
                         on only with the same ones: {}",
                        config.display(),
                        differences(&text, &folders.settings)
                    )))
                }
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    dagger_lab::claim_run_folder(&folder, false, "overwrite=True").map_err(
                        |e| {
                            PyValueError::new_err(format!(
                                "{e:#} (resume=True goes on with a folder of dagger_lab.train's, \
                             which has a config.toml)"
                            ))
                        },
                    )?;
                    continue;
                }
                Err(e) => {
                    return Err(PyValueError::new_err(format!(
                        "{}: cannot read it: {e}",
                        config.display()
                    )))
                }
            }
            for algorithm in &plan.algorithms {
                let name = algorithm.to_string();
                if let Some(run) = read_checkpoint(&folder, &name, seed)? {
                    finished.push((seed, name, run));
                }
            }
        }
        Ok((folders, finished))
    }

    /// Draws the animations of `run` (`algo` on `seed`: its returned policy on the seed's first
    /// test episode) and, the first time, the expert's, where the env renders RGB arrays.
    pub(crate) fn animate(
        &self,
        py: Python<'_>,
        plan: &Plan,
        seed: u64,
        algo: &str,
        run: &Run,
    ) -> PyResult<()> {
        let folder = self.folder(seed);
        let expert = animation_path(&folder, "expert");
        if !expert.is_file() && !animate(py, plan, seed, None, &expert)? {
            return Ok(());
        }
        let policy = plan.policy(py, run.saved.clone());
        animate(
            py,
            plan,
            seed,
            Some(&policy),
            &animation_path(&folder, algo),
        )?;
        Ok(())
    }

    /// Writes the checkpoint of `run` (`algo` on `seed`), after its folder's files: its being
    /// there says they are whole.
    pub(crate) fn checkpoint(&self, seed: u64, algo: &str, run: &Run) -> PyResult<()> {
        let path = checkpoint_path(&self.folder(seed), algo);
        let fail = |e: String| PyRuntimeError::new_err(format!("{}: {e}", path.display()));
        let checkpoint = Checkpoint {
            algorithm: algo.to_string(),
            seed,
            selected_iteration: run.selected_iteration,
            seconds: [
                run.time.roll_in.as_secs_f64(),
                run.time.fit.as_secs_f64(),
                run.time.evaluation.as_secs_f64(),
                run.time.diagnostics.as_secs_f64(),
            ],
            records: run.records.iter().map(RecordFile::of).collect(),
        };
        let text = toml::to_string(&checkpoint).map_err(|e| fail(e.to_string()))?;
        let folder = path.parent().expect("checkpoints/");
        std::fs::create_dir_all(folder).map_err(|e| fail(e.to_string()))?;
        imitation::files::write_atomically(&path, text.as_bytes()).map_err(|e| fail(e.to_string()))
    }
}

/// The lines of `found` and of `wanted` that the other lacks, for an error message.
fn differences(found: &str, wanted: &str) -> String {
    let only = |a: &str, b: &str| -> Vec<String> {
        let others: Vec<&str> = b.lines().collect();
        a.lines()
            .filter(|line| !others.contains(line))
            .map(|line| format!("`{line}`"))
            .collect()
    };
    format!(
        "the folder's {} against this call's {}",
        only(found, wanted).join(", "),
        only(wanted, found).join(", ")
    )
}

/// `checkpoints/ALGO.toml` of a run folder.
fn checkpoint_path(folder: &Path, algo: &str) -> PathBuf {
    folder
        .join("checkpoints")
        .join(format!("{}.toml", dagger_lab::file_stem(algo)))
}

/// The run of `algo` on `seed` that `folder` finished, if its checkpoint is there: its records
/// from the checkpoint, its policy from `policy-ALGO.json`.
fn read_checkpoint(folder: &Path, algo: &str, seed: u64) -> PyResult<Option<Run>> {
    let path = checkpoint_path(folder, algo);
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(PyValueError::new_err(format!("{}: {e}", path.display()))),
    };
    let fail = |e: String| PyValueError::new_err(format!("{}: {e}", path.display()));
    let checkpoint: Checkpoint = toml::from_str(&text).map_err(|e| fail(e.to_string()))?;
    if checkpoint.algorithm != algo || checkpoint.seed != seed {
        return Err(fail(format!(
            "the checkpoint of {} on seed {}, where {algo} on seed {seed} was looked for",
            checkpoint.algorithm, checkpoint.seed
        )));
    }
    let policy_file = dagger_lab::policy_path(folder, algo);
    let saved = model_file::load_policy(&policy_file).map_err(|e| fail(e.to_string()))?;
    let records = checkpoint
        .records
        .into_iter()
        .map(RecordFile::record)
        .collect::<Result<Vec<_>, String>>()
        .map_err(fail)?;
    let [roll_in, fit, evaluation, diagnostics] =
        checkpoint.seconds.map(std::time::Duration::from_secs_f64);
    Ok(Some(Run {
        records,
        selected_iteration: checkpoint.selected_iteration,
        time: TimeSpent {
            roll_in,
            fit,
            evaluation,
            diagnostics,
            ..TimeSpent::default()
        },
        saved,
    }))
}

/// A finished run's checkpoint, as `checkpoints/ALGO.toml` holds it.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Checkpoint {
    algorithm: String,
    seed: u64,
    selected_iteration: u32,
    /// Seconds of its training roll-outs and labels, fits, evaluation and disagreement.
    seconds: [f64; 4],
    records: Vec<RecordFile>,
}

/// A test or validation summary in a checkpoint.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SummaryFile {
    mean: f64,
    ci_low: f64,
    ci_high: f64,
    n: usize,
}

impl SummaryFile {
    fn of(s: &Summary) -> Self {
        SummaryFile {
            mean: s.mean,
            ci_low: s.ci_low,
            ci_high: s.ci_high,
            n: s.n,
        }
    }

    fn summary(self) -> Summary {
        Summary {
            mean: self.mean,
            ci_low: self.ci_low,
            ci_high: self.ci_high,
            n: self.n,
        }
    }
}

/// An iteration's record in a checkpoint (TOML keeps every float exactly, NaN too).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RecordFile {
    iteration: u32,
    beta: f64,
    new_points: usize,
    data_points: usize,
    expert_labels: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    validation: Option<SummaryFile>,
    test: SummaryFile,
    test_values: Vec<f64>,
    outcomes: Vec<(String, usize)>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    disagreement: Option<(Vec<f64>, Vec<f64>)>,
}

impl RecordFile {
    fn of(r: &IterationRecord) -> Self {
        RecordFile {
            iteration: r.iteration,
            beta: r.beta,
            new_points: r.new_points,
            data_points: r.data_points,
            expert_labels: r.expert_labels,
            validation: r.validation.as_ref().map(SummaryFile::of),
            test: SummaryFile::of(&r.test),
            test_values: r.test_values.clone(),
            outcomes: r
                .outcomes
                .iter()
                .map(|(o, n)| (o.to_string(), *n))
                .collect(),
            disagreement: r
                .disagreement
                .as_ref()
                .map(|d| (d.own.clone(), d.expert.clone())),
        }
    }

    fn record(self) -> Result<IterationRecord, String> {
        let outcomes = self
            .outcomes
            .into_iter()
            .map(|(name, n)| match OUTCOMES.iter().find(|o| **o == name) {
                Some(outcome) => Ok((*outcome, n)),
                None => Err(format!(
                    "iteration {}: outcome `{name}` is none of {OUTCOMES:?}",
                    self.iteration
                )),
            })
            .collect::<Result<Vec<_>, String>>()?;
        Ok(IterationRecord {
            iteration: self.iteration,
            beta: self.beta,
            new_points: self.new_points,
            data_points: self.data_points,
            expert_labels: self.expert_labels,
            validation: self.validation.map(SummaryFile::summary),
            test: self.test.summary(),
            test_values: self.test_values,
            outcomes,
            disagreement: self
                .disagreement
                .map(|(own, expert)| Disagreement { own, expert }),
        })
    }
}
