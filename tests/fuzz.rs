//! Fuzzing on stable Rust: random bytes and random mutations of valid files, fed to every
//! parser of the lab's inputs (levels, tracks, Taskar's OCR letters, policy files, and the TOML
//! configurations through the command line). Each case must never panic, never ask for more
//! than [`MAX_ALLOCATION`] at once, and either parse or fail with an error that says where.
//! Runs and sweeps are fuzzed the same way through their files: random edits of a finished
//! run's checkpoints and of a sweep's plan must give the clean results or an error, never a
//! mixed result.
//!
//! The suite runs a bounded number of cases; `cargo test --release --test fuzz -- --ignored`
//! runs many more.

// The one place the lab allows `unsafe`: a global allocator that passes every call on to the
// system allocator and remembers the largest request, to hold parsers to a memory bound.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Cursor;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

mod common;
use common::{dagger_lab, files_under, out_dir, write_files};

/// The largest single allocation a parser may ask for while reading a small file.
const MAX_ALLOCATION: usize = 256 << 20;

/// The system allocator, remembering the largest request it has seen.
struct Watching;

static LARGEST: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is passed on to the system allocator unchanged.
unsafe impl GlobalAlloc for Watching {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above, with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        // SAFETY: as for `alloc`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Watching = Watching;

/// SplitMix64: a tiny deterministic generator, so that a failing case can be replayed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Words that parsers treat specially: huge, negative, non-finite and odd numbers, separators.
const NASTY: [&str; 16] = [
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "99999999999999999999",
    "-1",
    "0",
    "4294967296",
    "\u{feff}",
    "\r\n",
    "\t",
    " = ",
    "---",
    "#",
    "\"",
    "\u{0}",
];

/// One random change to `bytes`.
fn mutate(bytes: &mut Vec<u8>, rng: &mut Rng) {
    let at = rng.below(bytes.len() + 1);
    match rng.below(7) {
        0 if !bytes.is_empty() => {
            let k = at.min(bytes.len() - 1);
            bytes[k] ^= 1 << rng.below(8);
        }
        1 => bytes.insert(at, rng.next() as u8),
        2 if !bytes.is_empty() => {
            let end = (at + rng.below(64)).min(bytes.len());
            bytes.drain(at.min(end)..end);
        }
        3 if !bytes.is_empty() => {
            // Copy a run of the file somewhere else (repeated lines, fields).
            let start = rng.below(bytes.len());
            let end = (start + rng.below(200)).min(bytes.len());
            let run = bytes[start..end].to_vec();
            bytes.splice(at..at, run);
        }
        4 => {
            let word = NASTY[rng.below(NASTY.len())].as_bytes();
            bytes.splice(at..at, word.iter().copied());
        }
        5 => bytes.truncate(at),
        _ => {
            // Replace a number with a nasty one.
            let word = NASTY[rng.below(6)].as_bytes();
            let end = (at..bytes.len())
                .find(|&k| !bytes[k].is_ascii_digit() && bytes[k] != b'.')
                .unwrap_or(bytes.len());
            bytes.splice(at..end, word.iter().copied());
        }
    }
}

/// `cases` inputs: a quarter random bytes, the rest valid files with 1 to 8 mutations.
fn inputs(valid: &[Vec<u8>], cases: usize, seed: u64) -> impl Iterator<Item = (usize, Vec<u8>)> {
    let mut rng = Rng(seed);
    let valid = valid.to_vec();
    (0..cases).map(move |case| {
        let bytes = if case % 4 == 0 {
            (0..rng.below(2_000)).map(|_| rng.next() as u8).collect()
        } else {
            let mut bytes = valid[rng.below(valid.len())].clone();
            let changes = if rng.below(2) == 0 {
                1
            } else {
                1 + rng.below(8)
            };
            for _ in 0..changes {
                mutate(&mut bytes, &mut rng);
            }
            bytes
        };
        (case, bytes)
    })
}

/// Runs `parse` on every input; it returns `None` if the input parsed, else the error.
fn fuzz(
    what: &str,
    valid: &[Vec<u8>],
    cases: usize,
    parse: impl Fn(&[u8]) -> Option<String>,
    has_position: impl Fn(&str) -> bool,
) {
    for (k, bytes) in valid.iter().enumerate() {
        if let Some(error) = parse(bytes) {
            panic!("{what}: valid input {k} does not parse: {error}");
        }
    }
    let mut parsed = 0;
    for (case, bytes) in inputs(valid, cases, 0x5eed ^ cases as u64) {
        LARGEST.store(0, Ordering::Relaxed);
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| parse(&bytes)));
        let shown = String::from_utf8_lossy(&bytes[..bytes.len().min(300)]).into_owned();
        let outcome =
            outcome.unwrap_or_else(|_| panic!("{what}, case {case}: panicked on {shown:?}"));
        let largest = LARGEST.load(Ordering::Relaxed);
        assert!(
            largest <= MAX_ALLOCATION,
            "{what}, case {case}: asked for {largest} bytes at once on {shown:?}"
        );
        match outcome {
            None => parsed += 1,
            Some(error) => assert!(
                has_position(&error),
                "{what}, case {case}: the error does not say where: {error} (input {shown:?})"
            ),
        }
    }
    eprintln!("{what}: {parsed} of {cases} cases parsed, the others were refused");
}

fn file(path: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

fn levels(cases: usize) {
    let valid = [
        file("levels/flat-run.txt"),
        file("levels/gaps-and-pipes.txt"),
    ];
    fuzz(
        "level",
        &valid,
        cases,
        |bytes| {
            let text = String::from_utf8_lossy(bytes);
            platformer::Level::parse(&text, "fuzz.txt")
                .err()
                .map(|e| e.to_string())
        },
        |e| {
            e.strip_prefix("fuzz.txt:")
                .is_some_and(|rest| rest.starts_with(|c: char| c.is_ascii_digit()))
        },
    );
}

fn tracks(cases: usize) {
    let valid: Vec<Vec<u8>> = kart::track::BUILT_IN_TRACKS
        .iter()
        .map(|(_, text)| text.as_bytes().to_vec())
        .collect();
    fuzz(
        "track",
        &valid,
        cases,
        |bytes| {
            let text = String::from_utf8_lossy(bytes);
            kart::Track::parse(&text, "fuzz.txt")
                .err()
                .map(|e| e.to_string())
        },
        |e| e.starts_with("fuzz.txt, line "),
    );
}

fn ocr_letters(cases: usize) {
    // Three words of Taskar's format: id, letter, next id, word, position, fold, 128 pixels.
    let mut text = String::new();
    let mut id = 1;
    for (word, letters) in ["cat", "dog", "a"].iter().enumerate() {
        for (position, letter) in letters.chars().enumerate() {
            let next = if position + 1 == letters.len() {
                -1
            } else {
                id + 1
            };
            let pixels: Vec<&str> = (0..128)
                .map(|p| {
                    if (p + id as usize).is_multiple_of(5) {
                        "1"
                    } else {
                        "0"
                    }
                })
                .collect();
            text += &format!(
                "{id}\t{letter}\t{next}\t{}\t{}\t{}\t{}\n",
                word + 1,
                position + 1,
                word % 10,
                pixels.join("\t")
            );
            id += 1;
        }
    }
    let head = text;
    fuzz(
        "OCR letters",
        &[head.into_bytes()],
        cases,
        |bytes| {
            ocr::data::parse(Cursor::new(bytes), Path::new("fuzz.data"))
                .err()
                .map(|e| e.to_string())
        },
        |e| e.starts_with("fuzz.data, line ") || e == "fuzz.data: no letters in the file",
    );
}

fn policies(cases: usize) {
    // A small linear SVM policy and a mixture, as the lab writes them.
    let svm = learners::SavedModel::LinearSvm(learners::LinearSvmModel {
        outputs: (0..4)
            .map(|k| learners::svm::BinarySvm {
                weights: vec![0.5 * k as f64, -1.0, 0.0],
                bias: 0.25,
                steps: 0,
            })
            .collect(),
    });
    let ridge = learners::SavedModel::Ridge(learners::RidgeModel {
        weights: vec![1.0, 2.0, 3.0],
        bias: -1.0,
        further: Vec::new(),
    });
    let dir = out_dir("fuzz-policies");
    std::fs::create_dir_all(&dir).unwrap();
    let mut valid = Vec::new();
    for (name, model) in [("svm", svm), ("ridge", ridge)] {
        let policy = learners::SavedPolicy {
            algorithm: "dagger".into(),
            policy: learners::model_file::PolicyParts::Mixture {
                weights: vec![0.25, 0.75],
                models: vec![model.clone(), model],
            },
        };
        let path = dir.join(format!("{name}.json"));
        learners::model_file::save_policy(&path, &policy).unwrap();
        valid.push(std::fs::read(&path).unwrap());
    }
    fuzz(
        "policy file",
        &valid,
        cases,
        |bytes| {
            let text = String::from_utf8_lossy(bytes);
            learners::model_file::parse_policy(&text).err()
        },
        |e| e.contains("line ") || e.contains("field `"),
    );
}

/// Configurations go through the command line (their parser is the binary's): `frames` with
/// one decision reads and checks every setting and plays almost nothing.
fn configurations(cases: usize) {
    let dir = out_dir("fuzz-configurations");
    std::fs::create_dir_all(&dir).unwrap();
    let config = format!(
        "{}\n",
        [
            "algos = [\"sup\", \"dagger\"]",
            "game = \"framework\"",
            "generator = \"comp2009\"",
            "iterations = 2",
            "points = 50",
            "difficulty = 1",
            "eval_stages = 2",
            "validation_stages = 1",
            "diagnostic_stages = 0",
            "time_limit = 5",
            "seed = 3",
            "svm_lambda = 0.0001",
            "svm_warm_start = false",
            "svm_solver = \"dual\"",
            "svm_dual_tolerance = 1.0",
            "planner_budget = 50",
        ]
        .join("\n")
    );
    fuzz(
        "configuration",
        &[config.into_bytes()],
        cases,
        |bytes| {
            let path = dir.join("config.toml");
            std::fs::write(&path, bytes).unwrap();
            let out = dir.join("frames");
            let _ = std::fs::remove_dir_all(&out);
            let run = dagger_lab(&[
                "frames",
                "mario",
                "--config",
                path.to_str().unwrap(),
                "--decisions",
                "1",
                "--out",
                out.to_str().unwrap(),
            ]);
            let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
            assert!(!stderr.contains("panicked"), "{stderr}");
            (!run.status.success()).then_some(stderr)
        },
        |e| {
            let path = dir.join("config.toml").display().to_string();
            e.contains(&format!("{path}:")) || e.contains("field `") || e.contains("cannot read")
        },
    );
}

/// One random edit of a JSON document's structure, the kind a hand editing a file makes: a
/// value replaced (by a nasty number, a string, another of the document's values), a number
/// moved by one, a key dropped, an array's element dropped, repeated or swapped.
fn edit_json(doc: &mut serde_json::Value, rng: &mut Rng) {
    use serde_json::{json, Value};
    fn paths(value: &Value, at: String, all: &mut Vec<String>) {
        let escape = |key: &str| key.replace('~', "~0").replace('/', "~1");
        match value {
            Value::Object(map) => {
                for (key, child) in map {
                    paths(child, format!("{at}/{}", escape(key)), all);
                }
            }
            Value::Array(items) => {
                for (k, child) in items.iter().enumerate() {
                    paths(child, format!("{at}/{k}"), all);
                }
            }
            _ => {}
        }
        all.push(at);
    }
    let mut all = Vec::new();
    paths(doc, String::new(), &mut all);
    // A depth first, then a node at that depth: the few top-level fields are edited as often
    // as the many deep ones.
    let depth = |p: &String| p.matches('/').count();
    let deepest = all.iter().map(depth).max().unwrap_or(0);
    let at_depth: Vec<&String> = {
        let d = rng.below(deepest + 1);
        all.iter().filter(|p| depth(p) == d).collect()
    };
    let path = at_depth[rng.below(at_depth.len())].clone();
    let other = doc.pointer(&all[rng.below(all.len())]).cloned();
    let (parent, last) = path.rsplit_once('/').unwrap_or(("", ""));
    match rng.below(6) {
        0 => {
            let nasty = [
                json!(0),
                json!(-1),
                json!(1e308),
                json!(u64::MAX),
                json!(0.5),
                json!(""),
                json!("x"),
                json!(null),
                json!(true),
                json!([]),
            ];
            *doc.pointer_mut(&path).unwrap() = nasty[rng.below(nasty.len())].clone();
        }
        1 => {
            let value = doc.pointer_mut(&path).unwrap();
            let moved = match (value.as_u64(), value.as_i64(), value.as_f64()) {
                (Some(u), _, _) => json!(if rng.below(2) == 0 {
                    u.saturating_add(1)
                } else {
                    u.saturating_sub(1)
                }),
                (_, Some(i), _) => json!(i.saturating_add(1)),
                (_, _, Some(f)) => json!(f * 1.5),
                _ => json!(format!("{value}x")),
            };
            *value = moved;
        }
        2 => {
            if let Some(other) = other {
                *doc.pointer_mut(&path).unwrap() = other;
            }
        }
        _ if path.is_empty() => {}
        3 => {
            if let Some(Value::Object(map)) = doc.pointer_mut(parent) {
                map.remove(&last.replace("~1", "/").replace("~0", "~"));
            }
        }
        _ => {
            if let Some(Value::Array(items)) = doc.pointer_mut(parent) {
                let k: usize = last.parse().unwrap();
                match rng.below(3) {
                    0 => {
                        items.remove(k);
                    }
                    1 => {
                        let copy = items[k].clone();
                        items.insert(rng.below(items.len() + 1), copy);
                    }
                    _ => {
                        let j = rng.below(items.len());
                        items.swap(k, j);
                    }
                }
            }
        }
    }
}

/// What a run or a sweep gives as its results: everything but its records of how it was made
/// (the configuration, the settings each part recorded, the checkpoints' seals, a sweep's plan
/// and its cells' marks) and the reports (which hold times).
fn results_of(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    let mut files = files_under(dir);
    files.retain(|name, _| {
        let records = [
            ".settings.toml",
            ".selected",
            ".record",
            "config.toml",
            "report.html",
            "timings.csv",
            "timings.json",
            "plan.json",
            ".finished",
            ".lock",
            "sweep.sbatch",
        ];
        !records.iter().any(|end| name.ends_with(end))
    });
    files
}

/// Asserts that a failed command said what went wrong without panicking, naming `what`.
fn refused_naming(output: &std::process::Output, what: &str, case: usize, edit: &str) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !stderr.contains("panicked") && stderr.contains(what),
        "case {case} ({edit}): failed without naming {what}: {stderr}"
    );
}

/// Random edits of a finished run's checkpoints (its configuration, the expert's reference,
/// each algorithm's rows, companions, policy and seal: bytes changed, files cut short or
/// removed), then `--resume`: the resumed run either has the clean run's results, byte for
/// byte (the damaged parts made again), or fails saying why, never a mixed result.
fn checkpoints(cases: usize) {
    let clean = out_dir("fuzz-checkpoints");
    common::ok(&common::small_mario(&clean, &[]));
    let pristine = files_under(&clean);
    let expected = results_of(&clean);
    let editable: Vec<&String> = pristine
        .keys()
        .filter(|name| {
            name.starts_with("checkpoints/")
                || name.starts_with("policy-")
                || ["config.toml", "expert.csv"].contains(&name.as_str())
        })
        .collect();
    let dir = out_dir("fuzz-checkpoints-edited");
    let mut rng = Rng(0xc4ec ^ cases as u64);
    let (mut kept, mut remade) = (0, 0);
    for case in 0..cases {
        let mut files = pristine.clone();
        let mut edits = Vec::new();
        for _ in 0..1 + rng.below(2) {
            let name = editable[rng.below(editable.len())].clone();
            match rng.below(6) {
                0 => {
                    files.remove(&name);
                    edits.push(format!("removed {name}"));
                }
                1 => {
                    if let Some(bytes) = files.get_mut(&name) {
                        let at = rng.below(bytes.len() + 1);
                        bytes.truncate(at);
                    }
                    edits.push(format!("{name} cut short"));
                }
                2 => {
                    // A digit changed, the edit that still reads back: a number in a row, the
                    // returned iteration, a size.
                    if let Some(bytes) = files.get_mut(&name) {
                        let digits: Vec<usize> = (0..bytes.len())
                            .filter(|&k| bytes[k].is_ascii_digit())
                            .collect();
                        if !digits.is_empty() {
                            let k = digits[rng.below(digits.len())];
                            bytes[k] = b'0' + (bytes[k] - b'0' + 1 + rng.below(9) as u8) % 10;
                        }
                    }
                    edits.push(format!("a digit of {name} changed"));
                }
                _ => {
                    if let Some(bytes) = files.get_mut(&name) {
                        for _ in 0..1 + rng.below(3) {
                            mutate(bytes, &mut rng);
                        }
                    }
                    edits.push(format!("{name} mutated"));
                }
            }
        }
        let edit = edits.join(", ");
        let untouched = files == pristine;
        write_files(&dir, &files);
        let resumed = dagger_lab(&["mario", "--resume", dir.to_str().unwrap()]);
        if resumed.status.success() {
            let got = results_of(&dir);
            for (name, bytes) in &expected {
                assert!(
                    got.get(name) == Some(bytes),
                    "case {case} ({edit}): the resumed run's {name} is not the clean run's"
                );
            }
            let stderr = String::from_utf8_lossy(&resumed.stderr);
            if stderr.contains("again") {
                remade += 1;
            } else {
                kept += 1;
            }
        } else {
            assert!(
                !untouched,
                "case {case} ({edit}): an untouched run does not resume"
            );
            refused_naming(&resumed, dir.to_str().unwrap(), case, &edit);
        }
    }
    assert!(
        remade > 0 && kept > 0,
        "checkpoints: {remade} resumes made parts again and {kept} kept every part: the cases \
         should give both"
    );
    eprintln!("checkpoints: of {cases} edits, {remade} resumed by making parts again, {kept} kept everything, the others refused");
}

/// Random edits of a finished sweep's plan (structural ones, as a hand makes, and bytes) and of
/// its cells' finished marks, then `sweep merge`: it either merges the clean sweep's results,
/// byte for byte, or fails saying why, never merging a mixed or relabelled result.
fn sweep_plans(cases: usize) {
    let dir = out_dir("fuzz-sweep");
    let d = dir.to_str().unwrap();
    let mut args = vec![
        "sweep",
        "mario",
        "--difficulties",
        "0,2",
        "--seeds",
        "2",
        "--plan",
        d,
    ];
    args.extend(common::SMALL_MARIO);
    common::ok(&dagger_lab(&args));
    for cell in ["0", "1", "2", "3"] {
        common::ok(&dagger_lab(&["sweep", "run-cell", d, cell]));
    }
    common::ok(&dagger_lab(&["sweep", "merge", d]));
    let expected = results_of(&dir);
    let merged: Vec<String> = ["results.csv", "final.png", "paired.csv", "report.html"]
        .iter()
        .map(|f| f.to_string())
        .filter(|f| dir.join(f).exists())
        .collect();
    let plan_path = dir.join("plan.json");
    let plan = std::fs::read(&plan_path).unwrap();
    let marks: Vec<(std::path::PathBuf, Vec<u8>)> = (0..4)
        .map(|k| {
            let path = dir.join(format!("cells/{k}.finished"));
            let bytes = std::fs::read(&path).unwrap();
            (path, bytes)
        })
        .collect();
    let mut rng = Rng(0x5ee9 ^ cases as u64);
    let (mut merges, mut unchanged) = (0, 0);
    for case in 0..cases {
        for (path, bytes) in &marks {
            std::fs::write(path, bytes).unwrap();
        }
        for file in &merged {
            let _ = std::fs::remove_file(dir.join(file));
        }
        let (edited, edit) = match rng.below(5) {
            0 | 1 => {
                let mut doc: serde_json::Value = serde_json::from_slice(&plan).unwrap();
                for _ in 0..1 + rng.below(2) {
                    edit_json(&mut doc, &mut rng);
                }
                let pretty = rng.below(2) == 0;
                let text = if pretty {
                    serde_json::to_vec_pretty(&doc)
                } else {
                    serde_json::to_vec(&doc)
                };
                (text.unwrap(), "plan.json edited as JSON".to_string())
            }
            2 | 3 => {
                let mut bytes = plan.clone();
                for _ in 0..1 + rng.below(3) {
                    mutate(&mut bytes, &mut rng);
                }
                (bytes, "plan.json's bytes mutated".to_string())
            }
            _ => {
                let (path, bytes) = &marks[rng.below(marks.len())];
                let mut bytes = bytes.clone();
                mutate(&mut bytes, &mut rng);
                std::fs::write(path, bytes).unwrap();
                (plan.clone(), format!("{} mutated", path.display()))
            }
        };
        let untouched = edited == plan && !edit.contains(".finished");
        if untouched {
            unchanged += 1;
        }
        std::fs::write(&plan_path, &edited).unwrap();
        let output = dagger_lab(&["sweep", "merge", d]);
        if output.status.success() {
            merges += 1;
            let got = results_of(&dir);
            for (name, bytes) in &expected {
                assert!(
                    got.get(name) == Some(bytes),
                    "case {case} ({edit}): the merged {name} is not the clean sweep's\n{}",
                    String::from_utf8_lossy(&edited)
                );
            }
        } else {
            assert!(!untouched, "case {case}: the untouched plan does not merge");
            refused_naming(&output, d, case, &edit);
        }
    }
    assert!(
        merges > unchanged,
        "sweep plans: only {merges} merges, {unchanged} of them of an untouched plan"
    );
    std::fs::write(&plan_path, &plan).unwrap();
    eprintln!("sweep plans: {merges} of {cases} edits merged the clean results ({unchanged} left the plan as it was), the others were refused");
}

#[test]
fn parsers_survive_random_and_mutated_input() {
    levels(400);
    tracks(300);
    ocr_letters(300);
    policies(300);
}

#[test]
fn configurations_survive_random_and_mutated_input() {
    configurations(40);
}

#[test]
fn resumes_from_edited_checkpoints_are_clean_runs_or_refused() {
    checkpoints(40);
}

#[test]
fn merges_of_edited_plans_are_the_clean_sweep_or_refused() {
    sweep_plans(150);
}

#[test]
#[ignore = "the long run: cargo test --release --test fuzz -- --ignored"]
fn parsers_survive_many_more_cases() {
    levels(20_000);
    tracks(10_000);
    ocr_letters(20_000);
    policies(20_000);
    configurations(1_000);
    checkpoints(1_000);
    sweep_plans(3_000);
}
