//! `report.html` in a real browser: headless Chromium (Debian's `chromium` package, which
//! `.ci/run` installs) opens the report of a short run, every image must load, and its
//! screenshot must show a page, not a blank.

use std::path::Path;
use std::process::Command;

mod common;
use common::{ok, out_dir, small_mario};

/// Runs headless Chromium on `page` with `args`; fails saying what to install when it is
/// missing.
fn chromium(page: &Path, args: &[&str]) -> std::process::Output {
    let url = format!("file://{}", page.display());
    Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
        ])
        .args(args)
        .arg(&url)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot start `chromium` ({e}): the report test needs a browser; on Debian \
                 `apt-get install chromium` (.ci/run does)"
            )
        })
}

#[test]
fn the_report_page_loads_every_image_in_a_browser() {
    let dir = out_dir("report-mario");
    let stdout = ok(&small_mario(&dir, &["--diagnostic-stages", "1"]));
    let report = dir.join("report.html");
    assert!(
        stdout.contains(&format!("report: {}", report.display())),
        "{stdout}"
    );
    let html = std::fs::read_to_string(&report).unwrap();
    for part in [
        "curves.png",
        "outcomes.png",
        "gifs/expert.gif",
        "gifs/sup.gif",
        "gifs/dagger.gif",
        "returned (95% CI)",
        "Where the time went",
        "algos = [",
    ] {
        assert!(html.contains(part), "report.html lacks {part}");
    }
    for gif in ["expert", "sup", "dagger"] {
        let bytes = std::fs::read(dir.join(format!("gifs/{gif}.gif"))).unwrap();
        assert_eq!(&bytes[..6], b"GIF89a", "{gif}.gif");
    }
    // The page after its load event: every image decoded.
    let dom = chromium(&report, &["--dump-dom"]);
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(
        dom.contains("data-images=\"loaded\""),
        "not every image loaded: {}",
        &dom[..dom.len().min(400)]
    );
    // And what it looks like: not one colour.
    let shot = dir.join("screenshot.png");
    let taken = chromium(
        &report,
        &[
            "--window-size=1200,1600",
            &format!("--screenshot={}", shot.display()),
        ],
    );
    assert!(
        shot.exists(),
        "no screenshot: {}",
        String::from_utf8_lossy(&taken.stderr)
    );
    let image = image::open(&shot).unwrap().to_rgb8();
    let first = *image.get_pixel(0, 0);
    let differing = image.pixels().filter(|p| **p != first).count();
    assert!(
        differing > image.len() / 3 / 20,
        "the screenshot is almost blank ({differing} pixels differ from the corner)"
    );
}

#[test]
fn every_step_draws_the_platformer_in_real_time() {
    let delays = |game: &str| {
        let dir = out_dir(&format!("frames-every-step-{game}"));
        let stdout = ok(&common::dagger_lab(&[
            "frames",
            "mario",
            "--game",
            game,
            "--every-step",
            "--decisions",
            "3",
            "--planner-budget",
            "300",
            "--out",
            dir.to_str().unwrap(),
        ]));
        // A picture at each of the 3 decisions, 5 of the steps inside each, and the last state.
        assert!(
            stdout.contains("wrote 19 frames and episode.gif"),
            "{stdout}"
        );
        let gif = std::fs::read(dir.join("episode.gif")).unwrap();
        // Each frame's delay (hundredths of a second) follows its graphic control extension.
        let delays: Vec<u16> = gif
            .windows(6)
            .filter(|w| w[..3] == [0x21, 0xf9, 0x04])
            .map(|w| u16::from_le_bytes([w[4], w[5]]))
            .collect();
        assert_eq!(delays.len(), 19);
        delays
    };
    // The framework's: 7 ticks of 30 ms a decision, 6 drawn: 210 ms in 6 frames.
    assert_eq!(
        delays("framework")[..6],
        [4, 3, 4, 3, 4, 3],
        "6 frames a 210 ms decision, kept in time"
    );
    let err = common::refused(&[
        "frames",
        "kart",
        "--every-step",
        "--out",
        out_dir("kart-every-step").to_str().unwrap(),
    ]);
    assert!(err.contains("draws only at its decisions"), "{err}");
}
