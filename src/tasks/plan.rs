//! Settings checked into a [`Plan`]: the shared protocol's ranges, the algorithms' names,
//! the train configuration, and the env, expert and learner built from them.

use anyhow::Result;
use imitation::{Algorithm, Budget, Learner, TrainConfig};

use crate::config::{self, out_of_range};

use super::*;

/// Checked settings, ready to run.
pub struct Plan<T: Task> {
    config: T::Config,
    algos: Vec<Algorithm>,
    train: TrainConfig,
    parts: Parts<T>,
}

impl<T: Task> Plan<T> {
    /// Checks `config` (naming `source`, a file or the command line, in errors) and builds
    /// what it asks for.
    pub fn new(config: T::Config, source: &str) -> Result<Plan<T>> {
        let (algos, train) = Self::check(&config, source)?;
        let parts = T::build(&config)?;
        parts
            .learner
            .check()
            .map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
        // The report's animations play at the env's rate: a task's env must have one, and
        // a run should not learn that only once it has trained.
        decision_rate::<T>(&parts.env)?;
        Ok(Plan {
            config,
            algos,
            train,
            parts,
        })
    }

    /// Checks `config` as [`Plan::new`] does, without building anything: its algorithms and
    /// how they train.
    pub fn check(config: &T::Config, source: &str) -> Result<(Vec<Algorithm>, TrainConfig)> {
        let protocol = T::protocol(config);
        let algos = check_protocol(&protocol, source)?;
        T::check(config, source)?;
        let train = train_config(&protocol);
        train.check()?;
        Ok((algos, train))
    }

    /// Checks the settings of a fresh run after recording its input files (see
    /// [`Task::pin_inputs`]); a resumed run uses [`Plan::new`] on the settings it saved.
    pub fn fresh(mut config: T::Config, source: &str) -> Result<Plan<T>> {
        T::pin_inputs(&mut config)?;
        Plan::new(config, source)
    }

    /// The plan of a run's settings: a resumed run's as saved ([`Plan::new`]), a fresh one's
    /// with its input files recorded ([`Plan::fresh`]).
    pub fn for_run(config: T::Config, source: &str, resume: bool) -> Result<Plan<T>> {
        if resume {
            Plan::new(config, source)
        } else {
            Plan::fresh(config, source)
        }
    }

    /// The settings it was made from.
    pub fn config(&self) -> &T::Config {
        &self.config
    }

    /// The algorithms to run, in order.
    pub fn algos(&self) -> &[Algorithm] {
        &self.algos
    }

    /// How every algorithm trains and is measured.
    pub fn train(&self) -> &TrainConfig {
        &self.train
    }

    /// The env, expert and learner.
    pub fn parts(&self) -> &Parts<T> {
        &self.parts
    }

    /// The line printed above the summary table.
    pub fn headline(&self) -> String {
        // A task with a fixed set of test episodes (level files) plays each once at most, and
        // says when the test count cuts the set short.
        let asked = T::protocol(&self.config).test.value;
        let held = imitation::Env::split_size(&self.parts.env, imitation::Split::Test);
        let test = held.map_or(asked, |n| asked.min(n as u64));
        let cut = match held {
            Some(n) if n as u64 > asked => {
                format!(" (of the {n} in the test split: the test count is {asked})")
            }
            _ => String::new(),
        };
        format!(
            "{}: {} on {test} {}{cut}",
            T::title(&self.config),
            T::Y_LABEL,
            T::TEST_EPISODES
        )
    }
}

/// An input file's path made absolute (so that a resume from another folder finds it) and its
/// content's hash, for [`Task::pin_inputs`].
pub fn pin(path: &std::path::Path) -> Result<(std::path::PathBuf, String)> {
    let absolute = std::path::absolute(path)
        .map_err(|e| anyhow::anyhow!("{}: cannot resolve the path: {e}", path.display()))?;
    let bytes = imitation::files::read_pinned(&absolute, None).map_err(anyhow::Error::msg)?;
    Ok((absolute, imitation::files::content_hash(&bytes)))
}

/// Checks the shared settings; returns the typed algorithms.
pub(super) fn check_protocol(p: &Protocol, source: &str) -> Result<Vec<Algorithm>> {
    if p.algos.is_empty() {
        return Err(out_of_range(source, "algos", "a non-empty list", "[]"));
    }
    let algos = parse_algos(p.algos, source)?;
    refuse_repeats(&algos, &config::where_set(source, "algos"))?;
    if !(1..=1_000).contains(&p.iterations) {
        return Err(out_of_range(
            source,
            "iterations",
            "1 to 1000",
            p.iterations,
        ));
    }
    in_range(source, p.budget, 1, "")?;
    in_range(source, p.test, 2, " (a confidence interval needs 2)")?;
    in_range(source, p.validation, 0, "")?;
    if let Some(d) = p.diagnostics {
        in_range(source, d, 0, "")?;
    }
    Ok(algos)
}

pub(super) fn in_range(source: &str, s: Count, min: u64, why: &str) -> Result<()> {
    if (min..=s.max).contains(&s.value) {
        return Ok(());
    }
    let expected = format!("{min} to {}{why}", s.max);
    Err(out_of_range(source, s.field, &expected, s.value))
}

/// The trainers' configuration of checked shared settings.
pub(super) fn train_config(p: &Protocol) -> TrainConfig {
    let episodes = |s: Count| Budget::Episodes(s.value as usize);
    TrainConfig {
        iterations: p.iterations,
        budget: if p.budget_is_points {
            Budget::Points(p.budget.value as usize)
        } else {
            episodes(p.budget)
        },
        validation: episodes(p.validation),
        test: episodes(p.test),
        diagnostics: match p.diagnostics {
            Some(d) => Budget::Episodes(d.value.min(p.test.value) as usize),
            None => Budget::Episodes(0),
        },
        seed: p.seed,
        eval_seed: p.eval_seed,
        mixture: p.mixture,
        update: p.update,
    }
}

/// Refuses a list of algorithms that names one twice (both would write the same files);
/// `setting` names where the list came from.
pub fn refuse_repeats<A: std::fmt::Display>(algos: &[A], setting: &str) -> Result<()> {
    refuse_repeated(algos, setting, "algorithm")
}

/// Refuses a list that names one `item` (an algorithm, a swept value) twice, naming it and
/// `setting`, where the list came from.
pub fn refuse_repeated<A: std::fmt::Display>(items: &[A], setting: &str, item: &str) -> Result<()> {
    let mut seen = std::collections::HashSet::new();
    match items
        .iter()
        .map(A::to_string)
        .find(|a| !seen.insert(a.clone()))
    {
        Some(twice) => Err(anyhow::anyhow!(
            "{setting}: `{twice}` is given twice (each {item} runs once)"
        )),
        None => Ok(()),
    }
}

/// Parses algorithm names from a configuration, naming the entry that is wrong.
pub fn parse_algos(names: &[String], source: &str) -> Result<Vec<Algorithm>> {
    names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            name.parse::<Algorithm>().map_err(|e| {
                let algos = config::where_set(source, "algos");
                anyhow::anyhow!("{algos}, entry {}: {e}", k + 1)
            })
        })
        .collect()
}
