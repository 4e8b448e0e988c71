//! Helpers for the end-to-end tests: run the binary, fresh output folders, checked outcomes,
//! a folder read whole and written back.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn dagger_lab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dagger-lab"))
        .args(args)
        .output()
        .expect("the binary runs")
}

pub fn out_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

pub fn ok(output: &Output) -> String {
    assert!(
        output.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

pub fn refused(args: &[&str]) -> String {
    let output = dagger_lab(args);
    assert!(!output.status.success(), "{args:?} should fail");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

/// A quick Mario run's settings: 2 algorithms, 2 iterations of 60 decisions, 2 test and 2
/// validation stages, a cheap planner.
pub const SMALL_MARIO: [&str; 12] = [
    "--algos",
    "sup,dagger",
    "--iterations",
    "2",
    "--points",
    "60",
    "--eval-stages",
    "2",
    "--validation-stages",
    "2",
    "--planner-budget",
    "300",
];

/// A quick kart run's settings: 2 algorithms, 2 iterations, the oval, 2 test laps and 1
/// validation lap.
pub const SMALL_KART: [&str; 10] = [
    "--algos",
    "sup,dagger",
    "--iterations",
    "2",
    "--track",
    "oval",
    "--eval-laps",
    "2",
    "--validation-laps",
    "1",
];

/// The arguments of `dagger-lab mario` with [`SMALL_MARIO`], then `extra` (whose flags replace
/// the small settings of the same name), into `dir`.
pub fn small_mario_args(dir: &Path, extra: &[&str]) -> Vec<String> {
    let mut args = vec!["mario".to_string()];
    for pair in SMALL_MARIO.chunks(2) {
        if !extra.contains(&pair[0]) {
            args.extend(pair.iter().map(|s| s.to_string()));
        }
    }
    args.extend(extra.iter().map(|s| s.to_string()));
    args.extend(["--out".to_string(), dir.display().to_string()]);
    args
}

/// Runs [`small_mario_args`].
pub fn small_mario(dir: &Path, extra: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dagger-lab"))
        .args(small_mario_args(dir, extra))
        .output()
        .expect("the binary runs")
}

/// Every file under `dir`, by its path relative to it, with its bytes.
pub fn files_under(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, all: &mut std::collections::BTreeMap<String, Vec<u8>>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(root, &path, all);
            } else {
                let name = path
                    .strip_prefix(root)
                    .unwrap()
                    .to_string_lossy()
                    .into_owned();
                all.insert(name, std::fs::read(&path).unwrap());
            }
        }
    }
    let mut all = std::collections::BTreeMap::new();
    walk(dir, dir, &mut all);
    all
}

/// Writes `files` (as [`files_under`] gives them) into a fresh `dir`.
pub fn write_files(dir: &Path, files: &std::collections::BTreeMap<String, Vec<u8>>) {
    let _ = std::fs::remove_dir_all(dir);
    for (name, bytes) in files {
        let path = dir.join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, bytes).unwrap();
    }
}
