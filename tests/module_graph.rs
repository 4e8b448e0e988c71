//! No module imports one that imports it back: in the binary (`src/`) and in every crate, the
//! graph of the paths modules name (through `crate::`, `super::`, `self::` and the names
//! their `use`s bind; re-exports followed to the module that defines the item; a module
//! naming what its ancestors hold aside) has no cycle.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The source roots checked.
fn roots() -> Vec<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut roots = vec![root.join("src")];
    let mut crates: Vec<PathBuf> = fs::read_dir(root.join("crates"))
        .expect("crates/")
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    crates.sort();
    roots.extend(crates);
    roots
}

/// Every `.rs` file under `dir` with its module path (`a::b`; the crate root is "").
fn modules(root: &Path, dir: &Path, out: &mut BTreeMap<String, PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            modules(root, &path, out);
        } else if path.extension().is_some_and(|x| x == "rs") {
            let relative = path.strip_prefix(root).unwrap().with_extension("");
            let mut parts: Vec<String> = relative
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if matches!(
                parts.last().map(String::as_str),
                Some("mod" | "lib" | "main")
            ) {
                parts.pop();
            }
            out.insert(parts.join("::"), path);
        }
    }
}

/// The file's code without `//` comments and without its `#[cfg(test)]` items (a test module
/// is dropped whole, by matching its braces, wherever it stands).
fn code(path: &Path) -> String {
    let text = fs::read_to_string(path).unwrap();
    let text: String = text
        .lines()
        .map(|line| line.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    let mut out = String::new();
    let mut rest = text.as_str();
    while let Some(at) = rest.find("#[cfg(test)]") {
        out.push_str(&rest[..at]);
        let item = &rest[at..];
        let end = match (item.find(';'), item.find('{')) {
            (Some(semi), Some(brace)) if semi < brace => semi + 1,
            (_, Some(brace)) => {
                let mut depth = 0;
                let mut end = item.len();
                for (i, c) in item[brace..].char_indices() {
                    match c {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                end = brace + i + 1;
                                break;
                            }
                        }
                        _ => {}
                    }
                }
                end
            }
            (Some(semi), None) => semi + 1,
            (None, None) => item.len(),
        };
        rest = &item[end..];
    }
    out.push_str(rest);
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

fn join(a: &str, b: &str) -> String {
    if a.is_empty() {
        b.to_string()
    } else if b.is_empty() {
        a.to_string()
    } else {
        format!("{a}::{b}")
    }
}

/// The paths of the use tree at the start of `text` (`a::{b, c::{d as e, self}}` gives `a::b`,
/// `a::c::d` and `a::c`), each with the name it binds (`b`, `e`, `c`), after `prefix`.
fn use_tree(text: &str, prefix: &str) -> Vec<(String, String)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    tree(&chars, 0, prefix, &mut out);
    out
}

/// [`use_tree`] from `chars[i]`; returns where the tree ends.
fn tree(chars: &[char], mut i: usize, prefix: &str, out: &mut Vec<(String, String)>) -> usize {
    let skip_space = |mut i: usize| {
        while chars.get(i).is_some_and(|c| c.is_whitespace()) {
            i += 1;
        }
        i
    };
    let word = |i: usize| {
        let mut j = i;
        while chars.get(j).is_some_and(|c| is_ident(*c)) {
            j += 1;
        }
        (chars[i..j].iter().collect::<String>(), j)
    };
    let mut path = prefix.to_string();
    loop {
        i = skip_space(i);
        if chars.get(i) == Some(&'{') {
            i += 1;
            loop {
                while chars.get(i).is_some_and(|c| c.is_whitespace() || *c == ',') {
                    i += 1;
                }
                match chars.get(i) {
                    None => return i,
                    Some('}') => return i + 1,
                    _ => {}
                }
                let end = tree(chars, i, &path, out);
                i = if end > i { end } else { i + 1 };
            }
        }
        let (segment, j) = word(i);
        if segment.is_empty() {
            return i;
        }
        i = j;
        if chars.get(i) == Some(&':') && chars.get(i + 1) == Some(&':') {
            i += 2;
            path = join(&path, &segment);
            continue;
        }
        let mut binding = segment.clone();
        if segment != "self" {
            path = join(&path, &segment);
        } else {
            binding = path.rsplit("::").next().unwrap_or("").to_string();
        }
        let after = skip_space(i);
        let (keyword, k) = word(after);
        if keyword == "as" {
            let (alias, k) = word(skip_space(k));
            binding = alias;
            i = k;
        }
        out.push((path, binding));
        return i;
    }
}

/// Where a path that starts `crate`, `super` or `self` (or a name `bindings` holds) leads, as a
/// path from the crate root; `None` for an outside crate's path.
fn absolute(module: &str, path: &str, bindings: &BTreeMap<String, String>) -> Option<String> {
    let mut parts: Vec<&str> = path.split("::").collect();
    let first = parts.remove(0);
    let here: Vec<&str> = module.split("::").filter(|s| !s.is_empty()).collect();
    let base = match first {
        "crate" => String::new(),
        "self" => module.to_string(),
        "super" => {
            let mut up = 1;
            while parts.first() == Some(&"super") {
                parts.remove(0);
                up += 1;
            }
            here[..here.len().saturating_sub(up)].join("::")
        }
        name => bindings.get(name)?.clone(),
    };
    Some(join(&base, &parts.join("::")))
}

/// A module's code, read: the paths it names (from the crate root), and what it re-exports
/// (`module::Name` to the path it stands for).
struct Read {
    named: Vec<String>,
    exported: Vec<(String, String)>,
}

fn read(module: &str, code: &str) -> Read {
    let mut bindings = BTreeMap::new();
    let mut exported = Vec::new();
    let mut named = Vec::new();
    // `use` statements first (any visibility), so that the names they bind are known.
    for (at, _) in code.match_indices("use ") {
        let before = code[..at].trim_end();
        let statement_start = before.is_empty()
            || before.ends_with(';')
            || before.ends_with('}')
            || before.ends_with('{')
            || before.ends_with(']')
            || before.ends_with("pub")
            || before.ends_with(')');
        if !statement_start || code[..at].ends_with(|c: char| is_ident(c)) {
            continue;
        }
        let public = before.ends_with("pub") || before.ends_with(')');
        for (path, binding) in use_tree(&code[at + 4..], "") {
            // A path from this module's own child (`pub use child::X`) is relative to it.
            let first = path.split("::").next().unwrap_or("");
            let resolved = match first {
                "crate" | "super" | "self" => absolute(module, &path, &BTreeMap::new()),
                _ if first.chars().next().is_some_and(char::is_lowercase) => {
                    // An outside crate's, or a child module's: kept relative for now.
                    Some(join(module, &path)).filter(|_| !path.is_empty())
                }
                _ => None,
            };
            let Some(resolved) = resolved else { continue };
            bindings.insert(binding.clone(), resolved.clone());
            named.push(resolved.clone());
            if public {
                exported.push((join(module, &binding), resolved));
            }
        }
    }
    // Then every path in the code that starts with `crate`, `super`, `self` or a bound name.
    for (at, _) in code.match_indices("::") {
        let before = &code[..at];
        let word_start = before.rfind(|c: char| !is_ident(c)).map_or(0, |i| i + 1);
        if before[..word_start].ends_with("::") || word_start == at {
            continue;
        }
        for (path, _) in use_tree(&code[word_start..], "") {
            if let Some(absolute) = absolute(module, &path, &bindings) {
                named.push(absolute);
            }
        }
    }
    Read { named, exported }
}

/// The module that holds `path`: its longest prefix that is a module.
fn owner<'a>(path: &str, modules: &'a BTreeMap<String, PathBuf>) -> Option<&'a str> {
    let parts: Vec<&str> = path.split("::").collect();
    (0..=parts.len()).rev().find_map(|n| {
        modules
            .get_key_value(&parts[..n].join("::"))
            .map(|(k, _)| k.as_str())
    })
}

/// The tasks `task_list!` declares (`tasks::mario`, ...), if this root has the list.
fn listed_tasks(codes: &BTreeMap<String, String>) -> Vec<String> {
    let Some(tasks) = codes.get("tasks") else {
        return Vec::new();
    };
    let Some(start) = tasks.find("task_list! {$") else {
        return Vec::new();
    };
    tasks[start..]
        .lines()
        .skip(1)
        .take_while(|l| !l.starts_with('}'))
        .filter_map(|l| l.trim().split("::").next().filter(|m| !m.is_empty()))
        .map(|m| format!("tasks::{m}"))
        .collect()
}

/// The module graph of one source root.
fn graph(root: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = BTreeMap::new();
    modules(root, root, &mut files);
    let codes: BTreeMap<String, String> = files.iter().map(|(m, p)| (m.clone(), code(p))).collect();
    let reads: BTreeMap<&String, Read> = codes.iter().map(|(m, c)| (m, read(m, c))).collect();
    let exported: BTreeMap<String, String> = reads
        .values()
        .flat_map(|r| r.exported.iter().cloned())
        .collect();
    // A re-export may lead to another: follow them until the path is where the item is.
    let resolve = |path: &str| -> String {
        let mut path = path.to_string();
        for _ in 0..16 {
            let parts: Vec<&str> = path.split("::").collect();
            let found = (1..=parts.len()).rev().find_map(|n| {
                exported
                    .get(&parts[..n].join("::"))
                    .filter(|to| **to != parts[..n].join("::"))
                    .map(|to| join(to, &parts[n..].join("::")))
            });
            match found {
                Some(next) => path = next,
                None => break,
            }
        }
        path
    };
    // A module may name what its ancestors hold (`super::X`): that arrow is not counted. A
    // parent naming its child's items is (a loop may run through it).
    let related = |a: &str, b: &str| a == b || b.is_empty() || a.starts_with(&format!("{b}::"));
    // Paths a macro builds from what it is handed are not in the text: the one macro that
    // hands modules on, `for_each_task!`, leads from where it is called to each listed task.
    let tasks = listed_tasks(&codes);
    let mut edges = BTreeMap::new();
    for (m, r) in &reads {
        let mut targets: BTreeSet<String> = r
            .named
            .iter()
            .filter_map(|p| owner(&resolve(p), &files).map(str::to_string))
            .filter(|o| !related(m, o))
            .collect();
        if codes[*m].contains("for_each_task!(") && m.as_str() != "tasks" {
            targets.extend(tasks.iter().filter(|t| !related(m, t)).cloned());
        }
        edges.insert((*m).clone(), targets);
    }
    edges
}

/// The modules on a cycle, as strongly connected components of two or more.
fn cycles(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    // Two modules are on a cycle when each reaches the other.
    let reach = |from: &str| {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from.to_string()];
        while let Some(m) = stack.pop() {
            for n in edges.get(&m).into_iter().flatten() {
                if seen.insert(n.clone()) {
                    stack.push(n.clone());
                }
            }
        }
        seen
    };
    let reached: BTreeMap<&String, BTreeSet<String>> =
        edges.keys().map(|m| (m, reach(m))).collect();
    let mut done = BTreeSet::new();
    let mut out = Vec::new();
    for m in edges.keys() {
        if done.contains(m) || !reached[m].contains(m) {
            continue;
        }
        let component: Vec<String> = edges
            .keys()
            .filter(|n| reached[m].contains(*n) && reached[*n].contains(m))
            .cloned()
            .collect();
        done.extend(component.iter().cloned());
        out.push(component);
    }
    out
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let mut found = Vec::new();
    for root in roots() {
        let edges = graph(&root);
        assert!(!edges.is_empty(), "{}: no modules read", root.display());
        if edges.len() > 10 {
            // A reader that sees no paths would see no loops: it must see the arrows there are.
            let arrows: usize = edges.values().map(BTreeSet::len).sum();
            assert!(
                arrows > edges.len(),
                "{}: only {arrows} arrows read",
                root.display()
            );
        }
        for component in cycles(&edges) {
            let arrows: Vec<String> = component
                .iter()
                .flat_map(|a| {
                    edges[a]
                        .iter()
                        .filter(|b| component.contains(b))
                        .map(move |b| format!("{a} -> {b}"))
                })
                .collect();
            found.push(format!("{}: {}", root.display(), arrows.join(", ")));
        }
    }
    assert!(
        found.is_empty(),
        "modules importing each other:\n{}",
        found.join("\n")
    );
}

/// The checker sees a loop when there is one, however it is written (a test of the test, on
/// made-up crates: each holds one loop, written one way).
#[test]
fn a_loop_is_seen() {
    let ways: [(&str, &[(&str, &str)]); 7] = [
        (
            "through a re-export and a nested group",
            &[
                ("lib.rs", "mod a;\nmod b;\n"),
                ("a/mod.rs", "mod inner;\npub use inner::Thing;\n"),
                (
                    "a/inner.rs",
                    "use crate::b::{Other, more::{X}};\npub struct Thing;\n",
                ),
                ("b.rs", "use super::a::Thing;\npub struct Other;\n"),
            ],
        ),
        (
            "through a module's name brought in by `use`",
            &[
                ("lib.rs", "mod a;\nmod b;\n"),
                ("a.rs", "use crate::b;\nfn f() { b::g(); }\n"),
                ("b.rs", "pub fn g() { crate::a::h(); }\n"),
            ],
        ),
        (
            "through `pub(crate) use ... as ...` twice over",
            &[
                ("lib.rs", "mod a;\nmod b;\nmod c;\n"),
                (
                    "c/mod.rs",
                    "mod deep;\npub(crate) use deep::Deep as Shallow;\n",
                ),
                ("c/deep.rs", "pub struct Deep;\nfn f() { crate::a::g(); }\n"),
                ("b.rs", "pub(crate) use crate::c::Shallow;\n"),
                ("a.rs", "use crate::b::Shallow;\npub fn g() {}\n"),
            ],
        ),
        (
            "after a test module",
            &[
                ("lib.rs", "mod a;\nmod b;\n"),
                (
                    "a.rs",
                    "#[cfg(test)]\nmod tests { fn t() {} }\nuse crate::b::X;\npub struct Y;\n",
                ),
                ("b.rs", "pub struct X;\nfn f(_: crate::a::Y) {}\n"),
            ],
        ),
        (
            "through `super::super` and `self::`",
            &[
                ("lib.rs", "mod a;\nmod b;\n"),
                ("a/mod.rs", "mod x;\n"),
                ("a/x/mod.rs", "mod y;\n"),
                (
                    "a/x/y.rs",
                    "use super::super::super::b::B;\npub struct Y;\n",
                ),
                ("b/mod.rs", "mod z;\nuse self::z::Z;\npub struct B;\n"),
                ("b/z.rs", "pub struct Z(crate::a::x::y::Y);\n"),
            ],
        ),
        (
            "through the task list's macro",
            &[
                ("main.rs", "mod commands;\nmod tasks;\n"),
                (
                    "tasks/mod.rs",
                    "task_list! {$\n    pong::Pong as Pong,\n}\n",
                ),
                ("tasks/pong.rs", "use crate::commands::registry::X;\n"),
                ("commands/mod.rs", "pub mod registry;\n"),
                (
                    "commands/registry.rs",
                    "pub struct X;\ncrate::tasks::for_each_task!(register);\n",
                ),
            ],
        ),
        (
            "through a path written in full",
            &[
                ("lib.rs", "mod a;\nmod b;\n"),
                ("a.rs", "pub fn f() { crate::b::g() }\n"),
                ("b.rs", "pub fn g() { crate::a::f() }\n"),
            ],
        ),
    ];
    for (k, (how, files)) in ways.iter().enumerate() {
        let dir = std::env::temp_dir().join(format!("module-graph-{}-{k}", std::process::id()));
        for (name, text) in *files {
            let path = dir.join(name);
            fs::create_dir_all(path.parent().unwrap()).unwrap();
            fs::write(path, text).unwrap();
        }
        let found = cycles(&graph(&dir));
        fs::remove_dir_all(&dir).unwrap();
        assert_eq!(found.len(), 1, "a loop {how}: found {found:?}");
    }
    // And none where there is none: a child naming its parent's items, a parent its child's.
    let dir = std::env::temp_dir().join(format!("module-graph-{}-none", std::process::id()));
    fs::create_dir_all(dir.join("a")).unwrap();
    fs::write(dir.join("lib.rs"), "mod a;\nmod b;\n").unwrap();
    fs::write(
        dir.join("a/mod.rs"),
        "mod c;\npub use c::C;\npub struct A;\n",
    )
    .unwrap();
    fs::write(dir.join("a/c.rs"), "use super::A;\npub struct C;\n").unwrap();
    fs::write(dir.join("b.rs"), "use crate::a::{A, C};\n").unwrap();
    let found = cycles(&graph(&dir));
    fs::remove_dir_all(&dir).unwrap();
    assert!(found.is_empty(), "no loop, but found {found:?}");
}

/// What docs/adding-a-task.md promises: a task is its file and one line of the task list.
/// The kart task, which has no command of its own (as a new task would not), is named by no
/// module but through the list; and the page's list is the code's, plus its example.
#[test]
fn a_task_is_its_file_and_one_line_of_the_task_list() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let src = root.join("src");
    // No module of the binary names the kart task's module but the registry, which reads the
    // task list.
    let edges = graph(&src);
    let naming: Vec<&str> = edges
        .iter()
        .filter(|(_, targets)| targets.contains("tasks::kart"))
        .map(|(m, _)| m.as_str())
        .collect();
    assert_eq!(
        naming,
        ["commands::registry"],
        "modules that name the kart task's, besides the registry through the task list"
    );
    // And the list names it once.
    let tasks = fs::read_to_string(src.join("tasks").join("mod.rs")).unwrap();
    assert_eq!(
        tasks.matches("kart::Kart").count(),
        1,
        "src/tasks/mod.rs names kart::Kart"
    );
    // The page shows the list as it is in the code.
    let list = |text: &str| -> Vec<String> {
        let start = text.find("task_list! {$").expect("the task list");
        text[start..]
            .lines()
            .skip(1)
            .take_while(|l| !l.starts_with('}'))
            .map(|l| l.split("//").next().unwrap().trim().to_string())
            .collect()
    };
    let page = fs::read_to_string(root.join("docs").join("adding-a-task.md")).unwrap();
    let mut expected = list(&tasks);
    expected.push("pong::Pong as Pong,".to_string());
    assert_eq!(list(&page), expected, "docs/adding-a-task.md's task list");
}

/// Lines of code in `text`: blank lines and lines that are only a `//` comment aside.
fn lines_of_code(text: &str) -> usize {
    text.lines()
        .map(str::trim)
        .filter(|line| !line.is_empty() && !line.starts_with("//"))
        .count()
}

/// What docs/architecture.md and docs/adding-a-task.md promise of the code's size: no file of
/// the binary over 550 lines (one concern a file), and a task of one's own in at most 100
/// lines of code (`examples/custom_task.rs`, which the page quotes).
#[test]
fn files_of_the_binary_are_short_and_a_custom_task_is_small() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files = BTreeMap::new();
    modules(&root.join("src"), &root.join("src"), &mut files);
    let long: Vec<String> = files
        .values()
        .filter_map(|path| {
            let lines = fs::read_to_string(path).unwrap().lines().count();
            (lines > 550).then(|| format!("{} ({lines} lines)", path.display()))
        })
        .collect();
    assert!(long.is_empty(), "files of src/ over 550 lines: {long:?}");
    let example = fs::read_to_string(root.join("examples").join("custom_task.rs")).unwrap();
    let code = lines_of_code(&example);
    assert!(code <= 100, "examples/custom_task.rs: {code} lines of code");
    let page = fs::read_to_string(root.join("docs").join("adding-a-task.md")).unwrap();
    assert!(
        page.contains(&format!("({code} lines\nof code")),
        "docs/adding-a-task.md quotes examples/custom_task.rs's {code} lines of code"
    );
}
