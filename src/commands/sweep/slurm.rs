//! A planned sweep as a SLURM job array: `sweep.sbatch`, one array task per cell, each running
//! `dagger-lab sweep run-cell DIR $SLURM_ARRAY_TASK_ID` with the cpus it was given as threads
//! (results do not depend on the thread count).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

/// The job array's file in a sweep's folder.
pub const SCRIPT_FILE: &str = "sweep.sbatch";

/// The folder of the array tasks' logs (`logs/cell-K.log`).
pub const LOGS_FOLDER: &str = "logs";

/// The SLURM options users set, written into `sweep.sbatch` (only with `--plan`).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct SlurmFlags {
    /// SLURM partition (#SBATCH --partition; the cluster's default if not given).
    #[arg(long, value_name = "NAME")]
    pub slurm_partition: Option<String>,
    /// SLURM account to charge (#SBATCH --account).
    #[arg(long, value_name = "NAME")]
    pub slurm_account: Option<String>,
    /// Time limit of each cell (#SBATCH --time, e.g. 2:00:00 or 1-00:00:00) [default: 1-00:00:00]
    #[arg(long, value_name = "TIME")]
    pub slurm_time: Option<String>,
    /// CPUs of each cell, its worker threads (#SBATCH --cpus-per-task) [default: 2]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub slurm_cpus: Option<u32>,
    /// Memory of each cell (#SBATCH --mem, e.g. 4G) [default: 4G]
    #[arg(long, value_name = "SIZE")]
    pub slurm_mem: Option<String>,
    /// Most cells running at once (the array's `%` throttle; no limit if not given).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub slurm_throttle: Option<u32>,
}

impl SlurmFlags {
    /// Whether any SLURM option was given.
    pub fn any_given(&self) -> bool {
        self.slurm_partition.is_some()
            || self.slurm_account.is_some()
            || self.slurm_time.is_some()
            || self.slurm_cpus.is_some()
            || self.slurm_mem.is_some()
            || self.slurm_throttle.is_some()
    }
}

/// Checks that a value written into an `#SBATCH` line is one word of the characters SLURM's
/// names, times and sizes use, so that it cannot break the script.
fn word<'a>(flag: &str, value: &'a str, example: &str) -> Result<&'a str> {
    let fine = |c: char| c.is_ascii_alphanumeric() || "_.:-".contains(c);
    if value.is_empty() || !value.chars().all(fine) {
        bail!(
            "--{flag} {value:?}: expected one word of letters, digits, `_`, `.`, `:` and `-` \
             (for example {example})"
        );
    }
    Ok(value)
}

/// Checks a time limit as SLURM reads one (`minutes`, `minutes:seconds`,
/// `hours:minutes:seconds`, `days-hours`, `days-hours:minutes`, `days-hours:minutes:seconds`,
/// or `UNLIMITED`), so that a typo is refused here rather than by `sbatch` on the cluster.
fn slurm_time(value: &str) -> Result<&str> {
    let word = word("slurm-time", value, "2:00:00")?;
    if ["unlimited", "infinite"].contains(&word.to_ascii_lowercase().as_str()) {
        return Ok(word);
    }
    let numbers = |s: &str| -> Option<usize> {
        let parts: Vec<&str> = s.split(':').collect();
        parts
            .iter()
            .all(|p| !p.is_empty() && p.len() <= 6 && p.chars().all(|c| c.is_ascii_digit()))
            .then_some(parts.len())
    };
    let fine = match word.split_once('-') {
        Some((days, rest)) => {
            numbers(days) == Some(1) && numbers(rest).is_some_and(|n| (1..=3).contains(&n))
        }
        None => numbers(word).is_some_and(|n| (1..=3).contains(&n)),
    };
    if !fine {
        bail!(
            "--slurm-time {value:?}: not a SLURM time limit (minutes, minutes:seconds, \
             hours:minutes:seconds, days-hours, days-hours:minutes, days-hours:minutes:seconds \
             or UNLIMITED; for example 2:00:00 or 1-00:00:00)"
        );
    }
    Ok(word)
}

/// Checks a memory size as SLURM's `--mem` reads one: a whole number with an optional unit
/// (`K`, `M`, `G` or `T`).
fn slurm_mem(value: &str) -> Result<&str> {
    let word = word("slurm-mem", value, "4G")?;
    let digits = word.trim_end_matches(['K', 'M', 'G', 'T', 'k', 'm', 'g', 't']);
    if digits.is_empty()
        || word.len() - digits.len() > 1
        || !digits.chars().all(|c| c.is_ascii_digit())
    {
        bail!("--slurm-mem {value:?}: not a SLURM memory size (a whole number with K, M, G or T; for example 4G)");
    }
    Ok(word)
}

/// Checks the flags that go into the script, before anything is written.
pub fn check_flags(flags: &SlurmFlags) -> Result<()> {
    slurm_time(flags.slurm_time.as_deref().unwrap_or(DEFAULT_TIME))?;
    slurm_mem(flags.slurm_mem.as_deref().unwrap_or(DEFAULT_MEM))?;
    Ok(())
}

/// The cells' time limit unless `--slurm-time` is given.
const DEFAULT_TIME: &str = "1-00:00:00";

/// The cells' memory unless `--slurm-mem` is given.
const DEFAULT_MEM: &str = "4G";

/// A path in single quotes for the shell.
fn quoted(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', r"'\''"))
}

/// Writes `dir/sweep.sbatch`, the job array of a plan with `cells` cells of task `task`, and
/// creates its logs folder (SLURM does not create the folder of `--output`).
pub fn write_script(dir: &Path, task: &str, cells: usize, flags: &SlurmFlags) -> Result<PathBuf> {
    let dir = std::path::absolute(dir)
        .with_context(|| format!("cannot make {} absolute", dir.display()))?;
    let exe = std::env::current_exe().context("cannot find this program's path")?;
    let cpus = flags.slurm_cpus.unwrap_or(2);
    let time = slurm_time(flags.slurm_time.as_deref().unwrap_or(DEFAULT_TIME))?;
    let mem = slurm_mem(flags.slurm_mem.as_deref().unwrap_or(DEFAULT_MEM))?;
    let throttle = flags
        .slurm_throttle
        .map_or(String::new(), |n| format!("%{n}"));
    let logs = dir.join(LOGS_FOLDER);
    std::fs::create_dir_all(&logs).with_context(|| format!("cannot create {}", logs.display()))?;
    let log = logs.join("cell-%a.log");
    if log.display().to_string().contains(char::is_whitespace) {
        bail!(
            "{}: SLURM's #SBATCH --output cannot hold a path with spaces; plan into a folder \
             without them",
            dir.display()
        );
    }
    let mut script = format!(
        "#!/bin/sh\n\
         # A dagger-lab {task} sweep as a SLURM job array: array task K runs cell K of\n\
         # {plan}. Submit with `sbatch {me}`; when every task is done, gather\n\
         # the cells with `dagger-lab sweep merge {dir}`. A cell that was cut short\n\
         # (cancelled, preempted, out of time) resumes where it stopped when its task runs\n\
         # again (`sbatch --array=K {me}`); a finished one is skipped.\n\
         #SBATCH --job-name=dagger-lab-{task}\n\
         #SBATCH --array=0-{last}{throttle}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --mem={mem}\n\
         #SBATCH --time={time}\n\
         #SBATCH --output={log}\n\
         #SBATCH --open-mode=append\n",
        plan = dir.join(super::PLAN_FILE).display(),
        me = dir.join(SCRIPT_FILE).display(),
        dir = dir.display(),
        last = cells - 1,
        log = log.display(),
    );
    if let Some(partition) = &flags.slurm_partition {
        let partition = word("slurm-partition", partition, "main")?;
        script += &format!("#SBATCH --partition={partition}\n");
    }
    if let Some(account) = &flags.slurm_account {
        let account = word("slurm-account", account, "my-lab")?;
        script += &format!("#SBATCH --account={account}\n");
    }
    script += &format!(
        "exec {exe} --threads \"${{SLURM_CPUS_PER_TASK:-{cpus}}}\" sweep run-cell {dir} \
         \"$SLURM_ARRAY_TASK_ID\"\n",
        exe = quoted(&exe),
        dir = quoted(&dir),
    );
    let path = dir.join(SCRIPT_FILE);
    imitation::files::write_atomically(&path, script.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_that_could_break_the_script_is_refused() {
        assert!(word("slurm-time", "2:00:00", "").is_ok());
        assert!(word("slurm-mem", "4G", "").is_ok());
        for bad in ["", "4G\n#SBATCH --x", "a b", "$(rm)"] {
            let err = word("slurm-mem", bad, "4G").unwrap_err().to_string();
            assert!(err.contains("--slurm-mem"), "{err}");
        }
        assert_eq!(quoted(Path::new("/a/it's")), r"'/a/it'\''s'");
        for fine in [
            "30",
            "30:00",
            "2:00:00",
            "1-0",
            "1-00:00",
            "1-00:00:00",
            "UNLIMITED",
        ] {
            assert!(slurm_time(fine).is_ok(), "{fine}");
        }
        for bad in ["banana", "1:2:3:4", "1-", "-1", "1-2-3", "1::0", "2h"] {
            let err = slurm_time(bad).unwrap_err().to_string();
            assert!(err.contains("--slurm-time"), "{bad}: {err}");
        }
        for fine in ["4G", "4096", "512M", "1t"] {
            assert!(slurm_mem(fine).is_ok(), "{fine}");
        }
        for bad in ["G", "4GG", "4.5G", "four"] {
            assert!(slurm_mem(bad).is_err(), "{bad}");
        }
    }
}
