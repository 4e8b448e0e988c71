//! The hostile suite's files: every kind of file the lab reads (replay inputs, levels in the
//! lab's format and the framework's, the Rapier game's stages, model files, configuration
//! files and run folders), each broken in a way of its own. Each is refused with a non-zero
//! exit and an error that names the file and its line or field; none panics; none leaves
//! anything written under a final name. (The person page's requests are in tests/person.rs.)

mod common;

use std::path::{Path, PathBuf};

use common::{dagger_lab, ok, out_dir, SMALL_KART};

/// What reads a case's file: the command, `{FILE}` and `{OUT}` standing for the file and a
/// fresh output path.
#[derive(Clone, Copy)]
enum Reader {
    ReplayInputs,
    LabLevel,
    FrameworkLevel,
    RapierStage,
    Policy,
    Config,
}

impl Reader {
    fn args(self, file: &str, out: &str) -> Vec<String> {
        let level = Path::new(env!("CARGO_MANIFEST_DIR")).join("levels/flat-run.txt");
        let level = level.to_str().unwrap();
        let args: Vec<&str> = match self {
            Reader::ReplayInputs => vec![
                "replay", "mario", "--level", level, "--inputs", file, "--out", out,
            ],
            Reader::LabLevel | Reader::FrameworkLevel => {
                vec!["expert", "mario", "--level", file, "--out", out]
            }
            Reader::RapierStage => vec![
                "expert", "mario", "--game", "rapier", "--level", file, "--out", out,
            ],
            Reader::Policy => vec![
                "frames",
                "kart",
                "--track",
                "oval",
                "--policy",
                file,
                "--decisions",
                "2",
                "--out",
                out,
            ],
            Reader::Config => vec!["mario", "--config", file, "--out", out],
        };
        args.into_iter().map(String::from).collect()
    }
}

/// Runs `args`, which must fail without a panic; returns its stderr.
fn refused_by(args: &[String]) -> String {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let output = dagger_lab(&args);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(!output.status.success(), "{args:?} should fail: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    stderr
}

/// Whether `error` names a place in `file`: its line (`:7:`, `line 7`), a field or a row.
fn names_a_place(error: &str, file: &str) -> bool {
    let after = error.split(file).skip(1).collect::<Vec<_>>().join(file);
    let line = after.starts_with(':') && after[1..].starts_with(|c: char| c.is_ascii_digit());
    line || after.contains("line ") || after.contains("field") || after.contains("row ")
}

/// The files the cases break: a Rapier stage and a framework level written by the lab, a
/// kart policy from a small run (whose folder the run-folder cases copy).
struct Originals {
    rapier_stage: String,
    framework_level: String,
    policy: String,
    run: PathBuf,
}

fn originals() -> Originals {
    let dir = out_dir("hostile-originals");
    std::fs::create_dir_all(&dir).unwrap();
    let stage = dir.join("stage.txt");
    ok(&dagger_lab(&[
        "level",
        "mario",
        "--game",
        "rapier",
        "--difficulty",
        "5",
        "--out",
        stage.to_str().unwrap(),
    ]));
    let framework = dir.join("framework.txt");
    ok(&dagger_lab(&[
        "level",
        "mario",
        "--format",
        "marioai",
        "--out",
        framework.to_str().unwrap(),
    ]));
    let run = dir.join("kart-run");
    let mut args = SMALL_KART.to_vec();
    args.insert(0, "kart");
    args.extend(["--out", run.to_str().unwrap()]);
    ok(&dagger_lab(&args));
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    Originals {
        rapier_stage: read(&stage),
        framework_level: read(&framework),
        policy: read(&run.join("policy-dagger.json")),
        run,
    }
}

/// `text` with its line `k` (from 1) replaced by `with`.
fn line_replaced(text: &str, k: usize, with: &str) -> String {
    let mut lines: Vec<&str> = text.lines().collect();
    lines[k - 1] = with;
    lines.join("\n") + "\n"
}

#[test]
fn bad_files_of_every_kind_are_refused_naming_the_file_and_place() {
    let o = originals();
    let lab =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("levels/flat-run.txt"))
            .unwrap();
    let stage_grid_line = o
        .rapier_stage
        .lines()
        .position(|l| l.trim() == "---")
        .map_or(3, |k| k + 2);
    let framework_width = o.framework_level.lines().next().unwrap().len();
    let policy = &o.policy;
    let config_base = "game = \"framework\"\ngenerator = \"comp2009\"\n";
    let cases: Vec<(&str, Reader, String)> = vec![
        // Replay inputs: four characters 0/1 a tick.
        (
            "inputs: a tick of three keys",
            Reader::ReplayInputs,
            "0100\n010\n".into(),
        ),
        (
            "inputs: a tick of five keys",
            Reader::ReplayInputs,
            "0100\n01000\n".into(),
        ),
        (
            "inputs: a key that is not 0 or 1",
            Reader::ReplayInputs,
            "0100\n0120\n".into(),
        ),
        (
            "inputs: a tab for a key",
            Reader::ReplayInputs,
            "0100\n01\t0\n".into(),
        ),
        (
            "inputs: binary bytes",
            Reader::ReplayInputs,
            "0100\n\u{1}\u{2}\u{3}\u{4}\n".into(),
        ),
        // The lab's level format.
        (
            "lab level: another version's header",
            Reader::LabLevel,
            line_replaced(&lab, 1, "dagger-lab level 2"),
        ),
        (
            "lab level: a Rapier stage's header",
            Reader::LabLevel,
            line_replaced(&lab, 1, "dagger-lab rapier stage 1"),
        ),
        (
            "lab level: an unknown cell",
            Reader::LabLevel,
            lab.replacen("..S", "..z", 1).replacen("S", ".", 1),
        ),
        (
            "lab level: no start",
            Reader::LabLevel,
            lab.replacen('S', ".", 1),
        ),
        (
            "lab level: a time of minus five",
            Reader::LabLevel,
            lab.replacen("time = 60", "time = -5", 1),
        ),
        (
            "lab level: a time that is a word",
            Reader::LabLevel,
            lab.replacen("time = 60", "time = soon", 1),
        ),
        (
            "lab level: an unknown key",
            Reader::LabLevel,
            lab.replacen("time = 60", "speed = 60", 1),
        ),
        (
            "lab level: a ragged row",
            Reader::LabLevel,
            lab.replacen("########################################\n", "#####\n", 1),
        ),
        (
            "lab level: no exit",
            Reader::LabLevel,
            lab.replace('|', "."),
        ),
        // The Mario AI Framework's format.
        (
            "framework level: a ragged row",
            Reader::FrameworkLevel,
            line_replaced(&o.framework_level, 3, "--"),
        ),
        (
            "framework level: an unknown character",
            Reader::FrameworkLevel,
            line_replaced(&o.framework_level, 2, &"~".repeat(framework_width)),
        ),
        (
            "framework level: the exit left of the start",
            Reader::FrameworkLevel,
            format!(
                "{}-F--M-----\n{}\n",
                "----------\n".repeat(14),
                "X".repeat(10)
            ),
        ),
        (
            "framework level: a row of another width further down",
            Reader::FrameworkLevel,
            format!("{}{}\n", o.framework_level, "-".repeat(framework_width + 3)),
        ),
        // The Rapier game's stages.
        (
            "rapier stage: another version's header",
            Reader::RapierStage,
            line_replaced(&o.rapier_stage, 1, "dagger-lab rapier stage 9"),
        ),
        (
            "rapier stage: a lab level's header",
            Reader::RapierStage,
            line_replaced(&o.rapier_stage, 1, "dagger-lab level 1"),
        ),
        (
            "rapier stage: an unknown object",
            Reader::RapierStage,
            o.rapier_stage.replacen("---", "trampoline 3 4\n---", 1),
        ),
        (
            "rapier stage: a grid row cut short",
            Reader::RapierStage,
            line_replaced(&o.rapier_stage, stage_grid_line, "#"),
        ),
        (
            "rapier stage: nothing but the header",
            Reader::RapierStage,
            "dagger-lab rapier stage 1\n".into(),
        ),
        // Model files.
        (
            "policy: not JSON",
            Reader::Policy,
            "this is not a model\n".into(),
        ),
        (
            "policy: cut in half",
            Reader::Policy,
            policy[..policy.len() / 2].into(),
        ),
        (
            "policy: another format",
            Reader::Policy,
            policy.replacen("dagger-lab policy", "another lab's policy", 1),
        ),
        (
            "policy: another version",
            Reader::Policy,
            policy.replacen("\"version\":1", "\"version\":99", 1),
        ),
        (
            "policy: a weight that is a word",
            Reader::Policy,
            policy.replacen(
                ['0', '1', '2', '3', '4', '5', '6', '7', '8', '9'],
                "\"w\"",
                1,
            ),
        ),
        ("policy: an empty object", Reader::Policy, "{}".into()),
        // Configuration files.
        (
            "config: an unknown field",
            Reader::Config,
            format!("{config_base}speed = 3\n"),
        ),
        (
            "config: a count that is text",
            Reader::Config,
            format!("{config_base}iterations = \"ten\"\n"),
        ),
        (
            "config: no iterations",
            Reader::Config,
            format!("{config_base}iterations = 0\n"),
        ),
        (
            "config: an unknown algorithm",
            Reader::Config,
            format!("{config_base}algos = [\"sup\", \"magic\"]\n"),
        ),
        (
            "config: the old platformer",
            Reader::Config,
            "game = \"ours\"\ngenerator = \"comp2009\"\n".into(),
        ),
        (
            "config: no game",
            Reader::Config,
            "generator = \"comp2009\"\niterations = 2\n".into(),
        ),
        (
            "config: a key twice",
            Reader::Config,
            format!("{config_base}points = 5\npoints = 6\n"),
        ),
        (
            "config: a string left open",
            Reader::Config,
            format!("{config_base}algos = [\"sup\n"),
        ),
        (
            "config: a difficulty past 10",
            Reader::Config,
            format!("{config_base}difficulty = 11\n"),
        ),
        (
            "config: a negative seed",
            Reader::Config,
            format!("{config_base}seed = -1\n"),
        ),
    ];
    let files = out_dir("hostile-files");
    std::fs::create_dir_all(&files).unwrap();
    for (k, (name, reader, content)) in cases.iter().enumerate() {
        let file = files.join(format!("case-{k:02}.txt"));
        std::fs::write(&file, content).unwrap();
        let out = files.join(format!("out-{k:02}"));
        let error = refused_by(&reader.args(file.to_str().unwrap(), out.to_str().unwrap()));
        let shown = format!("case-{k:02}.txt");
        assert!(
            names_a_place(&error, &shown),
            "{name}: the error names no place in {shown}: {error}"
        );
        assert!(!out.exists(), "{name}: {} was written", out.display());
    }
    // Run folders, their configuration damaged, resumed. (A damaged checkpoint is not
    // refused: the algorithm is trained again, to the same files; tests/guarantees.rs.)
    type Damage = Box<dyn Fn(&str) -> String>;
    let run_cases: Vec<(&str, &str, Damage)> = vec![
        (
            "run folder: config.toml cut short",
            "config.toml",
            Box::new(|t: &str| t.lines().take(3).collect::<Vec<_>>().join("\n")),
        ),
        (
            "run folder: config.toml of nonsense",
            "config.toml",
            Box::new(|_: &str| "iterations = [[[\n".into()),
        ),
        (
            "run folder: config.toml with a field it does not have",
            "config.toml",
            Box::new(|t: &str| format!("{t}speed = 3\n")),
        ),
        (
            "run folder: config.toml with no iterations",
            "config.toml",
            Box::new(|t: &str| t.replacen("iterations = 2", "iterations = 0", 1)),
        ),
    ];
    for (name, file, damage) in &run_cases {
        let dir = out_dir(&format!("hostile-run-{}", name.len()));
        common::write_files(&dir, &common::files_under(&o.run));
        let path = dir.join(file);
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, damage(&text)).unwrap();
        let error = refused_by(&["kart".into(), "--resume".into(), dir.display().to_string()]);
        let shown = Path::new(file).file_name().unwrap().to_str().unwrap();
        assert!(
            names_a_place(&error, shown),
            "{name}: the error names no place in {file}: {error}"
        );
        let partial = common::files_under(&dir)
            .into_iter()
            .filter(|(p, _)| p.ends_with(".partial"))
            .count();
        assert_eq!(partial, 0, "{name}: a half-written file was left");
    }
    assert!(
        cases.len() + run_cases.len() >= 30,
        "a suite of at least 30 files"
    );
}
