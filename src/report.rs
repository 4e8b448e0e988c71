//! `report.html`: one self-contained page per run that puts the settings, the learning
//! curves, the results table with its intervals, the outcome breakdown, the time taken and the
//! behaviour of every returned policy (an animated GIF of it on the first test episode, beside
//! the expert's) in one place. Images sit beside it in the folder (`curves.png`,
//! `outcomes.png`, `gifs/`); no network, and a few lines of plain script that only say whether
//! every image loaded (`<body data-images="loaded">`), for the browser test.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use imitation::{Env, Split};
use rayon::prelude::*;

use crate::pictures::{play, GifWriter, Player};
use crate::results::{summary_table, Finished};
use crate::run_folder::{file_stem, policy_path, GIF_FOLDER, REPORT_FILE};
use crate::tasks::{Drawing, Plan, Task};

/// Decisions each animation shows at most: 60 s of play.
const REPORT_DECISIONS: u32 = 300;

/// Text made safe inside HTML.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// An HTML table.
pub fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut html = String::from("<table>\n<tr>");
    for h in header {
        let _ = write!(html, "<th>{}</th>", escape(h));
    }
    html.push_str("</tr>\n");
    for row in rows {
        html.push_str("<tr>");
        for cell in row {
            let _ = write!(html, "<td>{}</td>", escape(cell));
        }
        html.push_str("</tr>\n");
    }
    html.push_str("</table>\n");
    html
}

/// A figure: an image beside the page and its caption.
pub fn figure(src: &str, caption: &str) -> String {
    format!(
        "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
        escape(src),
        escape(caption),
        escape(caption)
    )
}

/// A whole page around `body`.
pub fn page(title: &str, body: &str) -> String {
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ font-family: sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }}
table {{ border-collapse: collapse; margin: 1em 0; }}
th, td {{ border: 1px solid #bbb; padding: 0.3em 0.7em; text-align: right; }}
th {{ background: #eee; }}
td:first-child, th:first-child {{ text-align: left; }}
figure {{ display: inline-block; margin: 0.5em; vertical-align: top; }}
figure img {{ max-width: 100%; border: 1px solid #ccc; }}
pre {{ background: #f6f6f6; padding: 1em; overflow-x: auto; }}
</style>
</head>
<body data-images="waiting">
<h1>{title}</h1>
{body}
<script>
// Says whether every image loaded, for the browser test; the page needs no script to be read.
window.addEventListener("load", function () {{
  var images = Array.prototype.slice.call(document.images);
  var broken = images.filter(function (i) {{ return !i.complete || i.naturalWidth === 0; }});
  document.body.dataset.images = broken.length === 0 ? "loaded" : "broken " + broken.length;
}});
</script>
</body>
</html>
"#,
        title = escape(title)
    )
}

/// Writes `DIR/report.html` for a finished run of `plan` in `out`, with an animation of every
/// algorithm's returned policy on the first test episode, and of the expert.
pub fn write_report<T: Task>(
    plan: &Plan<T>,
    out: &Path,
    config_toml: &str,
    finished: &[Finished],
    time: &[Vec<String>],
) -> Result<PathBuf> {
    // A task that draws nothing has no animations (and no gifs/ folder).
    let animations = match T::drawing() {
        Some(drawing) => animations(&drawing, plan, out, finished)?,
        None => String::new(),
    };
    write_page(
        out,
        &ReportPage {
            title: &T::title(plan.config()),
            headline: &plan.headline(),
            config_toml,
            finished,
            seconds_per_label: T::protocol(plan.config()).seconds_per_label,
            animations: &animations,
            decisions: REPORT_DECISIONS,
            time,
        },
    )
}

/// What a run's `report.html` shows, for any caller: the command line's tasks, and a library
/// caller's run (the Python package's Gymnasium runs) that has no `Task`.
#[derive(Clone, Copy)]
pub struct ReportPage<'a> {
    /// The page's title.
    pub title: &'a str,
    /// The sentence under it: what the score is, over which test episodes.
    pub headline: &'a str,
    /// The run's settings, shown as they are.
    pub config_toml: &'a str,
    /// The finished algorithms.
    pub finished: &'a [Finished],
    /// A person's seconds a label, for the results table's person-time column.
    pub seconds_per_label: Option<f64>,
    /// The behaviour section's figures (empty: no such section).
    pub animations: &'a str,
    /// The most frames (decisions) an animation shows.
    pub decisions: u32,
    /// Where the time went, as rows of phase and seconds (empty: no such section).
    pub time: &'a [Vec<String>],
}

/// Writes `out/report.html` from `page`, beside the images the run wrote (`curves.png`, the
/// by-iteration curves and `outcomes.png` where they exist).
pub fn write_page(out: &Path, page: &ReportPage<'_>) -> Result<PathBuf> {
    let ReportPage {
        title,
        headline,
        config_toml,
        finished,
        seconds_per_label,
        animations,
        decisions,
        time,
    } = *page;
    let mut body = String::new();
    let _ = writeln!(body, "<p>{}</p>", escape(headline));
    body += "<h2>Learning curves</h2>\n";
    body += &figure(
        "curves.png",
        "the metric against the labels the expert gave (the paper's training data), 95% intervals",
    );
    if out.join(crate::plot::BY_ITERATION_FILE).exists() {
        body += &figure(
            crate::plot::BY_ITERATION_FILE,
            "the metric against the iteration, 95% intervals",
        );
    }
    body += "<h2>Results</h2>\n";
    let (header, rows) = summary_table(finished, seconds_per_label);
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    body += &table(&header, &rows);
    if out.join("outcomes.png").exists() {
        body += "<h2>How the test episodes ended</h2>\n";
        body += &figure(
            "outcomes.png",
            "outcomes of the test episodes, by iteration",
        );
    }
    body += &person_section(out)?;
    if !animations.is_empty() {
        body += &behaviour_section(decisions, animations);
    }
    if !time.is_empty() {
        body += "<h2>Where the time went</h2>\n";
        body += &table(&["phase", "seconds"], time);
    }
    body += "<h2>Settings</h2>\n";
    let _ = writeln!(body, "<pre>{}</pre>", escape(config_toml));
    let path = out.join(REPORT_FILE);
    imitation::files::write_atomically(&path, self::page(title, &body).as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

/// The behaviour section around `animations` (figures): the first test episode, at most
/// `decisions` frames of it.
pub fn behaviour_section(decisions: u32, animations: &str) -> String {
    format!(
        "<h2>Behaviour</h2>\n<p>The first test episode, played by each returned policy and by \
         the expert (at most {decisions} decisions, a frame a decision).</p>\n{animations}"
    )
}

/// The report's animations: the first test episode played by the expert and by each returned
/// policy, one GIF each in `out/gifs/`, as figures.
fn animations<T: Task>(
    drawing: &Drawing<T>,
    plan: &Plan<T>,
    out: &Path,
    finished: &[Finished],
) -> Result<String> {
    let parts = plan.parts();
    let seed = plan.train().seed;
    let gifs = out.join(GIF_FOLDER);
    std::fs::create_dir_all(&gifs).with_context(|| format!("cannot create {}", gifs.display()))?;
    let episode = imitation::EpisodeSpec::new(seed, Split::Test, 0, 0);
    let mut players: Vec<(String, Option<PathBuf>)> = vec![("expert".into(), None)];
    players.extend(
        finished
            .iter()
            .map(|f| (f.algo.clone(), Some(policy_path(out, &f.algo)))),
    );
    // One animation a player, in parallel (the quantiser is the cost); each is deterministic.
    let figures: Vec<String> = players
        .par_iter()
        .map(|(name, policy)| -> Result<String> {
            let mut player = Player::new(&parts.env, policy.as_deref(), &parts.expert, seed)?;
            let mut gif = GifWriter::at_rate(crate::tasks::decision_rate::<T>(&parts.env)?)?;
            let start = parts.env.reset(&episode);
            let end = play::<T>(
                drawing,
                &parts.env,
                &mut player,
                start,
                REPORT_DECISIONS,
                false,
                &mut |frame| gif.push(&frame),
            )?;
            let file = format!("{GIF_FOLDER}/{}.gif", file_stem(name));
            gif.finish(&out.join(&file))?;
            let report = (drawing.report)(&parts.env, &end);
            let who = if policy.is_none() {
                T::EXPERT_NAME
            } else {
                name.as_str()
            };
            Ok(figure(&file, &format!("{who}{}", report.ending)))
        })
        .collect::<Result<_>>()?;
    Ok(figures.concat())
}

/// The person against the machine expert, for a run with `--expert person`
/// ([`crate::person::summary`]); empty for any other run.
fn person_section(out: &Path) -> Result<String> {
    use crate::person::summary::{PICTURE_FILE, SUMMARY_FILE};
    let path = out.join(SUMMARY_FILE);
    if !path.exists() {
        return Ok(String::new());
    }
    let mut reader =
        csv::Reader::from_path(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let header: Vec<String> = reader
        .headers()
        .with_context(|| format!("cannot read {}", path.display()))?
        .iter()
        .map(String::from)
        .collect();
    let rows: Vec<Vec<String>> = reader
        .records()
        .map(|r| r.map(|r| r.iter().map(String::from).collect()))
        .collect::<csv::Result<_>>()
        .with_context(|| format!("cannot read {}", path.display()))?;
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut section = String::from(
        "<h2>The person beside the machine expert</h2>\n<p>Every frame the person answered \
         (driving, or labelling the learner's frames), against what the machine expert \
         answers on the same frame: the labels are in <code>person/labels-*.csv</code>.</p>\n",
    );
    section += &table(&header, &rows);
    if out.join(PICTURE_FILE).exists() {
        section += &figure(
            PICTURE_FILE,
            "the person's answers against the machine expert's (the kart: blue, frames \
             driven; orange, the learner's frames labelled)",
        );
    }
    Ok(section)
}
