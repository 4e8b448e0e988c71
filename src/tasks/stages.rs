//! Which Mario stages a run plays, as the command line and `config.toml` name them: lists of
//! difficulties (`0-10`) and folders of level files, walked by real path.

use std::path::{Path, PathBuf};

use platformer::generator::TOP_DIFFICULTY;

/// The `.txt` files under `dir` and its sub-folders, sorted, each named by its path under
/// `dir` as given. Walked by real path: a file or folder reached twice (through a link, or a
/// link back up) is listed once, and a link that leads out of `dir`, or nowhere, is refused,
/// so that no file can be counted twice (and land in two splits of a run).
pub fn level_files_under(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    use anyhow::Context;
    if !dir.is_dir() {
        anyhow::bail!("{}: not a folder of level files", dir.display());
    }
    let root = dir
        .canonicalize()
        .with_context(|| format!("{}: cannot resolve the folder", dir.display()))?;
    let mut walk = Walk {
        root: &root,
        folders: std::collections::HashSet::new(),
        files: std::collections::BTreeMap::new(),
    };
    walk.folder(dir, &root)?;
    let mut files: Vec<PathBuf> = walk.files.into_values().collect();
    if files.is_empty() {
        anyhow::bail!("{}: no level files (.txt) in it", dir.display());
    }
    files.sort();
    Ok(files)
}

/// A walk of a folder of level files by real path (see [`level_files_under`]).
struct Walk<'a> {
    root: &'a Path,
    /// The real paths of the folders visited.
    folders: std::collections::HashSet<PathBuf>,
    /// Each file's real path, and the path it was first found at.
    files: std::collections::BTreeMap<PathBuf, PathBuf>,
}

impl Walk<'_> {
    fn folder(&mut self, found: &Path, real: &Path) -> anyhow::Result<()> {
        use anyhow::Context;
        if !self.folders.insert(real.to_path_buf()) {
            return Ok(());
        }
        let mut entries: Vec<PathBuf> = std::fs::read_dir(found)
            .with_context(|| format!("cannot read {}", found.display()))?
            .map(|e| e.map(|e| e.path()))
            .collect::<std::io::Result<_>>()
            .with_context(|| format!("cannot read {}", found.display()))?;
        entries.sort();
        for path in entries {
            let link = path.is_symlink();
            let is_txt = path.extension().is_some_and(|x| x == "txt");
            let real = match path.canonicalize() {
                Ok(real) => real,
                Err(_) if link => {
                    if is_txt || path.is_dir() {
                        anyhow::bail!("{}: a link that leads nowhere", path.display());
                    }
                    continue;
                }
                Err(e) => {
                    return Err(e).with_context(|| format!("cannot resolve {}", path.display()))
                }
            };
            let (folder, level) = (real.is_dir(), is_txt && real.is_file());
            if (folder || level) && !real.starts_with(self.root) {
                anyhow::bail!(
                    "{}: a link out of {} (to {}); level folders follow no link out of \
                     themselves",
                    path.display(),
                    self.root.display(),
                    real.display()
                );
            }
            if folder {
                self.folder(&path, &real)?;
            } else if level {
                self.files.entry(real).or_insert(path);
            }
        }
        Ok(())
    }
}

/// Stage difficulties, in the order given.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Difficulties(pub Vec<u32>);

/// One difficulty (`5`), a list (`0,5,10`) or an inclusive range (`0-10`), each in
/// `0..=TOP_DIFFICULTY`.
pub fn parse_difficulties(text: &str) -> Result<Difficulties, String> {
    let one = |s: &str| -> Result<u32, String> {
        let d: u32 = s.trim().parse().map_err(|_| {
            format!("`{s}` is not a difficulty (a whole number 0 to {TOP_DIFFICULTY})")
        })?;
        if d > TOP_DIFFICULTY {
            return Err(format!(
                "difficulty {d} is above the highest, {TOP_DIFFICULTY}"
            ));
        }
        Ok(d)
    };
    let mut out = Vec::new();
    for part in text.split(',') {
        if let Some((a, b)) = part.split_once('-') {
            let (a, b) = (one(a)?, one(b)?);
            if a > b {
                return Err(format!("the range `{part}` is empty"));
            }
            out.extend(a..=b);
        } else {
            out.push(one(part)?);
        }
    }
    Ok(Difficulties(out))
}
