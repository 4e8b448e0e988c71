//! README.md and the pages under docs/: every relative link and image leads to a file that
//! exists, and README stays short (at most 15 KiB).

use std::fs;
use std::path::{Path, PathBuf};

/// README's size limit in bytes (15 KiB).
const README_MAX_BYTES: usize = 15 * 1024;

/// The repository's root (this crate's manifest folder).
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.md` file under `dir`, recursively, sorted.
fn markdown_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| entry.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            markdown_files(&path, out);
        } else if path.extension().is_some_and(|ext| ext == "md") {
            out.push(path);
        }
    }
}

/// `line` with its inline code spans (`` `...` ``, any number of backticks) blanked out, so
/// that a link written inside code is not taken for one.
fn without_code_spans(line: &str) -> String {
    let bytes = line.as_bytes();
    let mut out = String::with_capacity(line.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'`' {
            let run = bytes[i..].iter().take_while(|&&b| b == b'`').count();
            let fence = &line[i..i + run];
            if let Some(end) = line[i + run..].find(fence) {
                let close = i + run + end + run;
                out.push_str(&" ".repeat(close - i));
                i = close;
                continue;
            }
            out.push_str(fence);
            i += run;
            continue;
        }
        let ch = line[i..].chars().next().unwrap();
        out.push(ch);
        i += ch.len_utf8();
    }
    out
}

/// The targets of the inline links and images on `line` (`[text](target)`,
/// `![alt](target "title")`, `[text](<target>)`) and of a reference definition
/// (`[name]: target`).
fn link_targets(line: &str) -> Vec<String> {
    let mut targets = Vec::new();
    let trimmed = line.trim_start();
    if let Some(rest) = trimmed.strip_prefix('[') {
        if let Some(close) = rest.find("]:") {
            if !rest[..close].contains(']') {
                if let Some(target) = rest[close + 2..].split_whitespace().next() {
                    targets.push(target.trim_matches(['<', '>']).to_string());
                }
            }
        }
    }
    let mut from = 0;
    while let Some(at) = line[from..].find("](") {
        let start = from + at + 2;
        let rest = &line[start..];
        let target = if let Some(angled) = rest.strip_prefix('<') {
            angled.find('>').map(|end| angled[..end].to_string())
        } else {
            // Up to the closing parenthesis, allowing balanced ones inside.
            let mut depth = 0usize;
            let mut end = None;
            for (k, ch) in rest.char_indices() {
                match ch {
                    '(' => depth += 1,
                    ')' if depth == 0 => {
                        end = Some(k);
                        break;
                    }
                    ')' => depth -= 1,
                    _ => {}
                }
            }
            end.map(|end| {
                let inside = rest[..end].trim();
                // A title after the target: `(path "title")`.
                inside.split_whitespace().next().unwrap_or("").to_string()
            })
        };
        if let Some(target) = target {
            targets.push(target);
        }
        from = start;
    }
    targets
}

/// Whether `target` leaves the repository (a URL, a mail address) or stays on its own page
/// (`#anchor`), which this test does not follow.
fn is_external_or_anchor(target: &str) -> bool {
    let lower = target.to_ascii_lowercase();
    target.is_empty()
        || target.starts_with('#')
        || lower.starts_with("http://")
        || lower.starts_with("https://")
        || lower.starts_with("mailto:")
}

/// The broken relative links of the Markdown file `path`, as `file:line: target`.
fn broken_links(path: &Path, root: &Path) -> Vec<String> {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let folder = path.parent().unwrap();
    let shown = path
        .strip_prefix(root)
        .unwrap_or(path)
        .display()
        .to_string();
    let mut broken = Vec::new();
    let mut fence: Option<String> = None;
    for (n, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        let marker: String = trimmed
            .chars()
            .take_while(|&c| c == '`' || c == '~')
            .collect();
        if marker.len() >= 3 && marker.chars().all(|c| c == marker.chars().next().unwrap()) {
            match &fence {
                None => {
                    fence = Some(marker);
                    continue;
                }
                Some(open) if marker.starts_with(open.as_str()) => {
                    fence = None;
                    continue;
                }
                Some(_) => {}
            }
        }
        if fence.is_some() {
            continue;
        }
        for target in link_targets(&without_code_spans(line)) {
            if is_external_or_anchor(&target) {
                continue;
            }
            let file = target.split(['#', '?']).next().unwrap();
            if file.contains("://") {
                continue;
            }
            let resolved = if let Some(from_root) = file.strip_prefix('/') {
                root.join(from_root)
            } else {
                folder.join(file)
            };
            if !resolved.exists() {
                broken.push(format!("{shown}:{}: {target}", n + 1));
            }
        }
    }
    broken
}

#[test]
fn every_relative_link_in_readme_and_docs_leads_to_a_file_that_exists() {
    let root = root();
    let mut files = vec![root.join("README.md")];
    markdown_files(&root.join("docs"), &mut files);
    assert!(files.len() > 1, "no Markdown pages under docs/");
    let broken: Vec<String> = files
        .iter()
        .flat_map(|file| broken_links(file, &root))
        .collect();
    assert!(
        broken.is_empty(),
        "{} broken relative link(s):\n{}",
        broken.len(),
        broken.join("\n")
    );
}

#[test]
fn readme_is_at_most_15_kib() {
    let size = fs::metadata(root().join("README.md")).unwrap().len() as usize;
    assert!(
        size <= README_MAX_BYTES,
        "README.md is {size} bytes, more than {README_MAX_BYTES}: move the detail into docs/"
    );
}

#[test]
fn the_link_reader_finds_links_and_images_but_not_code() {
    assert_eq!(
        link_targets("see [a](docs/a.md#x) and ![b](figures/b.png \"B\")"),
        ["docs/a.md#x", "figures/b.png"]
    );
    assert_eq!(link_targets("[c](<with space.md>)"), ["with space.md"]);
    assert_eq!(link_targets("[ref]: ../x.md"), ["../x.md"]);
    assert_eq!(link_targets("[d](a_(b).md)"), ["a_(b).md"]);
    assert!(link_targets(&without_code_spans("`[e](nowhere.md)`")).is_empty());
    assert!(is_external_or_anchor("https://example.org"));
    assert!(is_external_or_anchor("#anchor"));
    assert!(is_external_or_anchor("mailto:a@b.c"));
    assert!(!is_external_or_anchor("docs/a.md"));
}
