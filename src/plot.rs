//! Learning-curve plots like the paper's figures: the metric against training data (or
//! iteration), one colour per algorithm, with its 95% confidence band.

use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{anyhow, Result};
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::results::ResultRow;

/// What the horizontal axis shows.
#[derive(Clone, Copy, Debug)]
pub enum XAxis {
    Iteration,
    DataPoints,
    /// The labels the expert gave so far (the same as the data points for the paper's
    /// algorithms; fewer for the gated ones).
    ExpertLabels,
    /// Another whole number carried in the rows' `iteration` field, with its axis name
    /// (sweeps: the difficulty, or the track's place in the list).
    Other(&'static str),
}

const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

pub fn register_font() {
    static FONT: Once = Once::new();
    FONT.call_once(|| {
        // The font travels inside the binary: no system fonts are needed.
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans font is valid"));
    });
}

/// What a plot marks besides its curves.
#[derive(Default)]
pub struct Marks<'a> {
    /// Each algorithm's returned iteration, drawn as a ring on its curve.
    pub returned: &'a [(String, u32)],
    /// A reference level drawn across the plot (the expert's score) and its label.
    pub reference: Option<(&'a str, f64)>,
}

/// Axis labels with as many decimals as the span needs (no "2400.0", no "-0.0").
fn tick_label(value: f64, span: f64) -> String {
    let decimals = match span {
        // About ten ticks a span: whole numbers from a span of 5, tenths from 0.5, ...
        s if s >= 5.0 => 0,
        s if s >= 0.5 => 1,
        s if s >= 0.05 => 2,
        _ => 3,
    };
    let text = format!("{value:.decimals$}");
    // A value rounded to zero from below prints as "-0": the same tick as "0".
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// The corner where the legend hides the fewest of `points` (the curves, their bands and the
/// reference line), as fractions of the plot; ties keep the lower right.
fn legend_corner(points: &[(f64, f64)], entries: usize) -> SeriesLabelPosition {
    let (w, h) = (0.32, (0.045 * entries as f64 + 0.04).min(0.7));
    let corners = [
        (SeriesLabelPosition::LowerRight, (1.0 - w, 1.0), (0.0, h)),
        (
            SeriesLabelPosition::UpperRight,
            (1.0 - w, 1.0),
            (1.0 - h, 1.0),
        ),
        (SeriesLabelPosition::LowerLeft, (0.0, w), (0.0, h)),
        (SeriesLabelPosition::UpperLeft, (0.0, w), (1.0 - h, 1.0)),
    ];
    let hidden = |(xs, ys): ((f64, f64), (f64, f64))| {
        points
            .iter()
            .filter(|(x, y)| (xs.0..=xs.1).contains(x) && (ys.0..=ys.1).contains(y))
            .count()
    };
    corners
        .into_iter()
        .min_by_key(|(_, xs, ys)| hidden((*xs, *ys)))
        .map(|(corner, _, _)| corner)
        .expect("four corners")
}

/// The run folder's second learning-curve plot: the metric against the iteration.
pub const BY_ITERATION_FILE: &str = "curves-by-iteration.png";

/// A run's two learning-curve plots in `dir`: `curves.png`, the metric against the labels the
/// expert gave (the paper's training data, for its algorithms), and [`BY_ITERATION_FILE`].
pub fn run_curves(
    dir: &Path,
    rows: &[ResultRow],
    title: &str,
    y_label: &str,
    marks: &Marks,
) -> Result<()> {
    learning_curves(
        &dir.join("curves.png"),
        rows,
        XAxis::ExpertLabels,
        title,
        y_label,
        marks,
    )?;
    learning_curves(
        &dir.join(BY_ITERATION_FILE),
        rows,
        XAxis::Iteration,
        title,
        y_label,
        marks,
    )
}

/// Draws `rows` (one series per algorithm, in order of first appearance) to a PNG at `path`,
/// with `marks`.
pub fn learning_curves(
    path: &Path,
    rows: &[ResultRow],
    x_axis: XAxis,
    title: &str,
    y_label: &str,
    marks: &Marks,
) -> Result<()> {
    register_font();
    let mut algos: Vec<&str> = Vec::new();
    for r in rows {
        if !algos.contains(&r.algo.as_str()) {
            algos.push(&r.algo);
        }
    }
    let x_of = |r: &ResultRow| match x_axis {
        XAxis::Iteration | XAxis::Other(_) => f64::from(r.iteration),
        XAxis::DataPoints => r.data_points as f64,
        XAxis::ExpertLabels => r.expert_labels as f64,
    };
    let finite = |v: f64| v.is_finite();
    let xs: Vec<f64> = rows.iter().map(x_of).collect();
    let ys: Vec<f64> = rows
        .iter()
        .flat_map(|r| [r.ci_low, r.ci_high, r.mean])
        .chain(marks.reference.map(|(_, y)| y))
        .filter(|v| finite(*v))
        .collect();
    if xs.is_empty() || ys.is_empty() {
        return Err(anyhow!("{}: nothing to plot", path.display()));
    }
    let (x0, x1) = (
        xs.iter().cloned().fold(f64::INFINITY, f64::min),
        xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    );
    let (y0, y1) = (
        ys.iter().cloned().fold(f64::INFINITY, f64::min),
        ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    );
    // A flat line gets a band around it rather than a span of nothing.
    let pad = if y1 - y0 > 1e-9 {
        (y1 - y0) * 0.05
    } else {
        (y0.abs() * 0.1).max(0.5)
    };
    let y_span = y1 - y0 + 2.0 * pad;
    let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };

    // What the legend should not hide, as fractions of the plot: means, band edges and the
    // reference line, sampled along x.
    let (ys0, ys1) = (y0 - pad, y1 + pad);
    let fraction = |x: f64, y: f64| ((x - x0) / (x1 - x0), (y - ys0) / (ys1 - ys0));
    let mut covered: Vec<(f64, f64)> = rows
        .iter()
        .flat_map(|r| [r.mean, r.ci_low, r.ci_high].map(|y| fraction(x_of(r), y)))
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    if let Some((_, level)) = marks.reference {
        covered.extend((0..=50).map(|k| fraction(x0 + (x1 - x0) * f64::from(k) / 50.0, level)));
    }
    let partial = partial_png(path);
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(&partial, (960, 640)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", caption_size(title)))
            .margin(16)
            .margin_right(40)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))?;
        let whole_x = !matches!(x_axis, XAxis::DataPoints | XAxis::ExpertLabels);
        let x_desc = match x_axis {
            XAxis::Iteration => "iteration",
            XAxis::DataPoints => "training data (samples)",
            XAxis::ExpertLabels => "expert labels",
            XAxis::Other(name) => name,
        };
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_label)
            .x_labels(if whole_x {
                (x1 - x0).round() as usize + 1
            } else {
                10
            })
            // Iterations, difficulties and tracks are whole numbers: no "1, 1, 1, 2" ticks.
            .x_label_formatter(&|x| {
                if !whole_x {
                    tick_label(*x, x1 - x0)
                } else if (x - x.round()).abs() < 1e-6 {
                    format!("{x:.0}")
                } else {
                    String::new()
                }
            })
            .y_label_formatter(&|y| tick_label(*y, y_span))
            .label_style(("sans-serif", 15))
            .draw()?;
        for (k, algo) in algos.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let series: Vec<&ResultRow> = rows.iter().filter(|r| r.algo == *algo).collect();
            let mut band: Vec<(f64, f64)> = series.iter().map(|r| (x_of(r), r.ci_high)).collect();
            band.extend(series.iter().rev().map(|r| (x_of(r), r.ci_low)));
            if band.iter().all(|(_, y)| finite(*y)) {
                chart.draw_series(std::iter::once(Polygon::new(
                    band,
                    colour.mix(0.18).filled(),
                )))?;
            }
            chart
                .draw_series(LineSeries::new(
                    series.iter().map(|r| (x_of(r), r.mean)),
                    colour.stroke_width(2),
                ))?
                .label(*algo)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
                });
        }
        if let Some((label, level)) = marks.reference {
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0, level), (x1, level)],
                    8,
                    6,
                    BLACK.stroke_width(2),
                ))?
                .label(label)
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2))
                });
        }
        for (k, algo) in algos.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let at = marks
                .returned
                .iter()
                .filter(|(a, _)| a == algo)
                .filter_map(|(_, it)| rows.iter().find(|r| r.algo == *algo && r.iteration == *it));
            chart.draw_series(
                at.map(|r| Circle::new((x_of(r), r.mean), 7, colour.stroke_width(3))),
            )?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .position(legend_corner(
                &covered,
                algos.len() + usize::from(marks.reference.is_some()),
            ))
            .draw()?;
        root.present()?;
        Ok(())
    };
    finish_png(draw(), &partial, path)
}

/// Where a plot is drawn before it is renamed into place (plotters picks the encoder by the
/// extension, so the partial file keeps `.png`).
pub fn partial_png(path: &Path) -> PathBuf {
    path.with_extension("partial.png")
}

/// Renames a drawn plot into place, or removes the partial file and says why not.
pub fn finish_png(
    drawn: Result<(), Box<dyn std::error::Error>>,
    partial: &Path,
    path: &Path,
) -> Result<()> {
    let done = drawn.and_then(|()| Ok(std::fs::rename(partial, path)?));
    if let Err(e) = done {
        let _ = std::fs::remove_file(partial);
        return Err(anyhow!("cannot draw {}: {e}", path.display()));
    }
    Ok(())
}

/// The caption's font size: 24 px, smaller for a title that would not fit the 960 px figure
/// (about 0.5 em a character).
fn caption_size(title: &str) -> f64 {
    (1800.0 / title.chars().count().max(1) as f64).clamp(12.0, 24.0)
}
