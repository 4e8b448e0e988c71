//! Tracks and their format, the dynamics (falls, respawns, laps), the expert, LAB colour.

use std::path::{Path, PathBuf};

use kart::{drive, srgb8_to_lab, ControlPoint, Dynamics, HumanLike, Kart, PurePursuit, Track};

fn shipped() -> Vec<(PathBuf, Track)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tracks");
    let mut tracks: Vec<(PathBuf, Track)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "txt"))
        .map(|p| {
            let t = Track::load(&p).unwrap_or_else(|e| panic!("{e}"));
            (p, t)
        })
        .collect();
    tracks.sort_by(|a, b| a.0.cmp(&b.0));
    tracks
}

#[test]
fn at_least_three_tracks_ship_and_the_star_is_the_long_twisting_one() {
    let tracks = shipped();
    assert!(
        tracks.len() >= 3,
        "{:?}",
        tracks.iter().map(|t| &t.0).collect::<Vec<_>>()
    );
    let star = &tracks
        .iter()
        .find(|t| t.1.name == "star")
        .expect("star.txt")
        .1;
    assert!(
        tracks.iter().all(|t| t.1.length() <= star.length()),
        "the star is the longest"
    );
    assert!(star.length() > 1_000.0, "star: {} m", star.length());
    let widths: Vec<f64> = star.samples().iter().map(|s| s.width).collect();
    assert!(
        widths.iter().cloned().fold(f64::INFINITY, f64::min) <= 8.0,
        "narrow parts"
    );
    let heights: Vec<f64> = star.samples().iter().map(|s| s.z).collect();
    assert!(
        heights.iter().cloned().fold(f64::NEG_INFINITY, f64::max) > 5.0,
        "elevation"
    );
    assert!(
        star.min_radius() < 40.0,
        "sharp turns: tightest radius {}",
        star.min_radius()
    );
}

#[test]
fn the_centre_line_is_sampled_evenly_and_closes() {
    for (path, track) in shipped() {
        let s = track.samples();
        let spacing = track.length() / s.len() as f64;
        assert!(
            (spacing - 0.5).abs() < 0.01,
            "{}: spacing {spacing}",
            path.display()
        );
        for k in 0..s.len() {
            let next = &s[(k + 1) % s.len()];
            let gap = (next.x - s[k].x).hypot(next.y - s[k].y);
            assert!(
                gap < 0.6,
                "{}: samples {k} and {} are {gap} m apart",
                path.display(),
                k + 1
            );
        }
        assert!(
            track.min_radius() > Dynamics::default().speed / Dynamics::default().max_turn_rate,
            "{}: a turn tighter than the kart can take",
            path.display()
        );
    }
}

#[test]
fn the_expert_never_falls_on_any_shipped_track() {
    let dynamics = Dynamics::default();
    let expert = PurePursuit::default();
    for (path, track) in shipped() {
        let kart = drive(&track, &dynamics, 3, |k| expert.steer(&track, &dynamics, k));
        assert_eq!(kart.laps(&track), 3, "{}: laps", path.display());
        assert_eq!(kart.falls, 0, "{}: the expert fell", path.display());
    }
}

#[test]
fn a_poor_driver_falls_often_on_the_star() {
    let dynamics = Dynamics::default();
    let star = shipped()
        .into_iter()
        .find(|t| t.1.name == "star")
        .unwrap()
        .1;
    // Steering that always comes a decision late: the pure pursuit answer for where the kart was.
    let expert = PurePursuit::default();
    let mut late = 0.0;
    let kart = drive(&star, &dynamics, 1, |k| {
        let now = expert.steer(&star, &dynamics, k);
        std::mem::replace(&mut late, now)
    });
    let straight = drive(&star, &dynamics, 1, |_| 0.0);
    assert!(
        straight.falls >= 5,
        "never steering: {} falls",
        straight.falls
    );
    assert!(
        kart.falls >= 1 || straight.falls >= 10,
        "a late driver: {} falls",
        kart.falls
    );
}

fn square(width: f64) -> Track {
    let p = |x: f64, y: f64| ControlPoint {
        x,
        y,
        width,
        elevation: 0.0,
        bank: 0.0,
    };
    Track::new(
        "square",
        vec![p(0.0, 0.0), p(200.0, 0.0), p(200.0, 200.0), p(0.0, 200.0)],
        Default::default(),
    )
    .unwrap()
}

#[test]
fn leaving_the_road_is_a_fall_and_the_kart_is_put_back_on_the_centre_line() {
    let track = square(10.0);
    let dynamics = Dynamics::default();
    let mut kart = Kart::at_start(&track);
    // Full left: the kart leaves the road within a few seconds.
    kart.steering = 1.0;
    let fell = (0..300).any(|_| kart.step(&track, &dynamics));
    assert!(fell, "full lock leaves a 10 m road");
    assert_eq!(kart.falls, 1);
    let s = track.samples()[kart.sample];
    assert_eq!(
        (kart.x, kart.y, kart.heading, kart.turn_rate),
        (s.x, s.y, s.heading, 0.0),
        "on the centre line, facing along it"
    );
    assert!(kart.offset(&track).abs() < 1e-9);
}

#[test]
fn laps_are_counted_from_progress_along_the_line() {
    let track = square(14.0);
    let dynamics = Dynamics::default();
    let expert = PurePursuit::default();
    let one = drive(&track, &dynamics, 1, |k| expert.steer(&track, &dynamics, k));
    assert_eq!(one.laps(&track), 1);
    let seconds = one.steps as f64 / kart::sim::PHYSICS_HZ;
    let expected = track.length() / dynamics.speed;
    assert!(
        (seconds - expected).abs() < 0.05 * expected,
        "a lap took {seconds} s, {expected} s at full speed"
    );
    let two = drive(&track, &dynamics, 2, |k| expert.steer(&track, &dynamics, k));
    assert_eq!(two.laps(&track), 2);
    // Driving backwards never counts laps.
    let mut back = Kart::at_start(&track);
    back.heading += std::f64::consts::PI;
    for _ in 0..200 {
        back.decide(&track, &dynamics, 0.0);
    }
    assert_eq!(back.laps(&track), 0);
}

#[test]
fn lab_conversion_matches_known_values() {
    let close = |a: [f32; 3], b: [f32; 3]| a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 0.05);
    // Reference values of the CIE 1976 L*a*b* space, D65, for the sRGB primaries.
    for (rgb, lab) in [
        ([255, 255, 255], [100.0, 0.0, 0.0]),
        ([0, 0, 0], [0.0, 0.0, 0.0]),
        ([255, 0, 0], [53.24, 80.09, 67.20]),
        ([0, 255, 0], [87.73, -86.18, 83.18]),
        ([0, 0, 255], [32.30, 79.19, -107.86]),
        ([128, 128, 128], [53.59, 0.0, 0.0]),
    ] {
        let got = srgb8_to_lab(rgb);
        assert!(close(got, lab), "{rgb:?}: {got:?}, expected {lab:?}");
    }
}

#[test]
fn the_8_bit_conversion_is_the_formula_on_c_over_255_bit_for_bit() {
    // Every level of each channel, against a spread of the other two (its gamma curve is a
    // table of the formula's 256 values).
    let same_bits = |rgb: [u8; 3]| {
        let formula = kart::srgb_to_lab(rgb.map(|c| f32::from(c) / 255.0));
        assert_eq!(
            srgb8_to_lab(rgb).map(f32::to_bits),
            formula.map(f32::to_bits),
            "{rgb:?}"
        );
    };
    for level in 0..=255u8 {
        for other in (0..=255u8).step_by(15) {
            same_bits([level, other, 255 - other]);
            same_bits([other, level, other / 2]);
            same_bits([255 - other, other / 3, level]);
        }
    }
}

const GOOD: &str =
    "dagger-lab track 1\nname = t\nwidth = 9\n---\n0 0\n100 0\n100 100 8 2 5\n0 100\n";

fn error(text: &str) -> String {
    Track::parse(text, "bad.txt").unwrap_err().to_string()
}

#[test]
fn track_errors_name_the_line_and_field() {
    let t = Track::parse(GOOD, "good.txt").unwrap();
    assert_eq!(
        (
            t.name.as_str(),
            t.points.len(),
            t.points[0].width,
            t.points[2].bank
        ),
        ("t", 4, 9.0, 5.0)
    );
    assert!(error("track\n").starts_with("bad.txt, line 1: the first line must be"));
    assert_eq!(
        error(&GOOD.replace("width = 9", "width = -3")),
        "bad.txt, line 3: field `width` must be a number in (0, 100], found `-3`"
    );
    assert!(
        error(&GOOD.replace("width = 9", "colour = 1")).contains("line 3: unknown field `colour`")
    );
    assert!(error(&GOOD.replace("name = t", "road = 1 2"))
        .contains("line 2: field `road` must be three integers"));
    assert!(error(&GOOD.replace("100 0\n", "100 zero\n"))
        .contains("line 6: field `y` must be a number"));
    assert!(error(&GOOD.replace("100 0\n", "100\n"))
        .contains("line 6: a control point is `x y [width] [elevation] [bank]`, found 1 fields"));
    assert!(error(&GOOD.replace("8 2 5", "8 2 75"))
        .contains("line 7: field `bank` must be a number in (-60, 60) degrees"));
    assert!(error(&GOOD.replace("0 100\n", "")).contains("at least 4 control points"));
    assert!(error(&GOOD.replace("---\n", "")).contains("expected `key = value` or `---`"));
    assert!(error("dagger-lab track 1\nname = t\n").contains("missing the `---` line"));
    let missing = Track::load(Path::new("/nonexistent/t.txt"))
        .unwrap_err()
        .to_string();
    assert!(
        missing.contains("/nonexistent/t.txt") && missing.contains("cannot read"),
        "{missing}"
    );
}

#[test]
fn a_human_like_driver_is_noisy_late_and_reproducible() {
    let dynamics = Dynamics::default();
    let oval = shipped()
        .into_iter()
        .find(|t| t.1.name == "oval")
        .unwrap()
        .1;
    let run = |noise: f64, delay: usize, seed: u64| {
        let human = HumanLike {
            expert: PurePursuit::default(),
            noise,
            delay,
        };
        human.drive(&oval, &dynamics, 1, seed)
    };
    // Without noise or delay it is the expert.
    let expert = PurePursuit::default();
    assert_eq!(
        run(0.0, 0, 1),
        drive(&oval, &dynamics, 1, |k| expert.steer(&oval, &dynamics, k))
    );
    assert_eq!(
        run(0.2, 0, 7),
        run(0.2, 0, 7),
        "the same seed, the same lap"
    );
    assert_ne!(run(0.2, 0, 7), run(0.2, 0, 8));
    // A little noise keeps it on the easy track; a full decision of reaction time does not.
    assert_eq!(run(0.1, 0, 3).falls, 0);
    assert!(run(0.0, 1, 3).falls > 0);
}
