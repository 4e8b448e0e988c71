//! The experiment's run: its folder prepared (or checked, resumed), each algorithm trained
//! or kept from its checkpoint, the outputs written after each.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use imitation::{Algorithm, Env, Expert, Learner, TrainConfig};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use learners::{model_file, SavedModel, SavedPolicy};

use crate::diagnostics::outcome_bars;
use crate::plot::{run_curves, Marks};
use crate::results::{write_csv, write_results, DisagreementRow, Finished, OutcomeRow, ResultRow};
use crate::run_folder::{
    claim_out_dir, create_out_dir, policy_path, remove_partials, saved_config, CONFIG_FILE,
    EXPERT_FILE, PAIRED_FILE, RUN_FILES,
};

use super::checkpoints::*;
use super::*;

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
                &[ResultRow::new("expert", 0, (0, 0), metric, &summary)],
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
            let trained = imitation::train_with(env, expert, learner, algo, config, &mut |r, _| {
                bar.set_message(format!("{metric} {:.2}", r.test.mean));
                bar.inc(1);
            })
            .with_context(|| format!("training {name}"))?;
            bar.finish_and_clear();
            let done = Finished::of(&name, metric, &trained.records, trained.selected_iteration);
            let (rows, outcomes, disagreement) = (&done.rows, &done.outcomes, &done.disagreement);
            let test_values = &done.test_values;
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
            write_csv(&companion(&checkpoint, "outcomes"), outcomes)?;
            write_csv(&companion(&checkpoint, "disagreement"), disagreement)?;
            write_csv(&checkpoint, rows)?;
            write_selected(self.out, &name, trained.selected_iteration)?;
            if self.options.progress {
                eprintln!(
                    "{name}: {} iterations in {:.0} s",
                    config.iterations,
                    started.elapsed().as_secs_f64()
                );
            }
            finished.push(Finished {
                time: Some(trained.time),
                ..done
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
        write_outputs(self.out, &self.title, self.y_label, finished)
    }
}

/// Writes what a run's folder shows of its finished algorithms: `results.csv`, the curves
/// (with the expert's reference line where `expert.csv` is there), the outcomes and their
/// bars, the disagreement and the paired comparisons with supervised learning.
pub fn write_outputs(
    out: &std::path::Path,
    title: &str,
    y_label: &str,
    finished: &[Finished],
) -> Result<()> {
    let rows: Vec<ResultRow> = finished.iter().flat_map(|f| f.rows.clone()).collect();
    write_results(out, &rows)?;
    let returned: Vec<(String, u32)> = finished
        .iter()
        .map(|f| (f.algo.clone(), f.selected_iteration))
        .collect();
    let expert = expert_line(out)?;
    run_curves(
        out,
        &rows,
        title,
        y_label,
        &Marks {
            returned: &returned,
            reference: expert.as_ref().map(|(label, mean)| (label.as_str(), *mean)),
        },
    )?;
    let outcomes: Vec<OutcomeRow> = finished.iter().flat_map(|f| f.outcomes.clone()).collect();
    if !outcomes.is_empty() {
        write_csv(&out.join("outcomes.csv"), &outcomes)?;
        outcome_bars(
            &out.join("outcomes.png"),
            &outcomes,
            &format!("{title}: how test episodes end"),
        )?;
    }
    let disagreement: Vec<DisagreementRow> = finished
        .iter()
        .flat_map(|f| f.disagreement.clone())
        .collect();
    if !disagreement.is_empty() {
        write_csv(&out.join("disagreement.csv"), &disagreement)?;
    }
    let paired = paired_rows(finished, "run");
    if !paired.is_empty() {
        write_csv(&out.join(PAIRED_FILE), &paired)?;
    }
    Ok(())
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
