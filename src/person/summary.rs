//! The person beside the machine expert: `DIR/person/summary.csv` (one row per split,
//! iteration and mode, and one for all frames) and `DIR/person/agreement.png` (the kart: the
//! person's steering against pure pursuit's, frame by frame; Mario: how often each button
//! agrees with the planner's), over the states' labels as they stand at the end of the log.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use anyhow::Result;
use imitation::Action;
use plotters::prelude::*;

use super::api::{mode_name, split_rank, ActionKind};
use super::store::{Row, Store};
use crate::plot::{finish_png, partial_png, register_font};

/// The table's file in the run's folder.
pub const SUMMARY_FILE: &str = "person/summary.csv";
/// The picture's file in the run's folder.
pub const PICTURE_FILE: &str = "person/agreement.png";

/// Steering this close to the expert's counts as agreeing.
pub const STEERING_TOLERANCE: f32 = 0.1;

/// A labelled state: the person's action and the machine's, with where it was asked.
struct Pair<'a> {
    row: &'a Row,
    person: Action,
    machine: Action,
    /// The person's seconds on this frame: the time since the row before, every row of it
    /// (relabels and undos too), each gap at most [`PAUSE_SECONDS`].
    spent: f64,
}

/// The longest gap between two answers counted as the person's time: a longer one was a
/// pause (the run fitting or testing, a break), not labelling.
pub const PAUSE_SECONDS: f64 = 30.0;

/// The last row of each state at each place, if it holds a label, in the order first asked.
fn pairs(store: &Store) -> Vec<Pair<'_>> {
    type Place<'a> = (&'a str, &'a str, u32, Option<u64>, Option<u32>);
    let kind = store.kind();
    let mut last: HashMap<Place, usize> = HashMap::new();
    let mut spent: HashMap<Place, f64> = HashMap::new();
    let mut order: Vec<Place> = Vec::new();
    let rows = store.rows();
    for (k, row) in rows.iter().enumerate() {
        let place = (
            row.state.as_str(),
            row.split.as_str(),
            row.iteration,
            row.episode,
            row.step,
        );
        if last.insert(place, k).is_none() {
            order.push(place);
        }
        let gap = k.checked_sub(1).map_or(0.0, |j| row.time - rows[j].time);
        *spent.entry(place).or_default() += gap.clamp(0.0, PAUSE_SECONDS);
    }
    order
        .iter()
        .filter_map(|state| {
            let row = &store.rows()[last[state]];
            Some(Pair {
                row,
                person: kind.parse_text(&row.label).ok()?,
                machine: kind.parse_text(&row.expert).ok()?,
                spent: spent[state],
            })
        })
        .collect()
}

/// Writes the table and the picture (nothing when no label was given).
pub fn write(out: &Path, store: &Store) -> Result<()> {
    if store.is_empty() {
        return Ok(());
    }
    let pairs = pairs(store);
    if pairs.is_empty() {
        return Ok(());
    }
    let kind = store.kind();
    // In the run's order of algorithms, then by split, iteration and mode.
    let mut algorithms: Vec<&str> = Vec::new();
    let mut groups: BTreeMap<(usize, u8, u32, &str), Vec<&Pair>> = BTreeMap::new();
    for p in &pairs {
        let algorithm = match algorithms.iter().position(|a| *a == p.row.algorithm) {
            Some(k) => k,
            None => {
                algorithms.push(&p.row.algorithm);
                algorithms.len() - 1
            }
        };
        let split = split_rank(&p.row.split).unwrap_or(u8::MAX);
        groups
            .entry((algorithm, split, p.row.iteration, p.row.mode.as_str()))
            .or_default()
            .push(p);
    }
    let all: Vec<&Pair> = pairs.iter().collect();
    let mut rows: Vec<Vec<String>> = groups
        .values()
        .map(|g| {
            let r = g[0].row;
            row_of(
                kind,
                &r.algorithm,
                &r.split,
                &r.iteration.to_string(),
                &r.mode,
                g,
            )
        })
        .collect();
    rows.push(row_of(kind, "all", "", "", "", &all));
    let header = header(kind);
    crate::results::write_csv_with(&out.join(SUMMARY_FILE), csv::WriterBuilder::new(), |w| {
        w.write_record(&header)?;
        rows.iter().try_for_each(|r| w.write_record(r))
    })?;
    picture(&out.join(PICTURE_FILE), kind, &pairs)
}

/// The table's columns.
pub fn header(kind: ActionKind) -> Vec<String> {
    let mut h: Vec<String> = [
        "algorithm",
        "split",
        "iteration",
        "mode",
        "frames",
        "person_minutes",
    ]
    .map(String::from)
    .to_vec();
    match kind {
        ActionKind::Steering => h.extend([
            "person_mean".into(),
            "expert_mean".into(),
            "mean_abs_difference".into(),
            format!("within_{STEERING_TOLERANCE}"),
        ]),
        ActionKind::Buttons(n) => {
            h.push("all_agree".into());
            h.extend((0..n).map(|k| format!("{}_agrees", button_name(k))));
        }
    }
    h
}

/// The platformer's buttons, in the order of their bits.
pub fn button_name(k: u8) -> &'static str {
    ["left", "right", "jump", "speed"]
        .get(usize::from(k))
        .copied()
        .unwrap_or("button")
}

fn row_of(
    kind: ActionKind,
    algorithm: &str,
    split: &str,
    iteration: &str,
    mode: &str,
    g: &[&Pair],
) -> Vec<String> {
    let n = g.len() as f64;
    let mut row = vec![
        algorithm.to_string(),
        split.to_string(),
        iteration.to_string(),
        mode.to_string(),
        g.len().to_string(),
        format!("{:.2}", g.iter().map(|x| x.spent).sum::<f64>() / 60.0),
    ];
    let share = |count: usize| format!("{:.4}", count as f64 / n);
    match kind {
        ActionKind::Steering => {
            let (p, m): (Vec<f32>, Vec<f32>) = g
                .iter()
                .map(|x| {
                    (
                        x.person.as_continuous().unwrap_or(0.0),
                        x.machine.as_continuous().unwrap_or(0.0),
                    )
                })
                .unzip();
            let mean = |v: &[f32]| v.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
            let abs: f64 = p
                .iter()
                .zip(&m)
                .map(|(a, b)| f64::from((a - b).abs()))
                .sum::<f64>()
                / n;
            let within = p
                .iter()
                .zip(&m)
                .filter(|(a, b)| (*a - *b).abs() <= STEERING_TOLERANCE)
                .count();
            row.extend([
                format!("{:.4}", mean(&p)),
                format!("{:.4}", mean(&m)),
                format!("{abs:.4}"),
                share(within),
            ]);
        }
        ActionKind::Buttons(buttons) => {
            row.push(share(g.iter().filter(|x| x.person == x.machine).count()));
            for k in 0..buttons {
                row.push(share(agreeing(g.iter().copied(), k)));
            }
        }
    }
    row
}

/// How many of `pairs` agree on button `k`.
fn agreeing<'a, 'b: 'a>(pairs: impl Iterator<Item = &'a Pair<'b>>, k: u8) -> usize {
    let bits = |a: Action| match a {
        Action::Buttons(b) => b,
        _ => 0,
    };
    pairs
        .filter(|p| (bits(p.person) ^ bits(p.machine)) >> k & 1 == 0)
        .count()
}

fn picture(path: &Path, kind: ActionKind, pairs: &[Pair]) -> Result<()> {
    register_font();
    let partial = partial_png(path);
    let drawn = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(&partial, (640, 640)).into_drawing_area();
        root.fill(&WHITE)?;
        match kind {
            ActionKind::Steering => {
                let mut chart = ChartBuilder::on(&root)
                    .caption(
                        "the person's steering against the expert's",
                        ("sans-serif", 22),
                    )
                    .margin(16)
                    .x_label_area_size(44)
                    .y_label_area_size(56)
                    .build_cartesian_2d(-1.05f32..1.05f32, -1.05f32..1.05f32)?;
                chart
                    .configure_mesh()
                    .x_desc("the machine expert's steering")
                    .y_desc("the person's steering")
                    .draw()?;
                chart.draw_series(LineSeries::new([(-1.0, -1.0), (1.0, 1.0)], BLACK.mix(0.4)))?;
                chart.draw_series(pairs.iter().map(|p| {
                    let colour = if p.row.mode == mode_name(true) {
                        RGBColor(31, 119, 180)
                    } else {
                        RGBColor(255, 127, 14)
                    };
                    Circle::new(
                        (
                            p.machine.as_continuous().unwrap_or(0.0),
                            p.person.as_continuous().unwrap_or(0.0),
                        ),
                        3,
                        colour.mix(0.5).filled(),
                    )
                }))?;
            }
            ActionKind::Buttons(n) => {
                let total = pairs.len() as f64;
                let shares: Vec<f64> = (0..n)
                    .map(|k| agreeing(pairs.iter(), k) as f64 / total)
                    .collect();
                let mut chart = ChartBuilder::on(&root)
                    .caption(
                        "how often each button agrees with the planner",
                        ("sans-serif", 22),
                    )
                    .margin(16)
                    .x_label_area_size(44)
                    .y_label_area_size(56)
                    .build_cartesian_2d((0..u32::from(n)).into_segmented(), 0.0..1.0)?;
                chart
                    .configure_mesh()
                    .x_label_formatter(&|x| match x {
                        SegmentValue::CenterOf(k) => button_name(*k as u8).to_string(),
                        _ => String::new(),
                    })
                    .y_desc("share of frames")
                    .draw()?;
                chart.draw_series(shares.iter().enumerate().map(|(k, &s)| {
                    let k = k as u32;
                    Rectangle::new(
                        [
                            (SegmentValue::Exact(k), 0.0),
                            (SegmentValue::Exact(k + 1), s),
                        ],
                        RGBColor(31, 119, 180).filled(),
                    )
                }))?;
            }
        }
        root.present()?;
        Ok(())
    };
    finish_png(drawn(), &partial, path)
}
