//! The lab's promises against crashes, reused folders and hostile input (docs/guarantees.md):
//! one regression test per defect found by trying the command line as a new user would.

use std::path::Path;
use std::process::Command;

mod common;
use common::{dagger_lab, ok, out_dir, refused, small_mario, small_mario_args};

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The small Mario run of the end-to-end tests, without the disagreement roll-outs (`extra`
/// may give other algorithms or iterations).
fn mario(dir: &Path, extra: &[&str]) -> std::process::Output {
    small_mario(dir, &[&["--diagnostic-stages", "0"], extra].concat())
}

/// Forgets that `algo` finished, as a run killed while training it would have.
fn cut(dir: &Path, algo: &str) {
    for file in [
        format!("checkpoints/{algo}.csv"),
        format!("checkpoints/{algo}.selected"),
        format!("policy-{algo}.json"),
    ] {
        std::fs::remove_file(dir.join(file)).unwrap();
    }
}

#[test]
fn resuming_refuses_a_track_that_changed_and_works_from_another_folder() {
    let work = out_dir("changing-track");
    std::fs::create_dir_all(&work).unwrap();
    let oval = read(&Path::new(ROOT).join("tracks/oval.txt"));
    std::fs::write(work.join("mine.txt"), &oval).unwrap();
    // Started with a relative path, from `work`.
    let run = work.join("run");
    let started = Command::new(env!("CARGO_BIN_EXE_dagger-lab"))
        .current_dir(&work)
        .args([
            "kart",
            "--algos",
            "sup,dagger",
            "--iterations",
            "2",
            "--track",
            "mine.txt",
            "--eval-laps",
            "2",
            "--validation-laps",
            "1",
            "--out",
            "run",
        ])
        .output()
        .unwrap();
    ok(&started);
    let config = read(&run.join("config.toml"));
    assert!(config.contains("track_hash = \""), "{config}");
    let whole = read(&run.join("results.csv"));
    cut(&run, "dagger");
    // Resumed from elsewhere: the recorded absolute path still finds the track.
    ok(&dagger_lab(&["kart", "--resume", run.to_str().unwrap()]));
    assert_eq!(read(&run.join("results.csv")), whole);
    // The track edited between the crash and the resume: refused, naming it.
    cut(&run, "dagger");
    std::fs::write(work.join("mine.txt"), oval.replace("width = ", "width = 1")).unwrap();
    let err = refused(&["kart", "--resume", run.to_str().unwrap()]);
    assert!(
        err.contains("mine.txt has changed since the run recorded it"),
        "{err}"
    );
}

/// Edits a file in place, keeping its size: the digit at the place `at` finds becomes another.
fn change_digit(path: &Path, at: impl Fn(&str) -> usize) {
    let mut bytes = std::fs::read(path).unwrap();
    let k = at(std::str::from_utf8(&bytes).unwrap());
    assert!(
        bytes[k].is_ascii_digit(),
        "{}: no digit at {k}",
        path.display()
    );
    bytes[k] = if bytes[k] == b'9' { b'8' } else { b'9' };
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn a_checkpoint_cut_short_is_trained_again_not_an_error() {
    let whole = out_dir("mario-uncut");
    ok(&mario(&whole, &[]));
    let broken = out_dir("mario-broken-checkpoint");
    ok(&mario(&broken, &[]));
    // What a SIGKILL in the middle of writing it left before writes were atomic.
    std::fs::write(broken.join("checkpoints/dagger.selected"), "").unwrap();
    std::fs::write(broken.join("checkpoints/sup.csv"), "algo,iter").unwrap();
    let resumed = dagger_lab(&["mario", "--resume", broken.to_str().unwrap()]);
    ok(&resumed);
    let stderr = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        stderr.contains("dagger: ") && stderr.contains("training it again"),
        "{stderr}"
    );
    for file in [
        "results.csv",
        "policy-sup.json",
        "policy-dagger.json",
        "config.toml",
    ] {
        assert_eq!(read(&whole.join(file)), read(&broken.join(file)), "{file}");
    }
    // A companion file cut short (the outcomes) or edited in place (the test episodes, same
    // size) is not taken as finished: every file of a checkpoint is checked whole.
    let outcomes = broken.join("checkpoints/sup.outcomes.csv");
    let bytes = std::fs::read(&outcomes).unwrap();
    std::fs::write(&outcomes, &bytes[..30]).unwrap();
    let episodes = broken.join("checkpoints/dagger.episodes.csv");
    change_digit(&episodes, |text| text.trim_end().rfind(',').unwrap() + 1);
    let resumed = dagger_lab(&["mario", "--resume", broken.to_str().unwrap()]);
    ok(&resumed);
    let stderr = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        stderr.contains("sup.outcomes.csv: 30 bytes where")
            && stderr.contains("sup.selected recorded")
            && stderr.contains("dagger.episodes.csv: not the content")
            && stderr.contains("dagger.selected recorded (edited since)")
            && stderr.matches("training it again").count() == 2,
        "{stderr}"
    );
    for file in [
        "results.csv",
        "outcomes.csv",
        "paired.csv",
        "checkpoints/sup.outcomes.csv",
        "checkpoints/dagger.episodes.csv",
        "checkpoints/dagger.selected",
    ] {
        assert_eq!(read(&whole.join(file)), read(&broken.join(file)), "{file}");
    }
    // No partial file is left anywhere.
    let partial = std::fs::read_dir(&broken)
        .unwrap()
        .chain(std::fs::read_dir(broken.join("checkpoints")).unwrap())
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .find(|name| name.contains("partial"));
    assert_eq!(partial, None);
}

#[test]
fn a_record_edited_by_hand_or_a_reference_edited_under_it_is_made_again() {
    let whole = out_dir("mario-records-whole");
    ok(&mario(&whole, &[]));
    let edited = out_dir("mario-records-edited");
    ok(&mario(&edited, &[]));
    // The returned iteration changed in the record: once kept as it was, with the other
    // iteration ringed on the curves.
    let sup = edited.join("checkpoints/sup.selected");
    let text = read(&sup);
    let first = if text.starts_with('1') { "2" } else { "1" };
    std::fs::write(&sup, format!("{first}{}", &text[1..])).unwrap();
    // A file's line dropped from the record and that file edited: once unchecked.
    let dagger = edited.join("checkpoints/dagger.selected");
    let text = read(&dagger);
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with("checkpoints/dagger.csv "))
        .collect();
    std::fs::write(&dagger, format!("{}\n", kept.join("\n"))).unwrap();
    let rows = edited.join("checkpoints/dagger.csv");
    std::fs::write(&rows, read(&rows).replacen(",2,", ",3,", 1)).unwrap();
    // The expert's reference edited in place: once kept, and drawn.
    change_digit(&edited.join("expert.csv"), |text| {
        text.rfind(|c: char| c.is_ascii_digit()).unwrap()
    });
    let resumed = dagger_lab(&["mario", "--resume", edited.to_str().unwrap()]);
    ok(&resumed);
    let stderr = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        stderr.contains("sup.selected: not sealed")
            && stderr.contains("dagger.selected: not sealed")
            && stderr.contains("expert.csv: not the content")
            && stderr.contains("playing it again")
            && stderr.matches("training it again").count() == 2,
        "{stderr}"
    );
    for file in [
        "results.csv",
        "curves.png",
        "expert.csv",
        "checkpoints/sup.selected",
        "checkpoints/dagger.selected",
        "checkpoints/dagger.csv",
        "checkpoints/expert.record",
    ] {
        let bytes = |dir: &Path| std::fs::read(dir.join(file)).unwrap();
        assert!(bytes(&whole) == bytes(&edited), "{file}");
    }
}

#[test]
fn a_reused_folder_is_refused_and_overwrite_leaves_no_stale_file() {
    let dir = out_dir("reused");
    ok(&mario(&dir, &[]));
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let err = String::from_utf8_lossy(&mario(&dir, &["--algos", "sup"]).stderr).into_owned();
    assert!(
        err.contains("is not empty") && err.contains("--resume") && err.contains("--overwrite"),
        "{err}"
    );
    ok(&mario(&dir, &["--algos", "sup", "--overwrite"]));
    assert!(
        !dir.join("policy-dagger.json").exists(),
        "the old run's policy stayed"
    );
    assert!(!dir.join("checkpoints/dagger.csv").exists());
    assert!(!read(&dir.join("results.csv")).contains("dagger"));
    assert_eq!(
        read(&dir.join("notes.txt")),
        "mine",
        "what the lab did not write stays"
    );
    // Frames: fewer frames into the same folder leave none of the old ones.
    let frames = out_dir("reused-frames");
    let args = |n: &'static str| {
        vec![
            "frames",
            "mario",
            "--decisions",
            n,
            "--planner-budget",
            "300",
        ]
    };
    let mut first = args("6");
    first.extend(["--out", frames.to_str().unwrap()]);
    ok(&dagger_lab(&first));
    let mut again = args("2");
    again.extend(["--out", frames.to_str().unwrap()]);
    assert!(refused(&again).contains("is not empty"));
    again.push("--overwrite");
    ok(&dagger_lab(&again));
    assert!(frames.join("frame-0002.png").exists());
    assert!(
        !frames.join("frame-0003.png").exists(),
        "an old frame stayed"
    );
}

#[test]
fn sizes_have_upper_bounds_checked_before_any_work() {
    let dir = out_dir("unbounded");
    let out = dir.to_str().unwrap();
    for (args, flag) in [
        (vec!["theory", "--episodes", "1000000000000"], "--episodes"),
        (
            vec!["chain", "--test-episodes", "1000000000000"],
            "--test-episodes",
        ),
        (vec!["chain", "--points", "1000000000000"], "--points"),
        (vec!["chain", "--horizon", "100000000"], "--horizon"),
    ] {
        let mut all = args.clone();
        all.extend(["--out", out]);
        let err = refused(&all);
        assert!(err.contains(flag), "{args:?}: {err}");
    }
    let err = refused(&["--threads", "10000", "chain", "--out", out]);
    assert!(err.contains("--allow-many-threads"), "{err}");
    let err = refused(&[
        "--threads",
        "100000",
        "--allow-many-threads",
        "chain",
        "--out",
        out,
    ]);
    assert!(
        err.contains("more than 1024, the most the lab starts"),
        "{err}"
    );
    let err = refused(&["mario", "--difficulty=-1", "--out", out]);
    assert!(err.contains("0..=10"), "{err}");
    assert!(!dir.exists(), "a refused run created its folder");
    // Tracks: far coordinates, too many points, a centre line too long.
    let tracks = out_dir("hostile-tracks");
    std::fs::create_dir_all(&tracks).unwrap();
    let square =
        |side: f64| format!("dagger-lab track 1\n---\n0 0\n{side} 0\n{side} {side}\n0 {side}\n");
    let many: String = (0..1_001)
        .map(|k| {
            let a = k as f64 / 1_001.0 * std::f64::consts::TAU;
            format!("{:.3} {:.3}\n", 3_000.0 * a.cos(), 3_000.0 * a.sin())
        })
        .collect();
    for (name, text, expected) in [
        (
            "far.txt",
            square(1e308),
            "line 4: field `x` must be a number in [-10000, 10000]",
        ),
        (
            "huge.txt",
            square(1e7),
            "line 4: field `x` must be a number in [-10000, 10000]",
        ),
        (
            "many.txt",
            format!("dagger-lab track 1\n---\n{many}"),
            "line 1003: a track has at most 1000 control points",
        ),
        (
            "long.txt",
            // A zigzag across the whole extent: about 20 x 18 km of centre line.
            format!(
                "dagger-lab track 1\n---\n{}",
                (0..20)
                    .map(|k| format!("{} {}\n", if k % 2 == 0 { -9000 } else { 9000 }, k * 500))
                    .collect::<String>()
            ),
            "more than the 100000 m a track may be",
        ),
    ] {
        let path = tracks.join(name);
        std::fs::write(&path, text).unwrap();
        let err = refused(&[
            "kart",
            "--track",
            path.to_str().unwrap(),
            "--out",
            tracks.join("run").to_str().unwrap(),
        ]);
        assert!(err.contains(expected), "{name}: {err}");
    }
    assert!(!tracks.join("run").exists());
}

#[test]
fn nonsense_is_refused_clearly() {
    let dir = out_dir("nonsense");
    let out = dir.to_str().unwrap();
    // The same algorithm twice would train twice into one checkpoint.
    for task in ["mario", "kart", "chain"] {
        let err = refused(&[task, "--algos", "sup,dagger,sup", "--out", out]);
        assert!(err.contains("`sup` is given twice"), "{task}: {err}");
    }
    let err = refused(&["kart", "--track", "", "--out", out]);
    assert!(err.contains("--track must be a built-in track"), "{err}");
    let err = refused(&["bench", "learners", "--shrink", "1000000000"]);
    assert!(err.contains("--shrink"), "{err}");
    let err = refused(&["bench", "learners", "--only", "bogus"]);
    assert!(
        err.contains("bogus") && err.contains("ridge-refit"),
        "{err}"
    );
    assert!(!dir.exists(), "a refused run created its folder");

    // A byte-order mark before the header is not an error.
    let boms = out_dir("boms");
    std::fs::create_dir_all(&boms).unwrap();
    let level = read(&Path::new(ROOT).join("levels/flat-run.txt"));
    std::fs::write(boms.join("level.txt"), format!("\u{feff}{level}")).unwrap();
    let track = read(&Path::new(ROOT).join("tracks/oval.txt"));
    std::fs::write(boms.join("track.txt"), format!("\u{feff}{track}")).unwrap();
    ok(&dagger_lab(&[
        "frames",
        "mario",
        "--level",
        boms.join("level.txt").to_str().unwrap(),
        "--decisions",
        "1",
        "--planner-budget",
        "100",
        "--out",
        boms.join("frames").to_str().unwrap(),
    ]));
    ok(&dagger_lab(&[
        "bench",
        "kart",
        "--frames",
        "1",
        "--track",
        boms.join("track.txt").to_str().unwrap(),
    ]));

    // Mario policy files edited by hand.
    let run = out_dir("nonsense-policy");
    ok(&mario(&run, &["--algos", "sup", "--iterations", "1"]));
    let policy: serde_json::Value =
        serde_json::from_str(&read(&run.join("policy-sup.json"))).unwrap();
    // Another number of buttons than the game's 4; unknown top-level fields, an unknown
    // algorithm, a weight that would overflow the scores.
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let buttons = |n: usize| -> Edit {
        Box::new(move |p| {
            let outputs = p["policy"]["model"]["outputs"]
                .as_array_mut()
                .expect("a linear SVM policy");
            let first = outputs[0].clone();
            outputs.clear();
            outputs.extend(std::iter::repeat_n(first, n));
        })
    };
    let edits: [(&str, Edit, &str); 5] = [
        (
            "1",
            buttons(1),
            "chooses Buttons(1), this game takes Buttons(4)",
        ),
        (
            "7",
            buttons(7),
            "chooses Buttons(7), this game takes Buttons(4)",
        ),
        (
            "extra",
            Box::new(|p| p["comment"] = serde_json::json!("mine")),
            "unknown field `comment`",
        ),
        (
            "algorithm",
            Box::new(|p| p["algorithm"] = serde_json::json!("magic")),
            "field `algorithm`: unknown algorithm `magic`",
        ),
        (
            "huge",
            Box::new(|p| {
                p["policy"]["model"]["outputs"][0]["weights"][0] = serde_json::json!(1e308)
            }),
            "beyond +-1e12",
        ),
    ];
    for (name, edit, expected) in edits {
        let mut edited = policy.clone();
        edit(&mut edited);
        let path = run.join(format!("policy-{name}.json"));
        std::fs::write(&path, edited.to_string()).unwrap();
        let err = refused(&[
            "frames",
            "mario",
            "--policy",
            path.to_str().unwrap(),
            "--out",
            run.join("frames").to_str().unwrap(),
        ]);
        assert!(err.contains(expected), "{name}: {err}");
    }
}

#[test]
fn an_ocr_fold_without_letters_is_refused_before_it_scores_nan() {
    let dir = out_dir("ocr-one-fold");
    std::fs::create_dir_all(&dir).unwrap();
    // Two words, in folds 0 and 2: `--folds 2` asks for a fold 1 that has no test letters.
    let pixels = |on: usize| {
        (0..128)
            .map(|p| if p == on { "1" } else { "0" })
            .collect::<Vec<_>>()
            .join("\t")
    };
    let text = format!(
        "1\ta\t2\t1\t1\t0\t{}\n2\tb\t-1\t1\t2\t0\t{}\n3\tc\t-1\t2\t1\t2\t{}\n",
        pixels(1),
        pixels(2),
        pixels(3)
    );
    let data = dir.join("tiny.data");
    std::fs::write(&data, text).unwrap();
    let out = dir.join("run");
    let err = refused(&[
        "ocr",
        "--data",
        data.to_str().unwrap(),
        "--folds",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        err.contains("tiny.data: fold 1 has no test letters"),
        "{err}"
    );
    assert!(!out.exists(), "a refused run created its folder");
}

/// Every file under `dir` but partial ones, `report.html` and the timings (they say where the time went),
/// as bytes, by path relative to `dir`.
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    common::files_under(dir)
        .into_iter()
        .filter(|(name, _)| {
            !name.contains(".partial")
                && !name.ends_with("report.html")
                && !name.ends_with("timings.csv")
                && !name.ends_with("timings.json")
        })
        .collect()
}

/// The crash test: a run killed with SIGKILL at random moments, many times over (the resumes
/// too), and resumed each time, ends with the files of a run never interrupted.
#[test]
fn runs_killed_at_random_moments_resume_to_the_same_files() {
    killed_runs_resume_to_the_same_files("framework", 6);
}

/// The crash test on the Rapier game, whose state is a physics world.
#[test]
fn rapier_runs_killed_at_random_moments_resume_to_the_same_files() {
    killed_runs_resume_to_the_same_files("rapier", 3);
}

/// `trials` runs of `game`, each killed up to three times and resumed, against a whole run.
fn killed_runs_resume_to_the_same_files(game: &str, trials: u32) {
    let extra = [
        "--algos",
        "sup,dagger,smile:0.5",
        "--diagnostic-stages",
        "1",
        "--game",
        game,
    ];
    let args = |dir: &Path| small_mario_args(dir, &extra);
    let whole = out_dir(&format!("crash-{game}-whole"));
    let started = std::time::Instant::now();
    ok(&Command::new(env!("CARGO_BIN_EXE_dagger-lab"))
        .args(args(&whole))
        .output()
        .unwrap());
    let reference = tree(&whole);
    let duration = started.elapsed().as_millis() as u64;
    let mut state = 0x00c4_a54e_u64;
    let mut random = |below: u64| {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) % below.max(1)
    };
    let mut kills = 0;
    for trial in 0..trials {
        let dir = out_dir(&format!("crash-{game}-{trial}"));
        // Up to three kills a trial, then a run left to finish.
        for attempt in 0..=3 {
            let command = if dir.join("config.toml").exists() {
                vec![
                    "mario".to_string(),
                    "--resume".into(),
                    dir.display().to_string(),
                ]
            } else {
                // Killed before its configuration was written: the user starts it again.
                let mut fresh = args(&dir);
                fresh.push("--overwrite".into());
                fresh
            };
            let mut child = Command::new(env!("CARGO_BIN_EXE_dagger-lab"))
                .args(&command)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            if attempt < 3 {
                // Within the first 60% of an uninterrupted run's time, so that most kills land
                // however loaded the machine is.
                let wait = random(duration * 6 / 10 + 1);
                std::thread::sleep(std::time::Duration::from_millis(wait));
                if child.try_wait().unwrap().is_none() {
                    child.kill().unwrap(); // SIGKILL on Unix
                    kills += 1;
                }
            }
            let output = child.wait_with_output().unwrap();
            if attempt == 3 || output.status.success() {
                let stderr = String::from_utf8_lossy(&output.stderr);
                assert!(output.status.success(), "trial {trial}: {stderr}");
                break;
            }
        }
        let files = tree(&dir);
        assert_eq!(
            reference.iter().map(|f| &f.0).collect::<Vec<_>>(),
            files.iter().map(|f| &f.0).collect::<Vec<_>>(),
            "trial {trial}: the same files"
        );
        for ((name, a), (_, b)) in reference.iter().zip(&files) {
            assert!(
                a == b,
                "trial {trial}: {name} differs from the uninterrupted run's"
            );
        }
    }
    assert!(
        kills >= trials / 2,
        "only {kills} kills landed: the runs finished too fast"
    );
}

#[test]
fn a_folder_that_links_back_into_itself_gives_each_file_once_and_disjoint_splits() {
    let levels = out_dir("linked-levels");
    std::fs::create_dir_all(&levels).unwrap();
    let samples = Path::new(ROOT).join("../shared/data/marioai");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&samples).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|x| x == "txt") {
            std::fs::copy(&path, levels.join(path.file_name().unwrap())).unwrap();
            names.push(path.file_name().unwrap().to_string_lossy().into_owned());
        }
    }
    assert_eq!(names.len(), 5, "{names:?}");
    // A loop back to the folder, and a second name for one of its files.
    std::os::unix::fs::symlink("../linked-levels", levels.join("sub")).unwrap();
    std::os::unix::fs::symlink(&names[0], levels.join("again.txt")).unwrap();
    let run = out_dir("linked-levels-run");
    let l = levels.to_str().unwrap();
    ok(&mario(&run, &["--levels", l, "--time-limit", "5"]));
    let config: toml::Value = toml::from_str(&read(&run.join("config.toml"))).unwrap();
    let split = &config["level_split"];
    let mut all: Vec<String> = ["train", "validation", "test"]
        .iter()
        .flat_map(|k| split[*k].as_array().unwrap().clone())
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    assert_eq!(all.len(), 5, "{all:?}");
    all.sort();
    all.dedup();
    assert_eq!(all.len(), 5, "a file in two splits: {all:?}");
    // The planner plays each file once.
    let played = out_dir("linked-levels-expert");
    ok(&dagger_lab(&[
        "expert",
        "mario",
        "--levels",
        l,
        "--budget",
        "100",
        "--time-limit",
        "2",
        "--out",
        played.to_str().unwrap(),
    ]));
    assert_eq!(read(&played.join("expert.csv")).lines().count(), 1 + 5);
    // A hand-edited split that puts a training file among the test files is refused.
    let config_path = run.join("config.toml");
    let text = read(&config_path);
    let train0 = split["train"][0].as_str().unwrap();
    let test0 = split["test"][0].as_str().unwrap();
    let edited = text.replacen(&format!("\"{test0}\""), &format!("\"{train0}\""), 1);
    assert_ne!(edited, text);
    std::fs::write(&config_path, edited).unwrap();
    cut(&run, "dagger");
    let err = refused(&["mario", "--resume", run.to_str().unwrap()]);
    assert!(
        err.contains("is in train and in test (the splits must not share a file)"),
        "{err}"
    );
    // A link out of the folder, or to nothing, is refused before any work.
    let outside = out_dir("linked-levels-out");
    std::fs::create_dir_all(&outside).unwrap();
    std::fs::copy(samples.join(&names[0]), outside.join("mine.txt")).unwrap();
    let expert_on_outside = || {
        let (o, x) = (outside.to_str().unwrap(), played.join("x"));
        refused(&[
            "expert",
            "mario",
            "--levels",
            o,
            "--out",
            x.to_str().unwrap(),
        ])
    };
    std::os::unix::fs::symlink(&samples, outside.join("theirs")).unwrap();
    let err = expert_on_outside();
    assert!(err.contains("theirs: a link out of"), "{err}");
    std::fs::remove_file(outside.join("theirs")).unwrap();
    std::os::unix::fs::symlink("nowhere.txt", outside.join("dangling.txt")).unwrap();
    let err = expert_on_outside();
    assert!(
        err.contains("dangling.txt: a link that leads nowhere"),
        "{err}"
    );
    assert!(!played.join("x").exists());
}

#[test]
fn a_resume_refuses_settings_edited_since_a_part_finished() {
    let dir = out_dir("edited-config");
    ok(&mario(&dir, &[]));
    let config_path = dir.join("config.toml");
    let config = read(&config_path);
    let whole = read(&dir.join("results.csv"));
    cut(&dir, "dagger");
    // A change of value, in the file the resume reads its settings from.
    assert!(config.contains("\ndifficulty = 1\n") && config.contains("\npoints = 60\n"));
    let edited = config
        .replace("\ndifficulty = 1\n", "\ndifficulty = 5\n")
        .replace("\npoints = 60\n", "\npoints = 70\n");
    std::fs::write(&config_path, &edited).unwrap();
    let err = refused(&["mario", "--resume", dir.to_str().unwrap()]);
    assert!(
        err.contains("was changed since")
            && err.contains("expert.settings.toml was recorded: difficulty, points differ"),
        "{err}"
    );
    // Nothing was mixed: put back, the resume gives the uninterrupted run's files.
    std::fs::write(&config_path, &config).unwrap();
    ok(&dagger_lab(&["mario", "--resume", dir.to_str().unwrap()]));
    assert_eq!(read(&dir.join("results.csv")), whole);
}

#[test]
fn readers_take_only_regular_files_of_bounded_size_and_lines() {
    let dir = out_dir("bounded-readers");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("run");
    let o = out.to_str().unwrap();
    // A line of 1 MB where a letter's is 300 bytes: refused at its line, not allocated whole.
    let long = dir.join("long.data");
    std::fs::write(&long, vec![b'0'; 1 << 20]).unwrap();
    let err = refused(&["ocr", "--data", long.to_str().unwrap(), "--out", o]);
    assert!(
        err.contains("long.data, line 1: longer than 65536 bytes"),
        "{err}"
    );
    // The same line gzipped (a file of 1 KB that unpacks to a line of 1 MB).
    let gz = dir.join("long.data.gz");
    let zipped = Command::new("gzip")
        .args(["-k", "-f", long.to_str().unwrap()])
        .status()
        .expect("gzip (Debian package gzip) runs");
    assert!(zipped.success() && gz.exists());
    let err = refused(&["ocr", "--data", gz.to_str().unwrap(), "--out", o]);
    assert!(err.contains("line 1: longer than 65536 bytes"), "{err}");
    // A device that never ends and a FIFO that would block are not regular files.
    let fifo = dir.join("level.fifo");
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo (coreutils) runs");
    assert!(made.success());
    for path in ["/dev/zero", fifo.to_str().unwrap()] {
        let err = refused(&["mario", "--level", path, "--out", o]);
        assert!(err.contains("not a regular file"), "{path}: {err}");
        let err = refused(&["mario", "--config", path, "--out", o]);
        assert!(err.contains("not a regular file"), "{path}: {err}");
        let err = refused(&["ocr", "--data", path, "--out", o]);
        assert!(err.contains("not a regular file"), "{path}: {err}");
        let err = refused(&["kart", "--track", path, "--out", o]);
        assert!(err.contains("not a regular file"), "{path}: {err}");
        let err = refused(&["expert", "mario", "--level", path, "--out", o]);
        assert!(err.contains("not a regular file"), "{path}: {err}");
    }
    assert!(!out.exists(), "a refused run created its folder");
}

#[test]
fn an_online_run_is_recorded_deterministic_and_not_the_refit() {
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    let run = |name: &str, threads: &str, update: &str| {
        let dir = out_dir(name);
        let mut args = vec!["--threads".to_string(), threads.to_string()];
        args.extend(small_mario_args(
            &dir,
            // No validation: the returned policy is the last iteration's, an update's or a
            // refit's (validation may return iteration 1, a first fit either way).
            &[
                "--diagnostic-stages",
                "0",
                "--validation-stages",
                "0",
                "--update",
                update,
            ],
        ));
        ok(&dagger_lab(
            &args.iter().map(String::as_str).collect::<Vec<_>>(),
        ));
        dir
    };
    let one = run("online-1", "1", "online");
    let three = run("online-3", "3", "online");
    assert!(read(&one.join("config.toml")).contains("\nupdate = \"online\"\n"));
    assert_eq!(
        read(&one.join("results.csv")),
        read(&three.join("results.csv"))
    );
    assert_eq!(
        read(&one.join("policy-dagger.json")),
        read(&three.join("policy-dagger.json"))
    );
    let refit = run("online-refit", "2", "refit");
    assert_ne!(
        read(&one.join("policy-dagger.json")),
        read(&refit.join("policy-dagger.json")),
        "an online update is not the refit"
    );
    let err = refused(&["mario", "--update", "sometimes", "--out", "x"]);
    assert!(
        err.contains("--update") && err.contains("refit, online"),
        "{err}"
    );
}
