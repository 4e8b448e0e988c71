//! A sweep run through SLURM on a real one-node cluster brought up here (Debian's `slurmctld`,
//! `slurmd`, `slurm-client` and `munge`, as root, as CI runs): the job array of `sweep
//! --plan` gives, once merged, the same bytes as the sweep run locally, also when one of its
//! tasks is cancelled mid-run and submitted again, and a task run twice does no harm.

mod common;
use common::{dagger_lab, ok, out_dir, SMALL_MARIO};

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const INSTALL: &str = "apt-get install slurmctld slurmd slurm-client munge";

/// A program of the SLURM or munge packages, found on the PATH or in the sbin folders.
fn program(name: &str) -> PathBuf {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain(["/usr/sbin", "/sbin", "/usr/bin"].map(PathBuf::from))
        .map(|dir| dir.join(name))
        .find(|p| p.is_file())
        .unwrap_or_else(|| {
            panic!("the SLURM test needs `{name}`, which is not installed: {INSTALL}")
        })
}

/// A free TCP port on this machine.
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port()
}

fn tail(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(15)..].join("\n")
}

/// The controller and the node daemon, in the foreground, stopped when dropped.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    daemons: Vec<Child>,
}

impl Cluster {
    fn start(dir: &Path) -> Cluster {
        // The daemons run as root, as CI does.
        let uid = std::fs::read_to_string("/proc/self/status")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("Uid:"))
                    .and_then(|l| l.split_whitespace().nth(1).map(String::from))
            })
            .unwrap_or_default();
        assert_eq!(
            uid, "0",
            "the SLURM test starts slurmctld and slurmd, which needs root (CI runs as root)"
        );
        let (slurmctld, slurmd) = (program("slurmctld"), program("slurmd"));
        for client in ["sbatch", "squeue", "scancel", "sinfo"] {
            program(client);
        }
        start_munge();
        std::fs::create_dir_all(dir.join("state")).unwrap();
        std::fs::create_dir_all(dir.join("spool")).unwrap();
        let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .expect("the host name")
            .trim()
            .split('.')
            .next()
            .unwrap()
            .to_string();
        let cpus = std::thread::available_parallelism().map_or(2, |n| n.get());
        let d = dir.display();
        let conf = dir.join("slurm.conf");
        std::fs::write(
            &conf,
            format!(
                "ClusterName=lab\n\
                 SlurmctldHost={host}(127.0.0.1)\n\
                 SlurmctldPort={}\n\
                 SlurmdPort={}\n\
                 AuthType=auth/munge\n\
                 ProctrackType=proctrack/linuxproc\n\
                 TaskPlugin=task/none\n\
                 SelectType=select/cons_tres\n\
                 SelectTypeParameters=CR_Core\n\
                 ReturnToService=2\n\
                 StateSaveLocation={d}/state\n\
                 SlurmdSpoolDir={d}/spool\n\
                 SlurmctldPidFile={d}/slurmctld.pid\n\
                 SlurmdPidFile={d}/slurmd.pid\n\
                 SlurmctldLogFile={d}/slurmctld.log\n\
                 SlurmdLogFile={d}/slurmd.log\n\
                 SlurmUser=root\n\
                 MpiDefault=none\n\
                 KillWait=5\n\
                 JobAcctGatherType=jobacct_gather/none\n\
                 AccountingStorageType=accounting_storage/none\n\
                 NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory=1000 State=UNKNOWN\n\
                 PartitionName=main Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n",
                free_port(),
                free_port(),
            ),
        )
        .unwrap();
        let mut cluster = Cluster {
            dir: dir.to_path_buf(),
            conf,
            daemons: Vec::new(),
        };
        for (daemon, log) in [(&slurmctld, "slurmctld.log"), (&slurmd, "slurmd.log")] {
            let child = Command::new(daemon)
                .arg("-D")
                .env("SLURM_CONF", &cluster.conf)
                .stdout(Stdio::null())
                .stderr(std::fs::File::create(dir.join(format!("{log}.stderr"))).unwrap())
                .spawn()
                .unwrap_or_else(|e| panic!("cannot start {}: {e}", daemon.display()));
            cluster.daemons.push(child);
        }
        let started = Instant::now();
        loop {
            let state = cluster.client("sinfo", &["-h", "-o", "%T"]);
            if state.trim() == "idle" {
                break;
            }
            if started.elapsed() > Duration::from_secs(60) {
                panic!(
                    "the one-node SLURM cluster did not come up in 60 s (sinfo: {state:?}); \
                     slurmctld.log:\n{}\nslurmd.log:\n{}\n(the daemons come from {INSTALL})",
                    tail(&dir.join("slurmctld.log")),
                    tail(&dir.join("slurmd.log"))
                );
            }
            std::thread::sleep(Duration::from_millis(200));
        }
        cluster
    }

    /// Runs a SLURM client against this cluster; its standard output.
    fn client(&self, name: &str, args: &[&str]) -> String {
        let output = Command::new(program(name))
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .output()
            .unwrap_or_else(|e| panic!("cannot run {name}: {e}"));
        String::from_utf8_lossy(&output.stdout).into_owned()
    }

    /// Submits a script (`extra` before it); the job's id.
    fn sbatch(&self, extra: &[&str], script: &Path) -> String {
        let mut args = vec!["--parsable"];
        args.extend(extra);
        let script = script.display().to_string();
        args.push(&script);
        let id = self.client("sbatch", &args);
        let id = id.trim().split(';').next().unwrap().to_string();
        assert!(!id.is_empty(), "sbatch gave no job id for {script}");
        id
    }

    /// Waits until the job has left the queue (bounded).
    fn wait(&self, job: &str, logs: &Path) {
        let started = Instant::now();
        while !self.client("squeue", &["-h", "-j", job]).trim().is_empty() {
            if started.elapsed() > Duration::from_secs(600) {
                let mut seen = String::new();
                for entry in std::fs::read_dir(logs).into_iter().flatten().flatten() {
                    seen += &format!("{}:\n{}\n", entry.path().display(), tail(&entry.path()));
                }
                panic!(
                    "job {job} still queued after 600 s: {}\n{seen}\nslurmd.log:\n{}",
                    self.client("squeue", &["-j", job]),
                    tail(&self.dir.join("slurmd.log"))
                );
            }
            std::thread::sleep(Duration::from_millis(200));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        for daemon in &mut self.daemons {
            let _ = daemon.kill();
            let _ = daemon.wait();
        }
    }
}

/// Starts munge's daemon (as the munge user, as its package expects) unless one answers.
fn start_munge() {
    let answers = || {
        Command::new(program("munge"))
            .arg("-n")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    };
    if answers() {
        return;
    }
    let munged = program("munged");
    std::fs::create_dir_all("/run/munge").expect("cannot create /run/munge");
    let status = Command::new("chown")
        .args(["munge:munge", "/run/munge"])
        .status();
    assert!(
        status.is_ok_and(|s| s.success()),
        "cannot give /run/munge to the munge user (is munge installed? {INSTALL})"
    );
    let status = Command::new("su")
        .args(["-s", "/bin/sh", "munge", "-c"])
        .arg(munged.display().to_string())
        .status();
    assert!(
        status.is_ok_and(|s| s.success()),
        "cannot start munged as the munge user ({INSTALL})"
    );
    let started = Instant::now();
    while !answers() {
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "munged started but does not answer `munge -n` ({INSTALL})"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Two difficulties, two seeds each, the small Mario settings with 3 iterations: four cells
/// of a few seconds.
fn sweep(extra: &[&str]) -> Vec<String> {
    let mut args: Vec<String> = ["sweep", "mario", "--difficulties", "0,3", "--seeds", "2"]
        .map(String::from)
        .to_vec();
    for pair in SMALL_MARIO.chunks(2) {
        let value = if pair[0] == "--iterations" {
            "3"
        } else {
            pair[1]
        };
        args.extend([pair[0].to_string(), value.to_string()]);
    }
    args.push("--diagnostic-stages=0".into());
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_sweep_through_a_slurm_job_array_merges_to_the_local_sweep_byte_for_byte() {
    let root = out_dir("slurm");
    let (local, planned) = (root.join("local"), root.join("planned"));
    let cluster = Cluster::start(&root.join("cluster"));

    let args = sweep(&["--out", local.to_str().unwrap()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let stdout = ok(&dagger_lab(&args));
    assert!(
        stdout.contains("returned policy (mean of 2 seeds, 95% CI over seeds)"),
        "{stdout}"
    );
    let args = sweep(&[
        "--plan",
        planned.to_str().unwrap(),
        "--slurm-cpus",
        "1",
        "--slurm-mem",
        "200M",
        "--slurm-time",
        "0:10:00",
    ]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let stdout = ok(&dagger_lab(&args));
    assert!(stdout.contains("sbatch"), "{stdout}");
    let script = planned.join("sweep.sbatch");
    let text = String::from_utf8(read(&script)).unwrap();
    assert!(text.contains("#SBATCH --array=0-3\n"), "{text}");
    assert!(text.contains("#SBATCH --cpus-per-task=1\n"), "{text}");
    // Nothing merges before the cells have run.
    let early = dagger_lab(&["sweep", "merge", planned.to_str().unwrap()]);
    assert!(!early.status.success());
    assert!(String::from_utf8_lossy(&early.stderr).contains("4 of 4 cells have not finished"));

    let job = cluster.sbatch(&[], &script);
    // Cancel the last cell's task once its experiment has started, before it ends.
    let last = planned.join("difficulty-01-3-seed-2");
    let started = Instant::now();
    while !last.join("config.toml").exists() {
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "cell 3 never started; its log:\n{}",
            tail(&planned.join("logs/cell-3.log"))
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    cluster.client("scancel", &[&format!("{job}_3")]);
    let logs = planned.join("logs");
    cluster.wait(&job, &logs);
    assert!(
        !planned.join("cells/3.finished").exists(),
        "cell 3 finished before it could be cancelled: the test needs a longer cell"
    );
    for k in 0..3 {
        assert!(
            planned.join(format!("cells/{k}.finished")).exists(),
            "cell {k} did not finish; its log:\n{}",
            tail(&logs.join(format!("cell-{k}.log")))
        );
    }
    let partial = dagger_lab(&["sweep", "merge", planned.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&partial.stderr);
    assert!(!partial.status.success());
    assert!(
        stderr.contains("1 of 4 cells have not finished")
            && stderr.contains("cell 3 (difficulty-01-3-seed-2): started, not finished"),
        "{stderr}"
    );

    // The cancelled task again, and a finished one a second time: both harmless.
    let again = cluster.sbatch(&["--array=0,3"], &script);
    cluster.wait(&again, &logs);
    let log = String::from_utf8(read(&logs.join("cell-0.log"))).unwrap();
    assert!(
        log.contains("cell 0 (difficulty 0, seed 1): finished before"),
        "{log}"
    );
    ok(&dagger_lab(&["sweep", "merge", planned.to_str().unwrap()]));
    assert_eq!(
        String::from_utf8(read(&planned.join("results.csv"))).unwrap(),
        String::from_utf8(read(&local.join("results.csv"))).unwrap(),
        "the merged results differ from the local sweep's"
    );
    assert_eq!(
        read(&planned.join("final.png")),
        read(&local.join("final.png"))
    );
    let results = String::from_utf8(read(&local.join("results.csv"))).unwrap();
    let header = results.lines().next().unwrap();
    assert_eq!(
        header,
        "difficulty,seed,algo,iteration,data_points,expert_labels,metric,mean,ci_low,ci_high,n"
    );
    // 2 difficulties x 2 seeds x 2 algorithms x 3 iterations.
    assert_eq!(results.lines().count(), 1 + 24);
    for cell in ["difficulty-00-0-seed-1", "difficulty-01-3-seed-2"] {
        assert_eq!(
            read(&planned.join(cell).join("results.csv")),
            read(&local.join(cell).join("results.csv")),
            "{cell}"
        );
    }
}
