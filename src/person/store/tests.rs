//! The labels' store: written and read back, undone, cut, edited, mutated.

use super::*;
use imitation::{EpisodeSpec, Split};

fn query(step: u32) -> Option<Query> {
    Some(Query {
        episode: EpisodeSpec::new(1, Split::Train, 2, 0),
        step,
        drives: true,
    })
}

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dagger-lab-store-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A store of `n` steering labels, step k labelled k / n, in `dir`.
fn filled(dir: &Path, n: usize) -> Store {
    let mut store = Store::open(dir, ActionKind::Steering).unwrap();
    for k in 0..n {
        let q = query(k as u32);
        let label = (k as f32 / n as f32).to_string();
        let row = Row::new(k as u64, "sup", q, true, k as u64, label, "0".into());
        store.record(Key::new(k as u64, q), row).unwrap();
    }
    store
}

#[test]
fn labels_read_back_as_written_and_an_undo_withdraws_one() {
    let dir = folder("round-trip");
    let mut store = filled(&dir, CHUNK + 10);
    let withdrawn = Key::new(3, query(3));
    let row = Row::new(
        store.len() as u64,
        "sup",
        query(3),
        false,
        3,
        String::new(),
        "0".into(),
    );
    store.record(withdrawn, row).unwrap();
    let again = Store::open(&dir, ActionKind::Steering).unwrap();
    assert_eq!(again.len(), CHUNK + 11);
    assert_eq!(again.labelled(), CHUNK + 9);
    assert_eq!(again.label(withdrawn), None);
    let k = CHUNK + 5;
    assert_eq!(
        again.label(Key::new(k as u64, query(k as u32))),
        Some(Action::Continuous(k as f32 / (CHUNK + 10) as f32))
    );
    // Elsewhere in the run the same state is another frame; outside the roll-outs it is
    // answered with its label.
    assert_eq!(again.label(Key::new(5, query(6))), None);
    assert!(again.label(Key::new(5, None)).is_some());
    assert!(dir.join("labels-00001.csv").exists());
}

#[test]
fn a_log_with_a_file_cut_or_missing_is_refused_naming_it() {
    let dir = folder("cut");
    filled(&dir, 2 * CHUNK + 3);
    let first = dir.join("labels-00000.csv");
    let text = std::fs::read_to_string(&first).unwrap();
    let cut: Vec<&str> = text.lines().take(CHUNK).collect();
    std::fs::write(&first, cut.join("\n") + "\n").unwrap();
    let e = Store::open(&dir, ActionKind::Steering).err().unwrap();
    assert!(
        format!("{e:#}").contains("labels-00000.csv: 255 rows where 256 belong"),
        "{e:#}"
    );
    std::fs::remove_file(&first).unwrap();
    let e = Store::open(&dir, ActionKind::Steering).err().unwrap();
    assert!(
        format!("{e:#}").contains("not") && format!("{e:#}").contains("labels-00000.csv"),
        "{e:#}"
    );
}

#[test]
fn a_log_edited_or_shortened_since_is_refused_by_name() {
    let dir = folder("chain");
    filled(&dir, CHUNK + 5);
    let first = dir.join("labels-00000.csv");
    let good = std::fs::read_to_string(&first).unwrap();
    // A state's fingerprint edited: the chain breaks at its line.
    let header: Vec<&str> = good.lines().next().unwrap().split(',').collect();
    let state = header.iter().position(|h| *h == "state").unwrap();
    let mut lines: Vec<String> = good.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[3].split(',').map(String::from).collect();
    fields[state] = "00000000000000ff".into();
    lines[3] = fields.join(",");
    std::fs::write(&first, lines.join("\n") + "\n").unwrap();
    let e = format!(
        "{:#}",
        Store::open(&dir, ActionKind::Steering).err().unwrap()
    );
    assert!(
        e.contains("labels-00000.csv: line 4: field chain") && e.contains("edited"),
        "{e}"
    );
    std::fs::write(&first, &good).unwrap();
    // The last labels file removed: the log's end says there were more rows.
    let last = dir.join("labels-00001.csv");
    let kept = std::fs::read_to_string(&last).unwrap();
    std::fs::remove_file(&last).unwrap();
    let e = format!(
        "{:#}",
        Store::open(&dir, ActionKind::Steering).err().unwrap()
    );
    assert!(
        e.contains("log.toml: the log holds 261 rows")
            && e.contains("hold 256")
            && e.contains("removed, cut or edited"),
        "{e}"
    );
    // Its last row taken out, the same.
    let short: Vec<&str> = kept.lines().take(5).collect();
    std::fs::write(&last, short.join("\n") + "\n").unwrap();
    let e = format!(
        "{:#}",
        Store::open(&dir, ActionKind::Steering).err().unwrap()
    );
    assert!(e.contains("hold 260"), "{e}");
    std::fs::write(&last, &kept).unwrap();
    // The log's end removed.
    let end = dir.join(LOG_FILE);
    let end_text = std::fs::read_to_string(&end).unwrap();
    std::fs::remove_file(&end).unwrap();
    let e = format!(
        "{:#}",
        Store::open(&dir, ActionKind::Steering).err().unwrap()
    );
    assert!(e.contains("log.toml is missing"), "{e}");
    // A kill between a row's file and the log's end: the row is kept.
    std::fs::write(&end, &end_text).unwrap();
    let mut store = Store::open(&dir, ActionKind::Steering).unwrap();
    let q = query(999);
    let row = Row::new(
        store.len() as u64,
        "sup",
        q,
        true,
        999,
        "0.5".into(),
        "0".into(),
    );
    store.record(Key::new(999, q), row).unwrap();
    std::fs::write(&end, &end_text).unwrap();
    let again = Store::open(&dir, ActionKind::Steering).unwrap();
    assert_eq!(again.len(), CHUNK + 6);
    assert!(again.label(Key::new(999, q)).is_some());
}

#[test]
fn mutated_labels_files_are_read_or_refused_never_a_panic() {
    let dir = folder("mutated");
    filled(&dir, 40);
    let path = dir.join("labels-00000.csv");
    let valid = std::fs::read(&path).unwrap();
    let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for case in 0..400 {
        let mut bytes = valid.clone();
        for _ in 0..1 + next() % 4 {
            let at = (next() as usize) % bytes.len();
            match next() % 3 {
                0 => bytes[at] = next() as u8,
                1 => {
                    bytes.remove(at);
                }
                _ => bytes.insert(at, b",0\n-x"[(next() % 5) as usize]),
            }
        }
        std::fs::write(&path, &bytes).unwrap();
        if let Err(e) = Store::open(&dir, ActionKind::Steering) {
            let text = format!("{e:#}");
            assert!(
                text.contains("labels-00000.csv"),
                "case {case}: the error names no file: {text}"
            );
        }
    }
}
