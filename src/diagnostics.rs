//! Why policies fail: how each test episode ended (`outcomes.csv`, drawn as stacked bars in
//! `outcomes.png`), how often each iteration's policy disagrees with the expert on its own
//! states and on the expert's (`disagreement.csv`), and where a run's time went.

use std::path::Path;

use anyhow::{anyhow, Result};
use imitation::TimeSpent;
use plotters::prelude::*;

use crate::results::OutcomeRow;

/// One phase of a [`TimeSpent`], as every table and file of the lab names it.
pub struct Phase {
    /// Its key in `timings.json`.
    pub key: &'static str,
    /// Its column in `--verbose`'s table of the algorithms.
    pub column: &'static str,
    /// Its row in `timings.csv` and the table a run prints at its end.
    pub row: &'static str,
    /// The time.
    pub time: std::time::Duration,
}

/// The phases of `t`, in the order every table and file gives them: wall-clock time of the
/// roll-outs, fits, evaluation and disagreement roll-outs, then the thread time of the
/// expert's labels and of the features.
pub fn phases(t: &TimeSpent) -> [Phase; 6] {
    let phase = |key, column, row, time| Phase {
        key,
        column,
        row,
        time,
    };
    [
        phase(
            "rollouts_and_labels_s",
            "roll-outs+labels",
            "training roll-outs and labels (wall)",
            t.roll_in,
        ),
        phase("fits_s", "fits", "fits (wall)", t.fit),
        phase(
            "evaluation_s",
            "evaluation",
            "evaluation (wall)",
            t.evaluation,
        ),
        phase(
            "disagreement_s",
            "disagreement",
            "disagreement roll-outs (wall)",
            t.diagnostics,
        ),
        phase(
            "expert_labels_thread_s",
            "expert thread s",
            "expert labels (thread s, every phase)",
            t.expert_threads,
        ),
        phase(
            "features_thread_s",
            "features thread s",
            "features (thread s, every phase)",
            t.features_threads,
        ),
    ]
}

/// Seconds as the tables show them.
pub fn seconds(d: std::time::Duration) -> String {
    format!("{:.1}", d.as_secs_f64())
}

/// The table a run prints at its end: wall-clock seconds per phase, the algorithms' wall time
/// in all after the wall-clock phases, and the thread seconds spent in the expert and the
/// features.
pub fn time_table(time: &TimeSpent, total: std::time::Duration) -> Vec<Vec<String>> {
    let mut rows: Vec<Vec<String>> = phases(time)
        .iter()
        .map(|p| vec![p.row.to_string(), seconds(p.time)])
        .collect();
    rows.insert(4, vec!["all algorithms (wall)".into(), seconds(total)]);
    rows
}

/// Colours in the order outcomes are stacked: win green, time-outs yellow and red, the rest.
const OUTCOME_COLOURS: [RGBColor; 10] = [
    RGBColor(44, 160, 44),
    RGBColor(188, 189, 34),
    RGBColor(214, 39, 40),
    RGBColor(60, 60, 60),
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(227, 119, 194),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];

/// Draws `rows` as one panel per algorithm: a bar per iteration, stacked by outcome share.
pub fn outcome_bars(path: &Path, rows: &[OutcomeRow], title: &str) -> Result<()> {
    crate::plot::register_font();
    let mut algos: Vec<&str> = Vec::new();
    let mut outcomes: Vec<&str> = Vec::new();
    for r in rows {
        if !algos.contains(&r.algo.as_str()) {
            algos.push(&r.algo);
        }
        if !outcomes.contains(&r.outcome.as_str()) {
            outcomes.push(&r.outcome);
        }
    }
    if algos.is_empty() {
        return Err(anyhow!("{}: no outcomes to draw", path.display()));
    }
    // Wins at the bottom, then running out of time, then the rest by how common they are.
    let rank = |o: &str| ["win", "timeout", "stuck"].iter().position(|&f| f == o);
    let total = |o: &str| -> usize {
        rows.iter()
            .filter(|r| r.outcome == o)
            .map(|r| r.episodes)
            .sum()
    };
    outcomes.sort_by_key(|o| (rank(o).unwrap_or(3), std::cmp::Reverse(total(o))));
    let iterations = rows.iter().map(|r| r.iteration).max().unwrap_or(1);
    let columns = algos.len().min(4);
    let panel_rows = algos.len().div_ceil(columns);
    let partial = crate::plot::partial_png(path);
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let (w, h) = (300 * columns as u32 + 40, 260 * panel_rows as u32 + 110);
        let root = BitMapBackend::new(&partial, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let (top, rest) = root.split_vertically(40);
        top.titled(title, ("sans-serif", 22))?;
        let (body, legend) = rest.split_vertically(h - 40 - 60);
        let panels = body.split_evenly((panel_rows, columns));
        for (algo, panel) in algos.iter().zip(panels.iter()) {
            let mut chart = ChartBuilder::on(panel)
                .caption(*algo, ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(28)
                .y_label_area_size(40)
                .build_cartesian_2d(0.5f64..(f64::from(iterations) + 0.5), 0f64..1f64)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("iteration")
                .x_labels(iterations.min(10) as usize)
                .x_label_formatter(&|x| format!("{x:.0}"))
                .y_label_formatter(&|y| format!("{:.0}%", y * 100.0))
                .label_style(("sans-serif", 12))
                .draw()?;
            for iteration in 1..=iterations {
                let of_bar: Vec<&OutcomeRow> = rows
                    .iter()
                    .filter(|r| r.algo == *algo && r.iteration == iteration)
                    .collect();
                let total: usize = of_bar.iter().map(|r| r.episodes).sum();
                if total == 0 {
                    continue;
                }
                let x = f64::from(iteration);
                let mut bottom = 0.0;
                for (k, outcome) in outcomes.iter().enumerate() {
                    let n: usize = of_bar
                        .iter()
                        .filter(|r| r.outcome == *outcome)
                        .map(|r| r.episodes)
                        .sum();
                    let share = n as f64 / total as f64;
                    if share > 0.0 {
                        let colour = OUTCOME_COLOURS[k % OUTCOME_COLOURS.len()];
                        chart.draw_series(std::iter::once(Rectangle::new(
                            [(x - 0.4, bottom), (x + 0.4, bottom + share)],
                            colour.filled(),
                        )))?;
                    }
                    bottom += share;
                }
            }
        }
        let slots = legend.split_evenly((1, outcomes.len()));
        for (k, (outcome, slot)) in outcomes.iter().zip(slots.iter()).enumerate() {
            let colour = OUTCOME_COLOURS[k % OUTCOME_COLOURS.len()];
            slot.draw(&Rectangle::new([(10, 20), (28, 38)], colour.filled()))?;
            slot.draw(&Text::new(
                outcome.to_string(),
                (34, 22),
                ("sans-serif", 15).into_font(),
            ))?;
        }
        root.present()?;
        Ok(())
    };
    crate::plot::finish_png(draw(), &partial, path)
}
