//! `dagger-lab sweep mario|kart`: one experiment per value of the task's swept setting (the
//! stage difficulty, the track), each in its own sub-folder, gathered into `results.csv` with
//! the swept value as an extra first column and `final.png`, the returned policies' metric
//! against it. `--resume DIR` goes on with an interrupted sweep: finished experiments are
//! kept, the others resume.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::{ArgMatches, Args, FromArgMatches};
use serde::{Deserialize, Serialize};

use super::experiment::ExperimentArgs;
use crate::config;
use crate::experiment::{expert_reference, run_plan};
use crate::plot::{learning_curves, XAxis};
use crate::results::{claim_out_dir, print_table, ResultRow};
use crate::tasks::{Axis, Plan, Task};

/// Test episodes the expert plays (at most) in each experiment of a sweep, for the reference
/// line.
const EXPERT_EPISODES: usize = 48;

/// The file in a sweep's folder that holds what it sweeps over and the base settings.
const SWEEP_FILE: &str = "sweep.toml";

/// A sweep of task `T`: its own flag, named by the task's [`Axis`], and every flag of the
/// task's experiment, which apply to each experiment of the sweep.
#[derive(Debug)]
pub struct SweepArgs<T: Task> {
    /// The swept values, when given.
    pub values: Option<Vec<String>>,
    /// Whether the swept setting's own flag (`--difficulty`) was given, which a sweep refuses.
    pub single_given: bool,
    /// The experiment's flags.
    pub base: ExperimentArgs<T>,
}

impl<T: Task> FromArgMatches for SweepArgs<T> {
    fn from_arg_matches(matches: &ArgMatches) -> Result<Self, clap::Error> {
        let axis = T::axis();
        Ok(SweepArgs {
            values: matches.get_one::<Vec<String>>(axis.flag).cloned(),
            single_given: matches.contains_id(axis.field),
            base: ExperimentArgs::from_arg_matches(matches)?,
        })
    }

    fn update_from_arg_matches(&mut self, matches: &ArgMatches) -> Result<(), clap::Error> {
        *self = SweepArgs::from_arg_matches(matches)?;
        Ok(())
    }
}

impl<T: Task> Args for SweepArgs<T> {
    fn augment_args(command: clap::Command) -> clap::Command {
        let axis = T::axis();
        // The sweep's own flag first, as its help shows it.
        ExperimentArgs::<T>::augment_args(
            command.arg(
                clap::Arg::new(axis.flag)
                    .long(axis.flag)
                    .value_name(axis.value_name)
                    .help(axis.help)
                    .value_parser(clap::builder::ValueParser::new(axis.parse)),
            ),
        )
    }

    fn augment_args_for_update(command: clap::Command) -> clap::Command {
        SweepArgs::<T>::augment_args(command)
    }
}

/// What a sweep's folder records.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile<C> {
    /// The swept values, as given (difficulties or tracks).
    points: Vec<String>,
    base: C,
}

/// `dagger-lab sweep`: which task to sweep.
#[derive(clap::Args, Debug)]
pub struct SweepCommand {
    /// The task.
    #[command(subcommand)]
    pub task: crate::tasks::registry::SweepTask,
}

/// Runs the sweep the flags ask for.
pub fn run<T: Task>(args: &SweepArgs<T>) -> Result<()> {
    let axis = T::axis();
    if args.single_given {
        bail!(
            "sweep {} takes --{}, not --{}",
            T::NAME,
            axis.flag,
            axis.field.replace('_', "-")
        );
    }
    let resolved = args.base.resolve_for_sweep(args.values.is_some())?;
    let values = args.values.clone().unwrap_or_else(axis.default);
    sweep::<T>(resolved, values, &axis)
}

/// A sweep's folder name for one swept value.
fn sub_folder(out: &Path, column: &str, k: usize, point: &str) -> PathBuf {
    let safe: String = point
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect();
    out.join(format!("{column}-{:02}-{safe}", k))
}

fn sweep<T: Task>(
    resolved: config::Resolved<T::Config>,
    points: Vec<String>,
    axis: &Axis<T::Config>,
) -> Result<()> {
    let (column, y_label) = (axis.column, T::Y_LABEL);
    let out = &resolved.out;
    let sweep_path = out.join(SWEEP_FILE);
    // A fresh sweep checks (and pins the inputs of) every experiment before anything is
    // written, and runs those plans; a resumed one makes each plan as it comes to it.
    let (points, base, source, checked) = if resolved.resume {
        let source = sweep_path.display().to_string();
        let text = std::fs::read_to_string(&sweep_path)
            .with_context(|| format!("cannot resume: cannot read {source}"))?;
        let file: SweepFile<T::Config> = config::parse(&text, &source)?;
        (file.points, file.base, source, Vec::new())
    } else {
        let file = SweepFile {
            points,
            base: resolved.config,
        };
        let checked = file
            .points
            .iter()
            .map(|point| {
                let mut config = file.base.clone();
                (axis.set)(&mut config, point)?;
                Plan::<T>::fresh(config, &resolved.source)
            })
            .collect::<Result<Vec<_>>>()?;
        let mut ours = vec![
            SWEEP_FILE,
            "results.csv",
            "final.png",
            crate::report::REPORT_FILE,
            "*.partial",
            "*.partial.png",
        ];
        let sub_folders = format!("{column}-*");
        ours.push(&sub_folders);
        let again = format!(
            "give --resume {} to go on with the sweep there",
            out.display()
        );
        claim_out_dir(out, &ours, resolved.overwrite, &again)?;
        imitation::files::write_atomically(&sweep_path, config::write(&file).as_bytes())
            .with_context(|| format!("cannot write {}", sweep_path.display()))?;
        (file.points, file.base, resolved.source, checked)
    };
    let mut checked = checked.into_iter();
    if points.is_empty() {
        bail!("{source}: nothing to sweep over");
    }
    let mut finals: Vec<ResultRow> = Vec::new();
    let mut all: Vec<(String, ResultRow)> = Vec::new();
    for (k, point) in points.iter().enumerate() {
        let dir = sub_folder(out, column, k, point);
        let resume = resolved.resume && dir.join(crate::experiment::CONFIG_FILE).exists();
        let plan = match checked.next() {
            Some(plan) => plan,
            // A resumed experiment runs on the settings it saved, its inputs' hashes included.
            None if resume => {
                let (path, text) = crate::experiment::saved_config(&dir)?;
                Plan::<T>::new(config::parse(&text, &path.display().to_string())?, &source)?
            }
            None => {
                let mut config = base.clone();
                (axis.set)(&mut config, point)?;
                Plan::<T>::fresh(config, &source)?
            }
        };
        eprintln!("{column} {point}: {}", dir.display());
        let expert_episodes = (T::protocol(plan.config()).test.value as usize).min(EXPERT_EPISODES);
        // The sweep owns its sub-folders: one without a configuration starts afresh.
        let finished = run_plan(&plan, &dir, resume, true, true, expert_episodes)?;
        // The plot's x rides in `iteration`: the difficulty, or the track's place (from 1).
        let x = (axis.x)(point).unwrap_or(k as u32 + 1);
        for f in &finished {
            all.extend(f.rows.iter().map(|r| (point.clone(), r.clone())));
            finals.push(ResultRow {
                iteration: x,
                ..f.returned().clone()
            });
        }
        if let Some(expert) = expert_reference(&dir)? {
            finals.push(ResultRow {
                iteration: x,
                ..expert
            });
        }
    }
    let path = out.join("results.csv");
    let mut builder = csv::WriterBuilder::new();
    builder.has_headers(false);
    crate::results::write_csv_with(&path, builder, |writer| {
        writer.write_record([
            column,
            "algo",
            "iteration",
            "data_points",
            "metric",
            "mean",
            "ci_low",
            "ci_high",
            "n",
        ])?;
        // The swept value, then the row as in every results.csv.
        all.iter()
            .try_for_each(|(point, r)| writer.serialize((point, r)))
    })?;
    let title = (axis.title)(y_label, &points);
    // One series per algorithm, the expert's last.
    finals.sort_by_key(|r| r.algo == "expert");
    learning_curves(
        &out.join("final.png"),
        &finals,
        XAxis::Other(axis.x_label),
        &title,
        y_label,
        &Default::default(),
    )?;
    let table: Vec<Vec<String>> = finals
        .iter()
        .map(|r| {
            vec![
                r.iteration.to_string(),
                r.algo.clone(),
                format!("{:.2} [{:.2}, {:.2}]", r.mean, r.ci_low, r.ci_high),
            ]
        })
        .collect();
    let header = [column, "algo", "returned policy (95% CI)"];
    print_table(&header, &table);
    // The sweep's page: its figure and table, and each experiment's own page.
    let mut body = crate::report::figure("final.png", &title);
    body += &crate::report::table(&header, &table);
    body += "<h2>The experiments</h2>\n<ul>\n";
    for (k, point) in points.iter().enumerate() {
        let dir = sub_folder(out, column, k, point);
        let name = dir
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        body += &format!(
            "<li><a href=\"{}/{}\">{column} {}</a></li>\n",
            crate::report::escape(&name),
            crate::report::REPORT_FILE,
            crate::report::escape(point)
        );
    }
    body += "</ul>\n";
    let report = out.join(crate::report::REPORT_FILE);
    let page = crate::report::page(&format!("{} sweep: {}", T::NAME, title), &body);
    imitation::files::write_atomically(&report, page.as_bytes())
        .with_context(|| format!("cannot write {}", report.display()))?;
    println!("wrote {}", path.display());
    println!("report: {}", report.display());
    Ok(())
}
