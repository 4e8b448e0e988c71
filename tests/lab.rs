//! End-to-end runs of the lab's experiment commands on small settings: `mario`, `kart`, `sweep`,
//! `frames`, `expert`, `bench platformer`; their files, configurations, resuming, bad input.

mod common;
use common::{dagger_lab, ok, out_dir, refused, small_mario, SMALL_KART, SMALL_MARIO};

use std::path::Path;

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn is_png(path: &Path) -> bool {
    std::fs::read(path).is_ok_and(|b| b.len() > 100 && &b[1..4] == b"PNG")
}

fn mario(dir: &Path, extra: &[&str]) -> String {
    ok(&small_mario(dir, extra))
}

#[test]
fn mario_writes_results_curves_policies_and_its_configuration() {
    let dir = out_dir("mario-small");
    let stdout = mario(&dir, &["--verbose"]);
    assert!(
        stdout.contains("distance travelled on 2 test stages"),
        "{stdout}"
    );
    // Where the time went, each algorithm's too: printed with --verbose, and in timings.json.
    assert!(stdout.contains("each algorithm's time"), "{stdout}");
    let timings: serde_json::Value =
        serde_json::from_str(&read(&dir.join("timings.json"))).unwrap();
    let algos = timings["algorithms"].as_array().unwrap();
    assert_eq!(algos.len(), 2, "{timings}");
    for (entry, algo) in algos.iter().zip(["sup", "dagger"]) {
        assert_eq!(entry["algo"], algo);
        assert_eq!(entry["kept"], false);
        assert!(
            entry["rollouts_and_labels_s"].as_f64().unwrap() > 0.0,
            "{entry}"
        );
        assert!(
            entry["expert_labels_thread_s"].as_f64().is_some(),
            "{entry}"
        );
    }
    assert!(timings["run_s"].as_f64().unwrap() > 0.0 && timings["report_s"].as_f64().is_some());
    let results = read(&dir.join("results.csv"));
    let lines: Vec<&str> = results.lines().collect();
    assert_eq!(
        lines[0],
        "algo,iteration,data_points,expert_labels,metric,mean,ci_low,ci_high,n"
    );
    assert_eq!(lines.len(), 1 + 2 * 2);
    assert!(
        lines[1].starts_with("sup,1,60,60,distance,"),
        "{}",
        lines[1]
    );
    assert!(
        lines[4].starts_with("dagger,2,120,120,distance,"),
        "{}",
        lines[4]
    );
    assert!(is_png(&dir.join("curves.png")));
    for algo in ["sup", "dagger"] {
        let policy = read(&dir.join(format!("policy-{algo}.json")));
        assert!(policy.contains("\"dagger-lab policy\""));
        assert!(policy.contains(&format!("\"algorithm\":\"{algo}\"")));
    }
    // How every test episode ended, and the disagreement with the planner.
    let outcomes = read(&dir.join("outcomes.csv"));
    let mut per_iteration = std::collections::BTreeMap::new();
    for line in outcomes.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        assert!(
            platformer::episode::ENDINGS.contains(&cells[2]),
            "unknown outcome in {line}"
        );
        *per_iteration
            .entry((cells[0].to_string(), cells[1].to_string()))
            .or_insert(0) += cells[3].parse::<usize>().unwrap();
    }
    assert!(outcomes.starts_with("algo,iteration,outcome,episodes\n"));
    assert_eq!(per_iteration.len(), 4, "{outcomes}");
    assert!(per_iteration.values().all(|&n| n == 2), "{outcomes}");
    assert!(is_png(&dir.join("outcomes.png")));
    let disagreement = read(&dir.join("disagreement.csv"));
    let lines: Vec<&str> = disagreement.lines().collect();
    assert_eq!(lines[0], "algo,iteration,states,component,rate");
    // 2 algorithms x 2 iterations x (own, expert) x 4 buttons.
    assert_eq!(lines.len(), 1 + 2 * 2 * 2 * 4, "{disagreement}");
    for line in &lines[1..] {
        let rate: f64 = line.rsplit(',').next().unwrap().parse().unwrap();
        assert!((0.0..=1.0).contains(&rate), "{line}");
    }
    assert!(stdout.contains("where the time went"), "{stdout}");
    assert!(stdout.contains("expert labels (thread s"), "{stdout}");
    let config = read(&dir.join("config.toml"));
    assert!(config.contains("points = 60"), "{config}");
    assert!(config.contains("svm_lambda = 0.0001"), "{config}");
    assert!(config.contains("start_power = \"fire\""), "{config}");

    // The saved configuration, read back with --config, reproduces the run byte for byte,
    // on one thread as on all of them.
    let again = out_dir("mario-small-again");
    ok(&dagger_lab(&[
        "--threads",
        "1",
        "mario",
        "--config",
        dir.join("config.toml").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]));
    for file in ["results.csv", "outcomes.csv", "disagreement.csv"] {
        assert_eq!(read(&dir.join(file)), read(&again.join(file)), "{file}");
    }

    // A learned policy plays the platformer in frames.
    let frames = out_dir("mario-frames");
    let stdout = ok(&dagger_lab(&[
        "frames",
        "mario",
        "--policy",
        dir.join("policy-dagger.json").to_str().unwrap(),
        "--seed",
        "4",
        "--decisions",
        "5",
        "--out",
        frames.to_str().unwrap(),
    ]));
    assert!(stdout.contains("played by dagger"), "{stdout}");
    assert!(is_png(&frames.join("frame-0000.png")));
    assert!(is_png(&frames.join("sheet.png")));
    // ...and a Mario policy is refused by the kart.
    let err = refused(&[
        "frames",
        "kart",
        "--policy",
        dir.join("policy-dagger.json").to_str().unwrap(),
        "--out",
        frames.to_str().unwrap(),
    ]);
    assert!(err.contains("27152 features, this game has 1425"), "{err}");
}

#[test]
fn an_interrupted_mario_run_resumes_to_the_same_files() {
    let whole = out_dir("mario-whole");
    mario(&whole, &[]);
    // An interrupted run: the first algorithm finished, the second did not.
    let cut = out_dir("mario-cut");
    mario(&cut, &[]);
    for file in [
        "checkpoints/dagger.csv",
        "checkpoints/dagger.selected",
        "policy-dagger.json",
        "results.csv",
    ] {
        std::fs::remove_file(cut.join(file)).unwrap();
    }
    let stderr_run = dagger_lab(&["mario", "--resume", cut.to_str().unwrap()]);
    ok(&stderr_run);
    let stderr = String::from_utf8_lossy(&stderr_run.stderr);
    assert!(stderr.contains("sup: finished before"), "{stderr}");
    for file in [
        "results.csv",
        "outcomes.csv",
        "disagreement.csv",
        "policy-sup.json",
        "policy-dagger.json",
        "config.toml",
    ] {
        assert_eq!(read(&whole.join(file)), read(&cut.join(file)), "{file}");
    }
    // Resuming takes every setting from the folder.
    let err = refused(&["mario", "--resume", cut.to_str().unwrap(), "--points", "5"]);
    assert!(err.contains("--resume takes every setting from"), "{err}");
    let err = refused(&[
        "mario",
        "--resume",
        out_dir("mario-nothing").to_str().unwrap(),
    ]);
    assert!(err.contains("no readable config.toml"), "{err}");
    // A config.toml cut short is refused, naming the fields it lacks and saying why.
    let config = cut.join("config.toml");
    let full = read(&config);
    let lines: Vec<&str> = full.lines().collect();
    let kept = lines[..lines.len() - 2].join("\n") + "\n";
    std::fs::write(&config, &kept).unwrap();
    let err = refused(&["mario", "--resume", cut.to_str().unwrap()]);
    let lost = lines[lines.len() - 1].split('=').next().unwrap().trim();
    assert!(
        err.contains("config.toml is not the whole configuration this run wrote")
            && err.contains(&format!("`{lost}`"))
            && err.contains("cut short?"),
        "{err}"
    );
    std::fs::write(&config, &full).unwrap();
}

#[test]
fn bad_mario_configurations_name_the_file_line_and_field() {
    let dir = out_dir("mario-bad-config");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("bad.toml");
    let out = dir.join("out");
    // Every file names its game and generator (lines 1 and 2).
    let run = |text: &str| {
        std::fs::write(
            &config,
            format!("game = \"framework\"\ngenerator = \"comp2009\"\n{text}"),
        )
        .unwrap();
        refused(&[
            "mario",
            "--config",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let err = run("iterations = 3\npoints = \"many\"\n");
    assert!(err.contains("bad.toml:4"), "{err}");
    let err = run("iterations = 3\nspeed = 2\n");
    assert!(err.contains("bad.toml:4") && err.contains("speed"), "{err}");
    let err = run("difficulty = 11\n");
    assert!(
        err.contains("bad.toml: field `difficulty` must be 0 to 10, found 11"),
        "{err}"
    );
    let err = run("start_power = \"huge\"\n");
    assert!(
        err.contains("bad.toml:3") && err.contains("start_power"),
        "{err}"
    );
    let err = run("algos = [\"sup\", \"dager\"]\n");
    assert!(err.contains("field `algos`, entry 2"), "{err}");
    let err = refused(&[
        "mario",
        "--eval-stages",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(err.contains("--eval-stages must be 2 to 100000"), "{err}");
    let err = refused(&[
        "mario",
        "--level",
        "no/such/level.txt",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(err.contains("no/such/level.txt: cannot read"), "{err}");
}

/// The lab's old platformer and its generator were removed: their names on the command line,
/// in a configuration file and in an old run's saved configuration (which left `game` and
/// `generator` out before there was a choice) are refused, naming the games there are, and
/// the file and field where they came from one.
#[test]
fn the_old_platformer_s_names_are_refused_naming_the_games() {
    let dir = out_dir("mario-old-names");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("out");
    let names_the_games = |err: &str| {
        assert!(
            err.contains("old platformer")
                && err.contains("removed")
                && err.contains("`framework` (the Mario AI Framework's game)")
                && err.contains("`rapier` (the lab's physics platformer"),
            "{err}"
        );
    };
    let to = ["--out", out.to_str().unwrap()];
    for command in [
        &["mario"][..],
        &["sweep", "mario"],
        &["frames", "mario"],
        &["expert", "mario"],
    ] {
        let err = refused(&[command, &["--game", "ours"], &to].concat());
        assert!(
            err.contains("invalid value 'ours' for '--game <GAME>'"),
            "{command:?}: {err}"
        );
        names_the_games(&err);
    }
    let err = refused(&["bench", "planner", "--game", "ours"]);
    assert!(
        err.contains("invalid value 'ours' for '--game <GAME>'"),
        "{err}"
    );
    names_the_games(&err);
    for command in [&["mario"][..], &["expert", "mario"], &["level", "mario"]] {
        let err = refused(&[command, &["--generator", "ours"], &to].concat());
        assert!(
            err.contains("invalid value 'ours' for '--generator <GENERATOR>'")
                && err.contains("`comp2009`"),
            "{command:?}: {err}"
        );
        names_the_games(&err);
    }
    let err = refused(&[
        "level",
        "mario",
        "--format",
        "ours",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(err.contains("called `lab` now"), "{err}");
    assert!(!out.exists(), "nothing is written");

    // A configuration file that names the old game or generator.
    let config = dir.join("old.toml");
    let with = |text: &str| {
        std::fs::write(&config, text).unwrap();
        refused(&[
            "mario",
            "--config",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let err = with("iterations = 3\ngame = \"ours\"\ngenerator = \"comp2009\"\n");
    assert!(err.contains("old.toml:2: field `game`: `ours`"), "{err}");
    names_the_games(&err);
    let err = with("game = \"framework\"\ngenerator = \"ours\"\n");
    assert!(
        err.contains("old.toml:2: field `generator`: `ours`") && err.contains("`comp2009`"),
        "{err}"
    );
    names_the_games(&err);
    // One without them: from before there was a choice, when leaving them out meant the old
    // game and generator.
    let err = with("iterations = 3\n");
    assert!(err.contains("old.toml: field `game` is missing"), "{err}");
    names_the_games(&err);
    let err = with("game = \"framework\"\n");
    assert!(
        err.contains("old.toml: field `generator` is missing") && err.contains("`comp2009`"),
        "{err}"
    );
    // `frames --config` reads a configuration file the same way.
    let err = refused(&[
        "frames",
        "mario",
        "--config",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        err.contains("old.toml: field `generator` is missing"),
        "{err}"
    );

    // An old run's folder: its saved configuration has neither field.
    let run = dir.join("old-run");
    std::fs::create_dir_all(&run).unwrap();
    let saved = [
        "algos = [\"sup\", \"dagger\"]",
        "iterations = 2",
        "points = 60",
        "difficulty = 1",
        "eval_stages = 2",
        "validation_stages = 2",
        "diagnostic_stages = 8",
        "time_limit = 60",
        "start_power = \"fire\"",
        "seed = 1",
        "level_format = \"auto\"",
        "svm_lambda = 0.0001",
        "planner_budget = 300",
    ];
    std::fs::write(run.join("config.toml"), saved.join("\n") + "\n").unwrap();
    let err = refused(&["mario", "--resume", run.to_str().unwrap()]);
    assert!(
        err.contains(&format!(
            "{}: field `game` is missing",
            run.join("config.toml").display()
        )),
        "{err}"
    );
    names_the_games(&err);
    assert!(!out.exists(), "nothing is written");
}

#[test]
fn kart_writes_results_curves_and_policies() {
    let dir = out_dir("kart-small");
    let args = [
        &["kart"][..],
        &SMALL_KART[..],
        &["--out", dir.to_str().unwrap()],
    ]
    .concat();
    let stdout = ok(&dagger_lab(&args));
    assert!(
        stdout.contains("Kart, oval: falls per lap on 2 test laps"),
        "{stdout}"
    );
    let results = read(&dir.join("results.csv"));
    assert_eq!(results.lines().count(), 1 + 2 * 2);
    assert!(results.lines().nth(1).unwrap().starts_with("sup,1,"));
    assert!(results.contains(",falls_per_lap,"));
    assert!(is_png(&dir.join("curves.png")));
    assert!(read(&dir.join("policy-dagger.json")).contains("\"kind\":\"ridge\""));
    assert!(read(&dir.join("config.toml")).contains("track = \"oval\""));
    let frames = out_dir("kart-policy-frames");
    let stdout = ok(&dagger_lab(&[
        "frames",
        "kart",
        "--track",
        "oval",
        "--policy",
        dir.join("policy-dagger.json").to_str().unwrap(),
        "--decisions",
        "2",
        "--out",
        frames.to_str().unwrap(),
    ]));
    assert!(stdout.contains("driven by dagger"), "{stdout}");
    let err = refused(&["kart", "--track", "moon", "--out", dir.to_str().unwrap()]);
    assert!(
        err.contains("--track must be a built-in track (oval, kidney, star) or a track file")
            && err.contains("`moon` (cannot read"),
        "{err}"
    );
    // From a configuration file: the file and the field.
    let bad = dir.with_extension("nosuch-track.toml");
    std::fs::write(&bad, "track = \"nosuch\"\n").unwrap();
    let err = refused(&[
        "kart",
        "--config",
        bad.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        err.contains("nosuch-track.toml: field `track` must be a built-in track")
            && err.contains("`nosuch`"),
        "{err}"
    );
    // The human-like demonstrator's settings: in the configuration, and checked.
    let config = read(&dir.join("config.toml"));
    for line in [
        "expert = \"pursuit\"",
        "human_noise = 0.3",
        "human_delay = 0",
    ] {
        assert!(config.contains(line), "{config}");
    }
    for (flag, value, message) in [
        (
            "--human-noise",
            "1.5",
            "--human-noise must be 0 to 1, found 1.5",
        ),
        (
            "--human-delay",
            "9",
            "--human-delay must be 0 to 4 decisions, found 9",
        ),
        ("--expert", "robot", "invalid value 'robot' for '--expert"),
    ] {
        let err = refused(&["kart", flag, value, "--out", dir.to_str().unwrap()]);
        assert!(err.contains(message), "{err}");
    }
}

#[test]
fn sweep_adds_the_difficulty_column_and_plots_the_final_metric() {
    let dir = out_dir("sweep-mario");
    let mut args = vec!["sweep", "mario", "--difficulties", "0,3"];
    args.extend(SMALL_MARIO);
    args.extend(["--out", dir.to_str().unwrap()]);
    let stdout = ok(&dagger_lab(&args));
    assert!(stdout.contains("difficulty"), "{stdout}");
    let results = read(&dir.join("results.csv"));
    let lines: Vec<&str> = results.lines().collect();
    assert_eq!(
        lines[0],
        "difficulty,algo,iteration,data_points,expert_labels,metric,mean,ci_low,ci_high,n"
    );
    assert_eq!(lines.len(), 1 + 2 * 2 * 2);
    assert!(lines[1].starts_with("0,sup,1,"));
    assert!(lines.last().unwrap().starts_with("3,dagger,2,"));
    assert!(is_png(&dir.join("final.png")));
    // DAgger against supervised learning, stage by stage, at each difficulty.
    let paired = read(&dir.join("paired.csv"));
    let paired: Vec<&str> = paired.lines().collect();
    assert_eq!(
        paired[0],
        "difficulty,algo,baseline,seed,mean_difference,ci_low,ci_high,n"
    );
    assert!(paired[1].starts_with("0,dagger,sup,1,") && paired[2].starts_with("3,dagger,sup,1,"));
    // The sweep's page links each experiment's own.
    let page = read(&dir.join("report.html"));
    assert!(page.contains("final.png"), "{page}");
    for sub in ["difficulty-00-0/report.html", "difficulty-01-3/report.html"] {
        assert!(page.contains(sub), "{page}");
        assert!(dir.join(sub).exists(), "{sub}");
    }
    // The planner's reference score on the same test stages, in the table and each sub-folder.
    assert!(stdout.contains("returned policy (95% CI)"), "{stdout}");
    for sub in ["difficulty-00-0", "difficulty-01-3"] {
        let expert = read(&dir.join(sub).join("expert.csv"));
        assert!(
            expert
                .lines()
                .nth(1)
                .unwrap()
                .starts_with("expert,0,0,0,distance,"),
            "{expert}"
        );
        assert!(expert.lines().nth(1).unwrap().ends_with(",2"), "{expert}");
    }
    let expert_rows = stdout.lines().filter(|l| l.contains(" expert ")).count();
    assert_eq!(expert_rows, 2, "{stdout}");
    // A finished cell's expert.csv cut to its header, or gone, is named, not left out.
    let expert = dir.join("difficulty-01-3/expert.csv");
    let kept = read(&expert);
    std::fs::write(&expert, kept.lines().next().unwrap().to_string() + "\n").unwrap();
    let err = refused(&["sweep", "merge", dir.to_str().unwrap()]);
    assert!(
        err.contains("expert.csv: 70 bytes where") && err.contains("expert.record recorded"),
        "{err}"
    );
    std::fs::remove_file(&expert).unwrap();
    let err = refused(&["sweep", "merge", dir.to_str().unwrap()]);
    assert!(
        err.contains("expert.csv: missing, though the run wrote it"),
        "{err}"
    );
    std::fs::write(&expert, &kept).unwrap();
    ok(&dagger_lab(&["sweep", "merge", dir.to_str().unwrap()]));
    assert_eq!(read(&dir.join("results.csv")), results);
    // Two cells' folders swapped by hand: each holds the other's run, and the merge says so.
    let (zero, three) = (dir.join("difficulty-00-0"), dir.join("difficulty-01-3"));
    let aside = dir.join("aside");
    std::fs::rename(&zero, &aside).unwrap();
    std::fs::rename(&three, &zero).unwrap();
    std::fs::rename(&aside, &three).unwrap();
    let err = refused(&["sweep", "merge", dir.to_str().unwrap()]);
    assert!(
        err.contains("made with other settings than its cell's in the plan"),
        "{err}"
    );
    std::fs::rename(&zero, &aside).unwrap();
    std::fs::rename(&three, &zero).unwrap();
    std::fs::rename(&aside, &three).unwrap();
    ok(&dagger_lab(&["sweep", "merge", dir.to_str().unwrap()]));
    let plan: serde_json::Value = serde_json::from_str(&read(&dir.join("plan.json"))).unwrap();
    assert_eq!(plan["points"], serde_json::json!(["0", "3"]));
    assert_eq!(plan["cells"][1]["config"]["difficulty"], 3);
    let err = refused(&[
        "sweep",
        "mario",
        "--difficulties",
        "0-12",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        err.contains("difficulty 12 is above the highest, 10"),
        "{err}"
    );
    let err = refused(&[
        "sweep",
        "mario",
        "--difficulty",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(err.contains("takes --difficulties"), "{err}");
}

#[test]
fn the_expert_writes_its_csv_and_names_bad_level_files() {
    let dir = out_dir("expert-mario");
    let stdout = ok(&dagger_lab(&[
        "expert",
        "mario",
        "--difficulty",
        "0,4",
        "--stages",
        "1",
        "--budget",
        "1000",
        "--out",
        dir.to_str().unwrap(),
    ]));
    assert!(stdout.contains("win rate"), "{stdout}");
    let csv = read(&dir.join("expert.csv"));
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "seed,difficulty,outcome,distance,stage_length,frames,ms_per_decision,nodes,level,ending,total_ms"
    );
    assert_eq!(lines.len(), 3);
    // The default: the framework's game on the 2009 competition's stages, won to the exit.
    let cells: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(&cells[..3], ["1", "0", "win"], "{}", lines[1]);
    assert_eq!(
        cells[3].parse::<f64>().unwrap(),
        cells[4].parse::<f64>().unwrap()
    );
    let level = format!("{}/levels/gaps-and-pipes.txt", env!("CARGO_MANIFEST_DIR"));
    let again = [
        "expert",
        "mario",
        "--level",
        &level,
        "--budget",
        "1000",
        "--out",
        dir.to_str().unwrap(),
    ];
    // A folder with files in it is refused (a run's expert.csv is its own), and kept as it was.
    let err = refused(&again);
    assert!(
        err.contains("is not empty (expert.csv)") && err.contains("--overwrite"),
        "{err}"
    );
    assert_eq!(read(&dir.join("expert.csv")), csv);
    let run = out_dir("expert-into-a-run");
    std::fs::create_dir_all(&run).unwrap();
    std::fs::write(run.join("config.toml"), "").unwrap();
    let mut into_run = again.to_vec();
    *into_run.last_mut().unwrap() = run.to_str().unwrap();
    let err = refused(&into_run);
    assert!(err.contains("is not empty (config.toml)"), "{err}");
    assert!(!run.join("expert.csv").exists());
    let stdout = ok(&dagger_lab(&[&again[..], &["--overwrite"]].concat()));
    assert!(stdout.contains("(1/1)"), "{stdout}");

    // The Mario AI Framework's sample levels, a folder of them, and a pattern.
    let samples = format!("{}/../shared/data/marioai", env!("CARGO_MANIFEST_DIR"));
    let stdout = ok(&dagger_lab(&[
        "expert",
        "mario",
        "--levels",
        &samples,
        "--budget",
        "300",
        "--time-limit",
        "5",
        "--out",
        dir.to_str().unwrap(),
        "--overwrite",
    ]));
    assert!(
        stdout.contains("(0/5)") || stdout.contains("/5)"),
        "{stdout}"
    );
    let csv = read(&dir.join("expert.csv"));
    for file in [
        "ge-lvl-1.txt",
        "notch-lvl-1.txt",
        "notch-lvl-2.txt",
        "notchParamRand-lvl-1.txt",
        "patternCount-lvl-1.txt",
    ] {
        assert!(csv.contains(&format!(",{file},")), "{file} in {csv}");
    }
    let pattern = format!("{samples}/notch-*.txt");
    let stdout = ok(&dagger_lab(&[
        "expert",
        "mario",
        "--levels-glob",
        &pattern,
        "--budget",
        "300",
        "--time-limit",
        "5",
        "--out",
        dir.to_str().unwrap(),
        "--overwrite",
    ]));
    assert!(stdout.contains("/2)"), "{stdout}");
    // A malformed file in a folder is named with its line and column.
    let bad = out_dir("expert-bad-levels");
    std::fs::create_dir_all(bad.join("mine")).unwrap();
    let sample = std::fs::read_to_string(format!("{samples}/notch-lvl-1.txt")).unwrap();
    let broken = sample.replacen("----", "--z-", 1);
    std::fs::write(bad.join("mine/broken.txt"), broken).unwrap();
    std::fs::write(bad.join("good.txt"), &sample).unwrap();
    let args = |extra: &[&str]| {
        let mut a = vec![
            "expert".to_string(),
            "mario".into(),
            "--levels".into(),
            bad.display().to_string(),
            "--budget".into(),
            "300".into(),
            "--time-limit".into(),
            "3".into(),
            "--out".into(),
            bad.join("out").display().to_string(),
        ];
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let a = args(&[]);
    let err = refused(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(
        err.contains("mine/broken.txt:1:3: unknown cell `z`") && err.contains("--skip-unreadable"),
        "{err}"
    );
    let a = args(&["--skip-unreadable"]);
    let stdout = ok(&dagger_lab(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    assert!(stdout.contains("/1)"), "{stdout}");
}

#[test]
fn bench_planner_times_generated_stages_and_level_files() {
    let samples = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/marioai");
    let stdout = ok(&dagger_lab(&[
        "bench",
        "planner",
        "--difficulty",
        "0,10",
        "--stages",
        "1",
        "--levels",
        samples,
        "--time-limit",
        "5",
    ]));
    for row in [
        "ours, difficulty 0 (2009 stages)",
        "ours, difficulty 10 (2009 stages)",
    ] {
        let line = stdout
            .lines()
            .find(|l| l.contains(row))
            .unwrap_or_else(|| panic!("{stdout}"));
        // From the right: children a decision, ms a game second, largest and median ms a
        // decision, mean distance, wins.
        let cells: Vec<&str> = line.split_whitespace().rev().take(6).collect();
        assert_eq!(cells[5], "1/1", "{line}");
        for number in &cells[..5] {
            assert!(number.parse::<f64>().unwrap() > 0.0, "{line}");
        }
    }
    let files = stdout
        .lines()
        .find(|l| l.contains("shared/data/marioai"))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(files.contains("/5 "), "the five sample files: {files}");
    // The Java side needs a checkout of the framework; a wrong folder is named.
    let err = refused(&[
        "bench",
        "planner",
        "--stages",
        "1",
        "--difficulty",
        "0",
        "--levels",
        samples,
        "--java",
        samples,
    ]);
    assert!(
        err.contains("src/engine not found: --java takes a checkout of amidos2006"),
        "{err}"
    );
}

#[test]
fn sweep_kart_adds_the_track_column() {
    let dir = out_dir("sweep-kart");
    let stdout = ok(&dagger_lab(&[
        "sweep",
        "kart",
        "--tracks",
        "oval,kidney",
        "--algos",
        "dagger",
        "--iterations",
        "2",
        "--eval-laps",
        "2",
        "--validation-laps",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]));
    assert!(stdout.contains("track"), "{stdout}");
    let results = read(&dir.join("results.csv"));
    let lines: Vec<&str> = results.lines().collect();
    assert_eq!(
        lines[0],
        "track,algo,iteration,data_points,expert_labels,metric,mean,ci_low,ci_high,n"
    );
    assert_eq!(lines.len(), 1 + 2 * 2);
    assert!(lines[1].starts_with("oval,dagger,1,"), "{}", lines[1]);
    assert!(lines[4].starts_with("kidney,dagger,2,"), "{}", lines[4]);
    assert!(is_png(&dir.join("final.png")));
    assert!(read(&dir.join("track-01-kidney").join("config.toml")).contains("track = \"kidney\""));
    // Interrupted in the second track's run: the sweep resumes to the same results.
    std::fs::remove_file(dir.join("track-01-kidney/checkpoints/dagger.selected")).unwrap();
    std::fs::remove_file(dir.join("cells/1.finished")).unwrap();
    let resumed = dagger_lab(&["sweep", "kart", "--resume", dir.to_str().unwrap()]);
    ok(&resumed);
    let stderr = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        stderr.contains("cell 0 (track oval): finished before"),
        "{stderr}"
    );
    assert!(stderr.contains("cell 1 (track kidney): "), "{stderr}");
    assert_eq!(results, read(&dir.join("results.csv")));
    let err = refused(&[
        "sweep",
        "kart",
        "--resume",
        dir.to_str().unwrap(),
        "--tracks",
        "oval",
    ]);
    assert!(err.contains("--resume takes every setting"), "{err}");
}

/// Every file a run writes but its timings (`report.html`, `timings.csv` and `.json` say where the time went), as
/// bytes, by name.
fn run_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.is_file()
                && !p.ends_with("report.html")
                && !p.ends_with("timings.csv")
                && !p.ends_with("timings.json")
        })
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect();
    files.sort();
    files
}

/// The determinism contract, kept by every task at 1, 2 and 3 threads: the kart once broke it
/// (faer's Cholesky factorisation split its sums by the thread count).
#[test]
fn kart_mario_and_the_human_demonstrator_are_byte_identical_at_1_2_and_3_threads() {
    let runs: [(&str, Vec<&str>); 6] = [
        ("mario", [&["mario"][..], &SMALL_MARIO[..]].concat()),
        (
            "kart",
            vec![
                "kart",
                "--algos",
                "smile:0.1,dagger",
                "--iterations",
                "3",
                "--track",
                "oval",
                "--eval-laps",
                "2",
                "--validation-laps",
                "1",
            ],
        ),
        // The Mario AI Framework's game on the 2009 stages (the default), over two training
        // seeds (the pooled files).
        (
            "mario-seeds",
            [&["mario"][..], &SMALL_MARIO[..], &["--seeds", "2"]].concat(),
        ),
        // The human-like demonstrator: its noise is drawn per episode and decision, and its
        // reaction time reads the karts the state keeps.
        (
            "kart-human",
            [
                &["kart"][..],
                &SMALL_KART[..],
                &["--expert", "human", "--human-delay", "1"],
            ]
            .concat(),
        ),
        // The gated trainers: the ensemble's members are fitted in parallel, and the
        // takeover gate asks the expert mid roll-out (on its aim, for the noisy driver).
        (
            "kart-gated",
            [
                &["kart", "--algos", "hg-dagger,ensemble-dagger"][..],
                &SMALL_KART[2..],
                &["--expert", "human"],
            ]
            .concat(),
        ),
        (
            "mario-gated",
            [
                &["mario", "--algos", "hg-dagger,ensemble-dagger:0.5"][..],
                &SMALL_MARIO[2..],
            ]
            .concat(),
        ),
    ];
    for (task, args) in runs {
        let files = |threads: &str| {
            let dir = out_dir(&format!("{task}-threads-{threads}"));
            let mut all = vec!["--threads", threads];
            all.extend(&args);
            all.extend(["--out", dir.to_str().unwrap()]);
            ok(&dagger_lab(&all));
            run_files(&dir)
        };
        let one = files("1");
        assert!(one.iter().any(|(name, _)| name == "results.csv"));
        for threads in ["2", "3"] {
            let other = files(threads);
            assert_eq!(
                one.iter().map(|f| &f.0).collect::<Vec<_>>(),
                other.iter().map(|f| &f.0).collect::<Vec<_>>(),
                "{task}: the same files"
            );
            for ((name, a), (_, b)) in one.iter().zip(&other) {
                assert!(a == b, "{task}: {name} differs at {threads} threads");
            }
        }
    }
}

#[test]
fn a_planned_sweep_names_its_unfinished_cells_and_refuses_bad_plans() {
    let dir = out_dir("sweep-planned");
    let d = dir.to_str().unwrap();
    let mut args = vec!["sweep", "mario", "--difficulties", "0,2", "--plan", d];
    args.extend(SMALL_MARIO);
    let stdout = ok(&dagger_lab(&args));
    assert!(stdout.contains("sbatch"), "{stdout}");
    let script = read(&dir.join("sweep.sbatch"));
    assert!(script.contains("#SBATCH --array=0-1\n"), "{script}");
    assert!(script.contains("sweep run-cell"), "{script}");
    let err = refused(&["sweep", "merge", d]);
    assert!(
        err.contains("2 of 2 cells have not finished")
            && err.contains("cell 0 (difficulty-00-0): not started"),
        "{err}"
    );
    let err = refused(&["sweep", "run-cell", d, "2"]);
    assert!(
        err.contains("no cell 2 (it has 2, numbered 0 to 1)"),
        "{err}"
    );
    // A cell whose settings were broken by hand fails, and the merge says so.
    let plan_path = dir.join("plan.json");
    let good = read(&plan_path);
    let mut plan: serde_json::Value = serde_json::from_str(&good).unwrap();
    plan["cells"][1]["config"]["eval_stages"] = serde_json::json!(0);
    std::fs::write(&plan_path, serde_json::to_string(&plan).unwrap()).unwrap();
    ok(&dagger_lab(&["sweep", "run-cell", d, "0"]));
    // A finished cell whose folder was damaged since runs again rather than being skipped (the
    // merge would refuse it), and comes out as it was.
    let rows = dir.join("difficulty-00-0/checkpoints/sup.csv");
    let whole = read(&rows);
    std::fs::write(&rows, &whole[..whole.len() / 2]).unwrap();
    let again = dagger_lab(&["sweep", "run-cell", d, "0"]);
    ok(&again);
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(
        stderr.contains("sup.csv") && stderr.contains("running it again"),
        "{stderr}"
    );
    assert_eq!(read(&rows), whole);
    let again = dagger_lab(&["sweep", "run-cell", d, "0"]);
    assert!(String::from_utf8_lossy(&again.stderr).contains("finished before"));
    let err = refused(&["sweep", "run-cell", d, "1"]);
    assert!(err.contains("cell 1 (difficulty 2) failed"), "{err}");
    let err = refused(&["sweep", "merge", d]);
    assert!(
        err.contains("1 of 2 cells have not finished")
            && err.contains("cell 1 (difficulty-01-2): failed:")
            && err.contains("eval_stages"),
        "{err}"
    );
    // A plan typed right but wrong as a whole is refused by run-cell and merge alike.
    let edited = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut plan: serde_json::Value = serde_json::from_str(&good).unwrap();
        edit(&mut plan);
        std::fs::write(&plan_path, serde_json::to_string(&plan).unwrap()).unwrap();
        let merged = refused(&["sweep", "merge", d]);
        let ran = refused(&["sweep", "run-cell", d, "0"]);
        assert!(ran.contains("plan.json: "), "{ran}");
        merged
    };
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(Edit, &str)> = vec![
        (
            Box::new(|p| p["cells"][0]["folder"] = serde_json::json!("../../x")),
            "cell 0: folder \"../../x\" is not a plain name",
        ),
        (
            Box::new(|p| p["cells"][0]["folder"] = serde_json::json!("/abs")),
            "is not a plain name",
        ),
        (
            Box::new(|p| p["cells"][1]["folder"] = serde_json::json!(".")),
            "cell 1: folder \".\" is not a plain name",
        ),
        (
            Box::new(|p| p["cells"][1]["folder"] = p["cells"][0]["folder"].clone()),
            "is not the cell's own",
        ),
        (
            Box::new(|p| p["seeds"] = serde_json::json!(0)),
            "seeds is 0, not 1 to",
        ),
        (
            Box::new(|p| p["cells"][1]["point_index"] = serde_json::json!(99)),
            "cell 1: point \"2\" at point_index 99 is not in points",
        ),
        (
            Box::new(|p| p["points"] = serde_json::json!(["0"])),
            "2 cells, where 1 points of 1 seeds make 1",
        ),
        (
            Box::new(|p| {
                let first = p["cells"][0].clone();
                p["cells"][1] = first;
                p["cells"][1]["folder"] = serde_json::json!("other");
            }),
            "cell 1: a cell for point \"0\" and seed 1, where cell 1 is for point \"2\" and seed 1",
        ),
        (
            Box::new(|p| p["cells"][1]["config"]["difficulty"] = serde_json::json!(5)),
            "cell 1: its config's difficulty is not its point, \"2\"",
        ),
        (
            Box::new(|p| {
                p["points"][1] = serde_json::json!("02");
                p["cells"][1]["point"] = serde_json::json!("02");
            }),
            "points: \"02\" is not one value as --difficulties writes it (2)",
        ),
        (
            Box::new(|p| p["column"] = serde_json::json!("seed")),
            "column is \"seed\", where a mario sweep's is one of \"difficulty\", \"gravity\"",
        ),
        (
            Box::new(|p| p["cells"].as_array_mut().unwrap().swap(0, 1)),
            "cell 0: a cell for point \"2\" and seed 1, where cell 0 is for point \"0\"",
        ),
        // The base is checked whole too, as a configuration file is.
        (
            Box::new(|p| p["base"]["iterations"] = serde_json::json!(0)),
            "plan.json: base: field `iterations` must be",
        ),
        (
            Box::new(|p| p["base"]["algos"] = serde_json::json!(["nosuch"])),
            "plan.json: base: field `algos`, entry 1",
        ),
        (
            Box::new(|p| p["base"]["time_limit"] = serde_json::json!(0)),
            "plan.json: base: field `time_limit`",
        ),
    ];
    for (edit, expected) in cases {
        let err = edited(&*edit);
        assert!(err.contains(expected), "{expected}: {err}");
    }
    assert!(!dir.join("../../x").exists() && !Path::new("/abs").exists());
    // A finished cell whose settings were edited since no longer counts as finished.
    let mut plan: serde_json::Value = serde_json::from_str(&good).unwrap();
    plan["cells"][0]["config"]["eval_stages"] = serde_json::json!(3);
    std::fs::write(&plan_path, serde_json::to_string(&plan).unwrap()).unwrap();
    let err = refused(&["sweep", "merge", d]);
    assert!(
        err.contains("cell 0 (difficulty-00-0): finished with other settings"),
        "{err}"
    );
    // So does one whose mark lost its fingerprint.
    std::fs::write(&plan_path, &good).unwrap();
    let mark = dir.join("cells/0.finished");
    let full = read(&mark);
    std::fs::write(&mark, format!("{}\n", full.lines().next().unwrap())).unwrap();
    let err = refused(&["sweep", "merge", d]);
    assert!(
        err.contains("cell 0 (difficulty-00-0): finished with other settings"),
        "{err}"
    );
    std::fs::write(&mark, full).unwrap();
    // Malformed plans name the file and the place.
    std::fs::write(
        &plan_path,
        good.replace("\"seeds\": 1", "\"seeds\": \"one\""),
    )
    .unwrap();
    let err = refused(&["sweep", "merge", d]);
    assert!(
        err.contains("plan.json: not a mario plan") && err.contains("line"),
        "{err}"
    );
    std::fs::write(
        &plan_path,
        good.replace("\"lab_version\": \"", "\"lab_version\": \"9"),
    )
    .unwrap();
    let err = refused(&["sweep", "run-cell", d, "0"]);
    assert!(
        err.contains("plan the sweep again with this version"),
        "{err}"
    );
    let err = refused(&["sweep", "merge", dir.join("nowhere").to_str().unwrap()]);
    assert!(err.contains("is this a sweep's folder?"), "{err}");
    // The SLURM options only go into a plan's script, and cannot break it.
    let err = refused(&["sweep", "mario", "--slurm-mem", "4G", "--out", d]);
    assert!(err.contains("go with --plan"), "{err}");
    let other = out_dir("sweep-planned-bad");
    for (time, expected) in [
        ("1:00 --x", "--slurm-time"),
        ("banana", "not a SLURM time limit"),
    ] {
        let o = other.to_str().unwrap();
        let err = refused(&["sweep", "mario", "--plan", o, "--slurm-time", time]);
        assert!(err.contains(expected), "{time}: {err}");
    }
    assert!(!other.join("plan.json").exists() && !other.join("sweep.sbatch").exists());
}

#[test]
fn a_sweep_refuses_repeated_points_and_an_axis_that_does_nothing() {
    let dir = out_dir("sweep-refused");
    let d = dir.to_str().unwrap();
    let sweep = |extra: &[&str]| {
        let mut args = vec!["sweep", "mario", "--out", d];
        args.extend(extra);
        args.extend(SMALL_MARIO);
        refused(&args)
    };
    let err = sweep(&["--difficulties", "0,2,0"]);
    assert!(
        err.contains("--difficulties: `0` is given twice (each value runs once)"),
        "{err}"
    );
    let err = sweep(&["--difficulties", "0-2,1"]);
    assert!(err.contains("`1` is given twice"), "{err}");
    // Over level files the difficulty changes nothing: the rows would be one run, relabelled.
    let level = concat!(env!("CARGO_MANIFEST_DIR"), "/levels/flat-run.txt");
    let err = sweep(&["--difficulties", "0,1", "--level", level]);
    assert!(
        err.contains("--difficulties: the difficulty does nothing to this run (--level plays"),
        "{err}"
    );
    let samples = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/marioai");
    let err = sweep(&["--levels", samples]);
    assert!(
        err.contains("the difficulty does nothing to this run (--levels plays"),
        "{err}"
    );
    // Nothing was started or written.
    assert!(!dir.join("plan.json").exists());
}

#[test]
fn mario_trains_and_tests_on_a_folder_of_level_files_split_by_the_seed() {
    let levels = out_dir("mario-levels-folder");
    std::fs::create_dir_all(levels.join("more")).unwrap();
    let samples = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/marioai");
    for (k, entry) in std::fs::read_dir(&samples).unwrap().enumerate() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|x| x == "txt") {
            let to = if k % 2 == 0 {
                levels.join("more")
            } else {
                levels.clone()
            };
            std::fs::copy(&path, to.join(path.file_name().unwrap())).unwrap();
        }
    }
    let dir = out_dir("mario-levels");
    let run = || {
        small_mario(
            &dir,
            &[
                "--levels",
                levels.to_str().unwrap(),
                "--time-limit",
                "5",
                "--diagnostic-stages",
                "0",
            ],
        )
    };
    let stdout = ok(&run());
    assert!(
        stdout.contains("distance travelled on 2 test stages"),
        "{stdout}"
    );
    let config = read(&dir.join("config.toml"));
    assert!(config.contains("[level_split]"), "{config}");
    let split: toml::Value = toml::from_str(&config).unwrap();
    let count = |k: &str| split["level_split"][k].as_array().unwrap().len();
    assert_eq!(
        (count("train"), count("validation"), count("test")),
        (2, 1, 2)
    );
    // A changed file is refused on resume.
    let test_file = split["level_split"]["test"][0]
        .as_str()
        .unwrap()
        .to_string();
    let text = read(std::path::Path::new(&test_file));
    std::fs::write(&test_file, text.replacen('-', "X", 1)).unwrap();
    let err = refused(&["mario", "--resume", dir.to_str().unwrap()]);
    assert!(err.contains("has changed since the run started"), "{err}");
    // Too few files for a split.
    let two = out_dir("mario-levels-two");
    std::fs::create_dir_all(&two).unwrap();
    for name in ["a.txt", "b.txt", "c.txt"] {
        std::fs::write(two.join(name), &text).unwrap();
    }
    let err = refused(&[
        "mario",
        "--levels",
        two.to_str().unwrap(),
        "--out",
        dir.join("other").to_str().unwrap(),
    ]);
    assert!(
        err.contains("3 level files, and a split needs 4 at least (2 test files"),
        "{err}"
    );
    // More test files than the test count: the headline says the set was cut.
    let many = out_dir("mario-levels-many");
    std::fs::create_dir_all(&many).unwrap();
    for k in 0..15 {
        std::fs::write(many.join(format!("{k}.txt")), &text).unwrap();
    }
    let stdout = ok(&small_mario(
        &dir.join("many"),
        &[
            "--levels",
            many.to_str().unwrap(),
            "--time-limit",
            "3",
            "--diagnostic-stages",
            "0",
            "--algos",
            "sup",
            "--eval-stages",
            "2",
        ],
    ));
    assert!(
        stdout.contains("on 2 test stages (of the 3 in the test split: the test count is 2)"),
        "{stdout}"
    );
}

/// `--seeds N`: a run per training seed, all on the same test stages; the pooled results
/// keep every seed's rows and add the mean over seeds; the paired comparisons are per seed,
/// pooled and across seeds; seed 1's run is the plain run with seed 1; a run cut short resumes
/// to the same files.
#[test]
fn mario_over_seeds_pools_the_runs_and_pairs_them_on_the_same_test_stages() {
    let dir = out_dir("mario-seeds");
    let stdout = mario(&dir, &["--seeds", "2"]);
    assert!(stdout.contains("paired differences with sup"), "{stdout}");
    let results = read(&dir.join("results.csv"));
    let lines: Vec<&str> = results.lines().collect();
    assert_eq!(
        lines[0],
        "seed,algo,iteration,data_points,expert_labels,metric,mean,ci_low,ci_high,n,returned"
    );
    // 2 seeds x 2 algorithms x 2 iterations, the means of each iteration and of the returned
    // policies.
    assert_eq!(lines.len(), 1 + 8 + 4 + 2, "{results}");
    for seed in ["1", "2"] {
        assert_eq!(
            lines
                .iter()
                .filter(|l| l.starts_with(&format!("{seed},")))
                .count(),
            4
        );
    }
    let returned_mean = lines
        .iter()
        .find(|l| l.starts_with("mean,dagger,0,"))
        .expect("the returned policies' mean");
    assert!(returned_mean.ends_with(",2,true"), "{returned_mean}");
    let paired = read(&dir.join("paired.csv"));
    let seeds: Vec<&str> = paired
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap())
        .collect();
    assert_eq!(seeds, ["1", "2", "pooled", "across seeds"], "{paired}");
    assert!(is_png(&dir.join("curves.png")));

    // Seed 1's run is the plain run with seed 1: the same test stages, the same files.
    let plain = out_dir("mario-seeds-plain");
    mario(&plain, &["--seed", "1"]);
    for file in ["results.csv", "paired.csv", "outcomes.csv"] {
        assert_eq!(
            read(&plain.join(file)),
            read(&dir.join("seed-1").join(file)),
            "{file}"
        );
    }
    // The test stages are the same for both seeds: the planner's reference is too.
    assert_eq!(
        read(&dir.join("seed-1/expert.csv")),
        read(&dir.join("seed-2/expert.csv"))
    );

    // Cut short in seed 2's second algorithm: the resumed run writes the same files.
    let before = run_files(&dir);
    for cut in ["seed-2/checkpoints/dagger.csv", "results.csv", "paired.csv"] {
        std::fs::remove_file(dir.join(cut)).unwrap();
    }
    ok(&dagger_lab(&["mario", "--resume", dir.to_str().unwrap()]));
    assert_eq!(run_files(&dir), before);

    // Resuming takes the number of seeds from the folder; --seeds with --resume is refused.
    let stderr = refused(&["mario", "--resume", dir.to_str().unwrap(), "--seeds", "3"]);
    assert!(stderr.contains("--seeds"), "{stderr}");
}

#[test]
fn kart_over_seeds_pools_the_runs() {
    let dir = out_dir("kart-seeds");
    let mut args = vec!["kart"];
    args.extend(SMALL_KART);
    args.extend(["--seeds", "2", "--out", dir.to_str().unwrap()]);
    ok(&dagger_lab(&args));
    let results = read(&dir.join("results.csv"));
    assert!(
        results.lines().any(|l| l.starts_with("mean,dagger,2,")),
        "{results}"
    );
    assert!(read(&dir.join("paired.csv")).contains("dagger,sup,across seeds,"));
    for seed in ["seed-1", "seed-2"] {
        assert!(dir.join(seed).join("policy-dagger.json").exists());
    }
}

#[test]
fn seeds_that_would_wrap_past_the_largest_are_refused_naming_the_flags() {
    for command in [&["mario"][..], &["sweep", "mario", "--difficulties", "0,1"]] {
        let dir = out_dir("seeds-wrap");
        let err = refused(
            &[
                command,
                &[
                    "--seed",
                    "18446744073709551615",
                    "--seeds",
                    "3",
                    "--out",
                    dir.to_str().unwrap(),
                ],
            ]
            .concat(),
        );
        assert!(
            err.contains("--seed 18446744073709551615 with --seeds 3")
                && err.contains("at most 18446744073709551613"),
            "{command:?}: {err}"
        );
        assert!(!dir.exists(), "nothing is written");
    }
    // The planner's stages, seeds S to S + stages - 1, likewise.
    let dir = out_dir("seeds-wrap-expert");
    let err = refused(&[
        "expert",
        "mario",
        "--seed",
        "18446744073709551615",
        "--stages",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        err.contains("--seed 18446744073709551615 with --stages 2")
            && err.contains("at most 18446744073709551614"),
        "{err}"
    );
    assert!(!dir.exists(), "nothing is written");
}
