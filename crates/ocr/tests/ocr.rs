//! The loader on the real data and on broken files, and the sequence-labelling environment.

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use imitation::{Action, Env, EpisodeSpec, Expert, Features, Progress, Split};
use ocr::{data, OcrEnv, TrueLabel};

/// Taskar's letters, beside the checkout (never committed): `../shared/data/ocr/letter.data.gz`.
fn data_path() -> PathBuf {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/ocr/letter.data.gz");
    assert!(
        path.exists(),
        "{} is missing: the OCR tests need Taskar's letters there",
        path.display()
    );
    path
}

fn line(
    id: i64,
    letter: char,
    next: i64,
    word: i64,
    pos: i64,
    fold: i64,
    ones: &[usize],
) -> String {
    let mut pixels = vec!["0"; 128];
    ones.iter().for_each(|&p| pixels[p] = "1");
    format!(
        "{id}\t{letter}\t{next}\t{word}\t{pos}\t{fold}\t{}\n",
        pixels.join("\t")
    )
}

fn parse(text: &str) -> Result<data::Letters, data::OcrDataError> {
    data::parse(Cursor::new(text.as_bytes()), Path::new("test.data"))
}

#[test]
fn loads_the_whole_data_set() {
    let letters = ocr::load(&data_path()).unwrap();
    assert_eq!(letters.words.len(), 6_877);
    assert_eq!(letters.letter_count(), 52_152);
    let folds: std::collections::BTreeSet<u8> = letters.words.iter().map(|w| w.fold).collect();
    assert_eq!(folds.len(), 10);
    let lengths: Vec<usize> = letters.words.iter().map(|w| w.letters.len()).collect();
    assert_eq!(
        (lengths.iter().min(), lengths.iter().max()),
        (Some(&3), Some(&14))
    );
    // The first word of the file starts with an `o`.
    assert_eq!(letters.words[0].letters[0], b'o' - b'a');
}

#[test]
fn parses_words_and_pixels() {
    let text = line(1, 'c', 2, 1, 1, 3, &[0, 127])
        + &line(2, 'a', -1, 1, 2, 3, &[8])
        + &line(3, 'z', -1, 2, 1, 0, &[]);
    let letters = parse(&text).unwrap();
    assert_eq!(letters.words.len(), 2);
    assert_eq!(letters.words[0].letters, vec![2, 0]);
    assert_eq!(letters.words[0].images[0], 1 | 1 << 127);
    assert_eq!(letters.words[0].images[1], 1 << 8, "p_1_0 is bit 8");
    assert_eq!(letters.words[0].fold, 3);
    assert_eq!(letters.words[1].letters, vec![25]);
}

#[test]
fn malformed_lines_are_named_with_their_line_and_field() {
    let good = line(1, 'a', -1, 1, 1, 0, &[]);
    let err = |text: String| parse(&text).unwrap_err().to_string();
    let short = good.replacen("\t0\n", "\n", 1);
    assert!(
        err(good.clone() + &short).contains("line 2: 133 tab-separated columns, expected 134"),
        "{}",
        err(good.clone() + &short)
    );
    let e = err(good.clone() + &line(2, 'A', -1, 2, 1, 0, &[]));
    assert!(
        e.contains("test.data, line 2: field `letter` (column 2) is `A`"),
        "{e}"
    );
    let mut pixels = vec!["0"; 128];
    pixels[9] = "2";
    let e = err(format!("1\ta\t-1\t1\t1\t0\t{}\n", pixels.join("\t")));
    assert!(
        e.contains("line 1: pixel p_1_1 (column 16) is `2`, expected 0 or 1"),
        "{e}"
    );
    let e = err(line(1, 'a', -1, 1, 1, 12, &[]));
    assert!(e.contains("field `fold` (column 6) is 12"), "{e}");
    let e = err(line(1, 'a', 2, 1, 1, 0, &[]) + &line(5, 'b', -1, 1, 2, 0, &[]));
    assert!(
        e.contains("line 2: word 1 does not chain") && e.contains("next_id 2"),
        "{e}"
    );
    let e = err(line(1, 'a', 2, 1, 1, 0, &[]) + &line(2, 'b', -1, 1, 3, 0, &[]));
    assert!(
        e.contains("line 2: word 1 does not chain: expected word_id 1, position 2"),
        "{e}"
    );
    let e = err(line(1, 'a', 2, 1, 1, 0, &[]));
    assert!(e.contains("word 1 is cut off"), "{e}");
    let e = err(line(1, 'a', -1, 1, 2, 0, &[]));
    assert!(
        e.contains("field `position` is 2 at the start of word 1"),
        "{e}"
    );
    let e = err(line(1, 'a', -1, 1, 1, 0, &[]).replacen("1\t", "x\t", 1));
    assert!(
        e.contains("field `id` (column 1) is `x`, not an integer"),
        "{e}"
    );
    assert!(err(String::new()).contains("no letters"));
    let missing = ocr::load(Path::new("/nonexistent/letter.data"))
        .unwrap_err()
        .to_string();
    assert!(
        missing.contains("/nonexistent/letter.data: cannot read"),
        "{missing}"
    );
}

#[test]
fn a_word_is_read_left_to_right_seeing_the_last_prediction() {
    let text = line(1, 'c', 2, 1, 1, 0, &[0])
        + &line(2, 'a', 3, 1, 2, 0, &[1])
        + &line(3, 't', -1, 1, 3, 0, &[2])
        + &line(4, 'x', -1, 2, 1, 1, &[3]);
    let letters = Arc::new(parse(&text).unwrap());
    let task = OcrEnv::fold(Arc::clone(&letters), 1, true);
    assert_eq!(task.split_size(Split::Train), Some(1));
    assert_eq!(task.split_size(Split::Test), Some(1));
    assert_eq!(task.feature_space().dim(), 154);
    let spec = EpisodeSpec {
        split: Split::Train,
        iteration: 1,
        index: 0,
        seed: 0,
    };
    let mut state = task.reset(&spec);
    let mut features = task.feature_space().buffer();
    let mut rng = imitation::seed::rng(0, &[]);
    task.observe(&state, &mut features);
    assert_eq!(
        features,
        Features::Sparse(vec![0]),
        "no previous letter at the start"
    );
    assert_eq!(TrueLabel.act(&task, &state, &mut rng), Action::Class(2));
    assert_eq!(
        task.step(&mut state, Action::Class(4)),
        Progress::Running,
        "predict `e` for `c`"
    );
    task.observe(&state, &mut features);
    assert_eq!(
        features,
        Features::Sparse(vec![1, OcrEnv::previous_feature(4)]),
        "sees its own `e`"
    );
    task.step(&mut state, Action::Class(0));
    assert_eq!(task.step(&mut state, Action::Class(19)), Progress::Done);
    let m = task.metric(&state);
    assert_eq!((m.value, m.weight), (2.0 / 3.0, 3.0));
    let flat = OcrEnv::fold(letters, 1, false);
    assert_eq!(
        flat.feature_space().dim(),
        128,
        "`none` has no previous-letter features"
    );
}

#[test]
fn the_ocr_task_and_its_labels_pass_check_env() {
    let letters = Arc::new(ocr::load(&data_path()).unwrap());
    for structured in [false, true] {
        let task = OcrEnv::fold(Arc::clone(&letters), 0, structured);
        imitation::check_env(&task, &TrueLabel, imitation::CheckSize::default())
            .unwrap_or_else(|e| panic!("{e}"));
    }
}
