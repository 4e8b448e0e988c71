//! End-to-end runs of the `dagger-lab` binary.

use std::path::Path;

mod common;
use common::{dagger_lab, ok, out_dir, refused};

#[test]
fn theory_writes_the_table_and_shows_both_slopes() {
    let dir = out_dir("theory");
    let stdout = ok(&dagger_lab(&[
        "theory",
        "--horizons",
        "10,20,40",
        "--epsilon",
        "0.004",
        "--iterations",
        "5",
        "--episodes",
        "1000",
        "--test-episodes",
        "20000",
        "--out",
        dir.to_str().unwrap(),
    ]));
    let csv = std::fs::read_to_string(dir.join("theory.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("algo,horizon,epsilon,mistakes_mean,ci_low,ci_high")
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 6);
    for algo in ["sup", "dagger"] {
        let ys: Vec<f64> = rows
            .iter()
            .filter(|r| r[0] == algo)
            .map(|r| r[3].parse().unwrap())
            .collect();
        // Slope over a doubling of the horizon, twice: near 2 for sup, near 1 for DAgger.
        let slope = (ys[2] / ys[0]).log2() / 2.0;
        let want = if algo == "sup" { 1.75..2.1 } else { 0.85..1.15 };
        assert!(want.contains(&slope), "{algo} slope {slope} from {ys:?}");
        for r in rows.iter().filter(|r| r[0] == algo) {
            let (mean, low, high): (f64, f64, f64) = (
                r[3].parse().unwrap(),
                r[4].parse().unwrap(),
                r[5].parse().unwrap(),
            );
            assert!(low <= mean && mean <= high);
        }
    }
    assert!(stdout.contains("log-log slope"), "{stdout}");
}

fn chain_results(threads: &str, name: &str) -> Vec<u8> {
    let dir = out_dir(name);
    ok(&dagger_lab(&[
        "--threads",
        threads,
        "chain",
        "--horizon",
        "20",
        "--iterations",
        "3",
        "--points",
        "3000",
        "--test-episodes",
        "500",
        "--seed",
        "9",
        "--out",
        dir.to_str().unwrap(),
    ]));
    let png = std::fs::read(dir.join("curves.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG", "curves.png is a PNG");
    std::fs::read(dir.join("results.csv")).unwrap()
}

/// The gated trainers on the chain, at 1, 2 and 3 threads: the same files, and fewer labels
/// than DAgger's from the second iteration on.
#[test]
fn gated_trainers_are_byte_identical_at_1_2_and_3_threads_and_ask_for_fewer_labels() {
    let run = |threads: &str| {
        let dir = out_dir(&format!("chain-gated-{threads}"));
        ok(&dagger_lab(&[
            "--threads",
            threads,
            "chain",
            "--algos",
            "dagger,hg-dagger,ensemble-dagger",
            "--iterations",
            "3",
            "--points",
            "2000",
            "--test-episodes",
            "300",
            "--out",
            dir.to_str().unwrap(),
        ]));
        std::fs::read_to_string(dir.join("results.csv")).unwrap()
    };
    let one = run("1");
    assert_eq!(one, run("2"), "1 vs 2 threads");
    assert_eq!(one, run("3"), "1 vs 3 threads");
    let labels = |algo: &str| -> Vec<usize> {
        one.lines()
            .filter(|l| l.split(',').next() == Some(algo))
            .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
            .collect()
    };
    assert_eq!(labels("dagger"), [2000, 4000, 6000]);
    for gated in ["hg-dagger", "ensemble-dagger"] {
        let got = labels(gated);
        assert_eq!(got[0], 2000, "{gated}: the first iteration is DAgger's");
        assert!(got[2] < 6000 && got[2] > got[0], "{gated}: {got:?}");
    }
}

#[test]
fn chain_results_are_byte_identical_across_runs_and_thread_counts() {
    let one = chain_results("1", "chain-1");
    assert_eq!(one, chain_results("2", "chain-2"), "1 vs 2 threads");
    assert_eq!(one, chain_results("1", "chain-1-again"), "same run twice");
    let text = String::from_utf8(one).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("algo,iteration,data_points,expert_labels,metric,mean,ci_low,ci_high,n")
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 7 * 3, "seven algorithms, three iterations");
    for algo in [
        "sup",
        "dagger",
        "dagger:0.5",
        "smile:0.1",
        "searn:0.4",
        "searn:1",
        "forward",
    ] {
        assert!(
            rows.iter().any(|r| r.starts_with(&format!("{algo},3,"))),
            "{algo} missing"
        );
    }
    assert!(
        rows[0].starts_with("sup,1,3000,3000,mistakes,"),
        "{}",
        rows[0]
    );
    assert!(
        rows[2].starts_with("sup,3,9000,9000,mistakes,"),
        "{}",
        rows[2]
    );
}

#[test]
fn out_of_range_parameters_name_the_flag() {
    let dir = out_dir("refused");
    let out = dir.to_str().unwrap();
    let err = refused(&["chain", "--algos", "dagger:1.5", "--out", out]);
    assert!(
        err.contains("--algos") && err.contains("beta decay must be a number in [0, 1]"),
        "{err}"
    );
    let err = refused(&["chain", "--algos", "smile:0", "--out", out]);
    assert!(
        err.contains("--algos") && err.contains("alpha must be a number in (0, 1]"),
        "{err}"
    );
    let err = refused(&["chain", "--algos", "sup,daggr", "--out", out]);
    assert!(err.contains("unknown algorithm `daggr`"), "{err}");
    let err = refused(&["chain", "--iterations", "0", "--out", out]);
    assert!(err.contains("--iterations"), "{err}");
    let err = refused(&["theory", "--epsilon", "0.3", "--out", out]);
    assert!(
        err.contains("--epsilon") && err.contains("(0, 0.25)"),
        "{err}"
    );
    let err = refused(&["theory", "--horizons", "10,0", "--out", out]);
    assert!(err.contains("--horizons"), "{err}");
}

fn ocr_data() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/ocr/letter.data.gz");
    assert!(
        path.exists(),
        "{} is missing: the OCR tests need Taskar's letters there",
        path.display()
    );
    path.to_string_lossy().into_owned()
}

#[test]
fn ocr_writes_results_and_curves_on_a_short_run() {
    let dir = out_dir("ocr");
    let stdout = ok(&dagger_lab(&[
        "ocr",
        "--data",
        &ocr_data(),
        "--folds",
        "1",
        "--iterations",
        "2",
        "--algos",
        "none,sup,dagger",
        "--out",
        dir.to_str().unwrap(),
    ]));
    let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("algo,iteration,data_points,expert_labels,metric,mean,ci_low,ci_high,n")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 6);
    let accuracy = |algo: &str, it: &str| -> f64 {
        rows.iter()
            .find(|r| r[0] == algo && r[1] == it)
            .map(|r| r[5].parse().unwrap())
            .unwrap()
    };
    for r in &rows {
        assert_eq!(
            r[3], r[2],
            "every letter of the training split is an expert label"
        );
        assert_eq!(r[4], "char_accuracy");
        assert_eq!(r[8], "1", "one fold");
    }
    let page = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        page.contains("curves.png") && page.contains("accuracy"),
        "{page}"
    );
    // Fold 0 trains on the other nine folds' letters: 52,152 less fold 0's.
    let train_letters: usize = rows[0][2].parse().unwrap();
    assert!((45_000..48_000).contains(&train_letters), "{train_letters}");
    assert!(
        rows.iter()
            .find(|r| r[0] == "dagger" && r[1] == "2")
            .map(|r| r[2].parse::<usize>().unwrap())
            == Some(2 * train_letters)
    );
    // The paper's ordering, on one fold: structure helps, DAgger helps more.
    let (none, sup, dagger) = (
        accuracy("none", "2"),
        accuracy("sup", "2"),
        accuracy("dagger", "2"),
    );
    assert!(
        none > 0.78 && sup > none && dagger > sup,
        "none {none}, sup {sup}, dagger {dagger}"
    );
    let png = std::fs::read(dir.join("curves.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert!(stdout.contains("dagger"), "{stdout}");
}

#[test]
fn ocr_refuses_bad_input_clearly() {
    let dir = out_dir("ocr-bad");
    let out = dir.to_str().unwrap();
    let err = refused(&["ocr", "--data", "/nonexistent/letter.data", "--out", out]);
    assert!(
        err.contains("/nonexistent/letter.data: cannot read"),
        "{err}"
    );
    let err = refused(&[
        "ocr",
        "--data",
        &ocr_data(),
        "--algos",
        "none,foo",
        "--out",
        out,
    ]);
    assert!(
        err.contains("--algos") && err.contains("unknown algorithm `foo`"),
        "{err}"
    );
    let err = refused(&["ocr", "--data", &ocr_data(), "--folds", "11", "--out", out]);
    assert!(err.contains("--folds"), "{err}");
    std::fs::create_dir_all(&dir).unwrap();
    let broken = dir.join("broken.data");
    std::fs::write(&broken, "1\ta\t-1\n").unwrap();
    let err = refused(&["ocr", "--data", broken.to_str().unwrap(), "--out", out]);
    assert!(
        err.contains("broken.data, line 1: 3 tab-separated columns"),
        "{err}"
    );
}

#[test]
fn kart_frames_and_bench_run_headless() {
    let dir = out_dir("kart-frames");
    let root = env!("CARGO_MANIFEST_DIR");
    let track = format!("{root}/tracks/oval.txt");
    let stdout = ok(&dagger_lab(&[
        "frames",
        "kart",
        "--track",
        &track,
        "--decisions",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]));
    assert!(
        stdout.contains("wrote 3 frames and episode.gif of oval"),
        "{stdout}"
    );
    let gif = std::fs::read(dir.join("episode.gif")).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");
    for k in 0..2 {
        let png = std::fs::read(dir.join(format!("frame-{k:04}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        // Width and height in the IHDR chunk.
        assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 800);
        assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 600);
    }
    let json = ok(&dagger_lab(&[
        "bench", "kart", "--json", "--frames", "10", "--track", &track,
    ]));
    let value: serde_json::Value = serde_json::from_str(json.trim()).unwrap();
    assert!(value["render_800x600_fps"].as_f64().unwrap() > 0.0);
    assert!(value["features_fps"].as_f64().unwrap() > 0.0);
    assert!(!value["adapter"].as_str().unwrap().is_empty());
    let err = refused(&[
        "frames",
        "kart",
        "--track",
        &format!("{root}/README.md"),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        err.contains("README.md, line 1: the first line must be `dagger-lab track 1`"),
        "{err}"
    );
}
