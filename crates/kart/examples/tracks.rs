//! A table of the shipped tracks: length, tightest turn, and falls over 3 laps for the expert,
//! a driver whose steering comes one decision late, and one that never steers.
//! `cargo run -p kart --example tracks`
use kart::{drive, Dynamics, PurePursuit, Track};

fn main() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tracks");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .expect("tracks/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "txt"))
        .collect();
    paths.sort();
    let (dynamics, expert) = (Dynamics::default(), PurePursuit::default());
    println!(
        "{:>8} {:>9} {:>11} {:>13} {:>11} {:>12}",
        "track", "length m", "min radius", "expert falls", "late falls", "no steering"
    );
    for path in paths {
        let track = Track::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let expert_run = drive(&track, &dynamics, 3, |k| expert.steer(&track, &dynamics, k));
        let mut late = 0.0;
        let late_run = drive(&track, &dynamics, 3, |k| {
            std::mem::replace(&mut late, expert.steer(&track, &dynamics, k))
        });
        let straight = drive(&track, &dynamics, 3, |_| 0.0);
        println!(
            "{:>8} {:>9.0} {:>11.1} {:>13} {:>11} {:>12}",
            track.name,
            track.length(),
            track.min_radius(),
            expert_run.falls,
            late_run.falls,
            straight.falls
        );
    }
}
