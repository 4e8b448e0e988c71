//! `--expert person` in a real browser: a kart run serves its page, headless Chromium
//! (Debian's `chromium`, which `.ci/run` installs) opens it with `?script=expert`, and the
//! page's scripted person answers every frame with pure pursuit's answer, read from the
//! test-only endpoint that `--serve-expert-answers` turns on. The run must end with the files
//! of `kart --expert pursuit` with the same settings; and so must a run whose browser and lab
//! are stopped mid-iteration and resumed.

use std::io::{Read as _, Write as _};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

mod common;
use common::{files_under, ok, out_dir, refused};

/// A small kart run: the expert's 2 test laps, then supervised learning and DAgger for 2
/// iterations each (DAgger's first is supervised learning's, answered from its labels), on
/// the oval (137 decisions a lap, where the star has 317: the test asks fewer frames).
const SMALL_KART: [&str; 11] = small_kart("sup,dagger");

/// A small kart run of `algos`: 2 iterations on the oval, 2 test laps, 1 validation lap.
const fn small_kart(algos: &'static str) -> [&'static str; 11] {
    [
        "kart",
        "--track",
        "oval",
        "--iterations",
        "2",
        "--algos",
        algos,
        "--eval-laps",
        "2",
        "--validation-laps",
        "1",
    ]
}

/// How long a run with the scripted person may take before the test gives up on it.
const PATIENCE: Duration = Duration::from_secs(600);

/// The same run with pure pursuit as the expert, made once for every test here.
fn pursuit_run() -> &'static Path {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = out_dir("person-pursuit");
        let mut args: Vec<&str> = SMALL_KART.to_vec();
        let out = dir.display().to_string();
        args.extend(["--expert", "pursuit", "--out", &out]);
        ok(&common::dagger_lab(&args));
        dir
    })
}

/// A lab run in the background, its output in files beside its folder.
struct Lab {
    child: Child,
    address: String,
    /// The page's URL as the run printed it (with its token, if it has one).
    url: String,
    log: PathBuf,
}

impl Lab {
    /// Starts `dagger-lab ARGS --listen 127.0.0.1:0 --serve-expert-answers` and waits for the
    /// address it prints.
    fn start(name: &str, args: &[&str]) -> Lab {
        Lab::start_serving(
            name,
            args,
            &["--listen", "127.0.0.1:0", "--serve-expert-answers"],
        )
    }

    /// [`Lab::start`] with `serving` as the page's flags (none: a resume serves as the run
    /// did).
    fn start_serving(name: &str, args: &[&str], serving: &[&str]) -> Lab {
        let log = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}.log"));
        let err = log.with_extension("stderr");
        let child = Command::new(env!("CARGO_BIN_EXE_dagger-lab"))
            .args(args)
            .args(serving)
            .stdout(std::fs::File::create(&log).unwrap())
            .stderr(std::fs::File::create(&err).unwrap())
            .spawn()
            .expect("the binary runs");
        let mut lab = Lab {
            child,
            address: String::new(),
            url: String::new(),
            log,
        };
        let started = Instant::now();
        loop {
            let text = std::fs::read_to_string(&lab.log).unwrap_or_default();
            if let Some(rest) = text.split("person: open http://").nth(1) {
                lab.address = rest.split('/').next().unwrap().to_string();
                lab.url = format!("http://{}", rest.split(' ').next().unwrap());
                return lab;
            }
            if let Ok(Some(status)) = lab.child.try_wait() {
                panic!("the lab ended ({status}) before serving: {}", lab.stderr());
            }
            assert!(
                started.elapsed() < Duration::from_secs(120),
                "the lab printed no address: {}",
                lab.stderr()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn stderr(&self) -> String {
        std::fs::read_to_string(self.log.with_extension("stderr")).unwrap_or_default()
    }

    /// Waits for the run to end (closing `browser` then); it must succeed.
    fn finish(mut self, browser: Option<&mut Browser>) {
        let started = Instant::now();
        let status = loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                break status;
            }
            if started.elapsed() > PATIENCE {
                panic!(
                    "the run with the scripted person did not end in {PATIENCE:?}: {}",
                    self.stderr()
                );
            }
            std::thread::sleep(Duration::from_millis(100));
        };
        if let Some(browser) = browser {
            browser.close();
        }
        assert!(status.success(), "the run failed: {}", self.stderr());
    }

    /// Stops the lab at once, as a kill would.
    fn kill(mut self) {
        self.child.kill().unwrap();
        self.child.wait().unwrap();
    }
}

// A test that fails stops what it started.
impl Drop for Lab {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A headless Chromium, stopped when dropped.
struct Browser(Child);

impl Browser {
    /// Closes the browser, as a person closing the tab would.
    fn close(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        self.close();
    }
}

/// Headless Chromium on the page of `lab`, with the scripted person; fails saying what to
/// install when there is no browser.
fn browser(lab: &Lab, profile: &str) -> Browser {
    let profile = Path::new(env!("CARGO_TARGET_TMPDIR")).join(profile);
    let _ = std::fs::remove_dir_all(&profile);
    Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            &format!("--user-data-dir={}", profile.display()),
            &format!(
                "{}{}script=expert",
                lab.url,
                if lab.url.contains('?') { "&" } else { "?" }
            ),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .map(Browser)
        .unwrap_or_else(|e| {
            panic!(
                "cannot start `chromium` ({e}): the person test needs a browser; on Debian \
                 `apt-get install chromium` (.ci/run does)"
            )
        })
}

/// One HTTP request to the lab: its status and body; status 0 when the lab closed the
/// connection without an answer (it ended).
fn http(address: &str, method: &str, path: &str, body: &str) -> (u16, Vec<u8>) {
    http_as(address, address, method, path, body)
}

/// [`http`] with `host` as the request's `Host`.
fn http_as(address: &str, host: &str, method: &str, path: &str, body: &str) -> (u16, Vec<u8>) {
    let (status, _, body) = http_with(address, &format!("Host: {host}\r\n"), method, path, body);
    (status, body)
}

/// One HTTP request with `headers` (each line ending `\r\n`, `Host` among them): its status,
/// head and body.
fn http_with(
    address: &str,
    headers: &str,
    method: &str,
    path: &str,
    body: &str,
) -> (u16, String, Vec<u8>) {
    let Ok(mut stream) = TcpStream::connect(address) else {
        return (0, String::new(), Vec::new());
    };
    stream
        .set_read_timeout(Some(Duration::from_secs(60)))
        .unwrap();
    // A server that refuses a body too large answers and closes before the body is sent:
    // the write's error is not the test's, the answer is.
    let _ = write!(
        stream,
        "{method} {path} HTTP/1.1\r\n{headers}Connection: close\r\n\
         Content-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    );
    let mut bytes = Vec::new();
    let _ = stream.read_to_end(&mut bytes);
    let Some(at) = bytes.windows(4).position(|w| w == b"\r\n\r\n") else {
        return (0, String::new(), Vec::new());
    };
    let head = String::from_utf8_lossy(&bytes[..at]).into_owned();
    let status: u16 = head.split(' ').nth(1).unwrap().parse().unwrap();
    let body = bytes[at + 4..].to_vec();
    (status, head, body)
}

/// [`http`], its body read as JSON (`null` if it is not).
fn api(address: &str, method: &str, path: &str, body: &str) -> (u16, serde_json::Value) {
    let (status, body) = http(address, method, path, body);
    (
        status,
        serde_json::from_slice(&body).unwrap_or(serde_json::Value::Null),
    )
}

/// The rows of the person's labels in `dir`, as (split, step) pairs.
fn labels(dir: &Path) -> Vec<(String, u32)> {
    let mut rows = Vec::new();
    let person = dir.join("person");
    let Ok(entries) = std::fs::read_dir(&person) else {
        return rows;
    };
    let mut files: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("labels-")
        })
        .collect();
    files.sort();
    for file in files {
        let mut reader = csv::Reader::from_path(&file).unwrap();
        let header = reader.headers().unwrap().clone();
        let column = |name: &str| header.iter().position(|h| h == name).unwrap();
        let (split, step) = (column("split"), column("step"));
        for record in reader.records() {
            let record = record.unwrap();
            rows.push((record[split].to_string(), record[step].parse().unwrap_or(0)));
        }
    }
    rows
}

/// Asserts that the run in `person` has the files of the pure-pursuit run (see [`same_as`]).
fn same_as_pursuit(person: &Path) {
    same_as(person, pursuit_run(), "pursuit");
    let ours = files_under(person);
    let summary = String::from_utf8_lossy(&ours["person/summary.csv"]).into_owned();
    let all = summary.lines().last().unwrap();
    assert!(
        all.starts_with("all,,,,") && all.ends_with(",0.0000,1.0000"),
        "the scripted person is pure pursuit: {summary}"
    );
    // What each point cost the person: minutes, from the labels' times, more than none.
    let header: Vec<&str> = summary.lines().next().unwrap().split(',').collect();
    assert_eq!(header[5], "person_minutes", "{summary}");
    let minutes: f64 = all.split(',').nth(5).unwrap().parse().unwrap();
    assert!(minutes > 0.0 && minutes < 60.0, "{summary}");
}

/// Asserts that the run in `person` has the files of the run in `machine`, whose expert is
/// `expert`: byte for byte, but where they record the settings (`expert = "person"`) and the
/// seals that fingerprint those records; the report and the timings hold times.
fn same_as(person: &Path, machine: &Path, expert: &str) {
    let ours = files_under(person);
    let theirs = files_under(machine);
    for (name, bytes) in &theirs {
        if name == "report.html" || name == "timings.csv" || name == "timings.json" {
            continue;
        }
        let mine = ours
            .get(name)
            .unwrap_or_else(|| panic!("the person's run has no {name}"));
        if mine == bytes {
            continue;
        }
        let (a, b) = (
            String::from_utf8_lossy(mine),
            String::from_utf8_lossy(bytes),
        );
        if name == "config.toml" || name.ends_with(".settings.toml") {
            assert_eq!(
                a.replace("expert = \"person\"", &format!("expert = \"{expert}\"")),
                b,
                "{name} differs beyond the expert"
            );
        } else if name.ends_with(".selected") || name.ends_with(".record") {
            let kept = |text: &str| -> Vec<String> {
                text.lines()
                    .filter(|l| !l.contains(".settings.toml") && !l.starts_with("whole "))
                    .map(String::from)
                    .collect()
            };
            assert_eq!(
                kept(&a),
                kept(&b),
                "{name} seals other files than pursuit's"
            );
        } else {
            panic!("{name} differs from the {expert} run's");
        }
    }
    for name in ours.keys() {
        assert!(
            theirs.contains_key(name) || name.starts_with("person/"),
            "the person's run wrote {name}, which the {expert} run did not"
        );
    }
    for file in ["person/summary.csv", "person/agreement.png"] {
        assert!(ours.contains_key(file), "no {file}");
    }
    let report = String::from_utf8_lossy(&ours["report.html"]).into_owned();
    assert!(report.contains("The person beside the machine expert"));
}

/// Starts `SETTINGS --expert person --out DIR` into a fresh folder named `name` (its log named
/// `log`); returns the folder and the lab.
fn start_person_run(name: &str, log: &str, settings: &[&str]) -> (PathBuf, Lab) {
    let dir = out_dir(name);
    let out = dir.display().to_string();
    let mut args = settings.to_vec();
    args.extend(["--expert", "person", "--out", &out]);
    let lab = Lab::start(log, &args);
    (dir, lab)
}

#[test]
fn a_person_who_answers_as_pure_pursuit_at_the_page_makes_pure_pursuits_run() {
    let (dir, lab) = start_person_run("person-browser", "person-browser", &SMALL_KART);
    // The API refuses what it cannot take, each with a message.
    let (status, next) = api(&lab.address, "GET", "/api/next", "");
    assert_eq!(status, 200, "{next}");
    assert_eq!(next["done"], false);
    assert_eq!(next["mode"], "drive");
    let id = next["id"].as_u64().expect("an id");
    for (body, expected) in [
        (format!("{{\"id\": {}, \"steering\": 0}}", id + 1_000), 404),
        // Ids the run never gave, below its first: 404 as well (409 is for frames gone past).
        (format!("{{\"id\": {}, \"steering\": 0}}", id - 1), 404),
        ("{\"id\": 0, \"steering\": 0}".to_string(), 404),
        (format!("{{\"id\": {id}, \"steering\": 1.5}}"), 400),
        (
            format!("{{\"id\": {id}, \"buttons\": [true, false, false, false]}}"),
            400,
        ),
        (format!("{{\"id\": {id}, \"steering\": \"left\"}}"), 400),
        ("{\"steering\": 0}".to_string(), 400),
        // A body over 64 KiB: 413, not 422.
        (
            format!("{{\"id\": {id}, \"pad\": \"{}\"}}", "x".repeat(10 << 20)),
            413,
        ),
        (
            format!("{{\"id\": {id}, \"pad\": \"{}\"}}", "x".repeat(70 << 10)),
            413,
        ),
    ] {
        let (status, answer) = api(&lab.address, "POST", "/api/label", &body);
        assert_eq!(status, expected, "{body}: {answer}");
        assert!(answer["error"].is_string(), "{body}: {answer}");
    }
    let (status, answer) = api(&lab.address, "POST", "/api/undo", "{}");
    assert_eq!(status, 409, "undo while driving: {answer}");
    // Only the server's own host names are served (a re-pointed name, DNS rebinding: 421).
    let port = lab.address.rsplit_once(':').unwrap().1;
    for (host, expected) in [
        (format!("attacker.example:{port}"), 421),
        (format!("localhost.attacker.example:{port}"), 421),
        ("127.0.0.1:1".to_string(), 421),
        (format!("localhost:{port}"), 200),
    ] {
        let (status, body) = http_as(&lab.address, &host, "GET", "/api/frames", "");
        assert_eq!(
            status,
            expected,
            "Host {host}: {}",
            String::from_utf8_lossy(&body)
        );
    }
    let (status, image) = http(&lab.address, "GET", &format!("/api/frame/{id}.png"), "");
    assert_eq!(status, 200);
    assert_eq!(&image[1..4], b"PNG", "the frame is a PNG");
    let mut chromium = browser(&lab, "person-browser-profile");
    lab.finish(Some(&mut chromium));
    same_as_pursuit(&dir);
}

#[test]
fn a_person_who_stops_mid_iteration_and_resumes_makes_the_same_run() {
    let (dir, lab) = start_person_run("person-resume", "person-resume-1", &SMALL_KART);
    let out = dir.display().to_string();
    let mut chromium = browser(&lab, "person-resume-profile-1");
    // Into supervised learning's first lap: past the test laps' frames.
    let started = Instant::now();
    while labels(&dir)
        .iter()
        .filter(|(split, _)| split == "train")
        .count()
        < 60
    {
        assert!(
            started.elapsed() < PATIENCE,
            "the scripted person gave no training labels: {}",
            lab.stderr()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // Close the tab, then stop the lab.
    chromium.close();
    let served_at = lab.address.clone();
    lab.kill();
    let kept = labels(&dir);
    let driven = kept.iter().filter(|(split, _)| split == "train").count();
    // A labels file edited into nonsense is refused, naming its file, line and field.
    let broken = out_dir("person-resume-broken");
    common::write_files(&broken, &files_under(&dir));
    let first = broken.join("person/labels-00000.csv");
    let text = std::fs::read_to_string(&first).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let label = lines[0].split(',').position(|h| h == "label").unwrap();
    let mut fields: Vec<String> = lines[2].split(',').map(String::from).collect();
    fields[label] = "steer".into();
    lines[2] = fields.join(",");
    std::fs::write(&first, lines.join("\n") + "\n").unwrap();
    let message = refused(&[
        "kart",
        "--resume",
        &broken.display().to_string(),
        "--listen",
        "127.0.0.1:0",
    ]);
    assert!(
        message.contains("labels-00000.csv: line 3: field label"),
        "{message}"
    );
    // What a write cut short would leave beside a labels file is removed on resume.
    let partial = dir.join("person/labels-00000.csv.partial");
    std::fs::write(&partial, "n,alg").unwrap();
    // Resumed without the page's flags, the run serves where and as it did (the port 0
    // picked, the expert's answers the script reads), so a page left open finds it again.
    let lab = Lab::start_serving("person-resume-2", &["kart", "--resume", &out], &[]);
    assert_eq!(
        lab.address, served_at,
        "a resume serves at the run's address"
    );
    assert!(!partial.exists(), "the resume left {}", partial.display());
    let (status, next) = api(&lab.address, "GET", "/api/next", "");
    assert_eq!(status, 200, "{next}");
    assert_eq!(next["split"], "train", "{next}");
    assert_eq!(next["iteration"], 1, "{next}");
    assert_eq!(next["step"].as_u64(), Some(driven as u64), "{next}");
    assert_eq!(next["labels"].as_u64(), Some(kept.len() as u64), "{next}");
    let asked = format!("/api/expert?id={}", next["id"].as_u64().unwrap());
    let (status, answer) = api(&lab.address, "GET", &asked, "");
    assert_eq!(
        status, 200,
        "the expert's answers are served again: {answer}"
    );
    let mut chromium = browser(&lab, "person-resume-profile-2");
    lab.finish(Some(&mut chromium));
    same_as_pursuit(&dir);
}

#[test]
fn the_person_flags_are_refused_where_no_person_labels() {
    let dir = out_dir("person-refused");
    let out = dir.display().to_string();
    let message = refused(&["kart", "--listen", "127.0.0.1:0", "--out", &out]);
    assert!(message.contains("--expert person"), "{message}");
    let message = refused(&["frames", "kart", "--expert", "person", "--out", &out]);
    assert!(message.contains("machine expert"), "{message}");
    let message = refused(&["kart", "--expert", "person", "--seeds", "2", "--out", &out]);
    assert!(message.contains("one run at a time"), "{message}");
}

#[test]
fn off_loopback_every_request_needs_the_runs_token() {
    let dir = out_dir("person-token");
    let out = dir.display().to_string();
    let mut args = SMALL_KART.to_vec();
    args.extend(["--expert", "person", "--out", &out]);
    let lab = Lab::start_serving("person-token", &args, &["--listen", "0.0.0.0:0"]);
    let token = lab
        .url
        .split("?token=")
        .nth(1)
        .expect("a token in the URL")
        .to_string();
    assert_eq!(token.len(), 32, "{}", lab.url);
    let host = format!("Host: {}\r\n", lab.address);
    let with = |extra: &str, path: &str| {
        http_with(&lab.address, &format!("{host}{extra}"), "GET", path, "")
    };
    // Without it, or with another, 401 everywhere, the page too.
    for (extra, path) in [
        ("", "/"),
        ("", "/api/next"),
        ("", "/api/frames"),
        ("", "/api/frame/1.png"),
        (
            "Authorization: Bearer 0123456789abcdef0123456789abcdef\r\n",
            "/api/next",
        ),
        ("Authorization: Basic abc\r\n", "/api/next"),
        (
            &format!("Authorization: Bearer {}x\r\n", token),
            "/api/next",
        ),
        ("Cookie: dagger_lab_token=nope\r\n", "/api/next"),
        ("", "/?token=wrong"),
        ("", &format!("/api/next?token={}", &token[..31])),
    ] {
        let (status, _, body) = with(extra, path);
        assert_eq!(
            status,
            401,
            "{extra}{path}: {}",
            String::from_utf8_lossy(&body)
        );
    }
    let (status, _, _) = http_with(&lab.address, &host, "POST", "/api/label", "{}");
    assert_eq!(status, 401, "a label without the token");
    // A script's bearer token, the page's URL (which sets the cookie) and the cookie.
    let (status, _, _) = with(&format!("Authorization: Bearer {token}\r\n"), "/api/next");
    assert_eq!(status, 200);
    let (status, head, _) = with("", &format!("/?token={token}"));
    assert_eq!(status, 200);
    let cookie = head
        .lines()
        .filter_map(|l| {
            l.strip_prefix("set-cookie: ")
                .or_else(|| l.strip_prefix("Set-Cookie: "))
        })
        .find(|c| c.starts_with("dagger_lab_token="))
        .expect("the page sets its token's cookie");
    assert!(
        cookie.contains("HttpOnly") && cookie.contains("SameSite=Strict"),
        "{cookie}"
    );
    let pair = cookie.split(';').next().unwrap();
    let (status, _, _) = with(&format!("Cookie: {pair}\r\n"), "/api/frames");
    assert_eq!(status, 200);
    // The token is kept with the run, for its owner only, so that a resume keeps the page.
    let serving = dir.join("person/serving.toml");
    assert!(std::fs::read_to_string(&serving).unwrap().contains(&token));
    use std::os::unix::fs::PermissionsExt as _;
    let mode = std::fs::metadata(&serving).unwrap().permissions().mode();
    assert_eq!(mode & 0o077, 0, "serving.toml is private: {mode:o}");
    lab.kill();
    // A token too short to protect anything is refused.
    let mut args = SMALL_KART.to_vec();
    let short = out_dir("person-token-short");
    let short = short.display().to_string();
    args.extend(["--expert", "person", "--token", "abc", "--out", &short]);
    let message = refused(&args);
    assert!(message.contains("at least 16"), "{message}");
}

#[test]
fn a_person_run_whose_address_is_taken_writes_nothing() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let address = taken.local_addr().unwrap().to_string();
    let dir = out_dir("person-taken");
    let out = dir.display().to_string();
    let mut args = SMALL_KART.to_vec();
    args.extend(["--expert", "person", "--listen", &address, "--out", &out]);
    let message = refused(&args);
    assert!(
        message.contains(&format!("cannot listen at {address} (--listen)")),
        "{message}"
    );
    let written: Vec<_> = std::fs::read_dir(&dir)
        .map(|d| d.map(|e| e.unwrap().path()).collect())
        .unwrap_or_default();
    assert!(written.is_empty(), "a refused run wrote {written:?}");
}

/// The label of frame `id` that the machine expert gives (`--serve-expert-answers`), as a
/// body for `POST /api/label`.
fn expert_label(address: &str, id: u64) -> String {
    let (status, answer) = api(address, "GET", &format!("/api/expert?id={id}"), "");
    assert_eq!(status, 200, "the expert's answer to frame {id}: {answer}");
    let mut body = answer["action"].clone();
    body["id"] = id.into();
    body.to_string()
}

/// Answers every frame `lab` asks for with the machine expert's action, over the API (a
/// script as the person, as docs/person.md shows); returns the labels given.
fn script_person(lab: &mut Lab) -> usize {
    let address = lab.address.clone();
    let address = address.as_str();
    let mut given = 0;
    let started = Instant::now();
    loop {
        assert!(started.elapsed() < PATIENCE, "the run asked for too long");
        let (status, next) = api(address, "GET", "/api/next", "");
        if status == 0 && lab.child.try_wait().unwrap().is_some() {
            return given;
        }
        if status != 200 || next["busy"] == true {
            std::thread::sleep(Duration::from_millis(20));
            continue;
        }
        if next["done"] == true {
            return given;
        }
        let body = expert_label(address, next["id"].as_u64().unwrap());
        let (status, answer) = api(address, "POST", "/api/label", &body);
        assert_eq!(status, 200, "{body}: {answer}");
        given += 1;
    }
}

#[test]
fn a_person_who_answers_as_the_planner_at_marios_page_makes_the_planners_run() {
    let mario = [
        "mario",
        "--iterations",
        "2",
        "--algos",
        "sup,dagger",
        "--points",
        "100",
        "--eval-stages",
        "2",
        "--validation-stages",
        "1",
        "--diagnostic-stages",
        "0",
    ];
    let planner = out_dir("person-mario-planner");
    let out = planner.display().to_string();
    let mut args = mario.to_vec();
    args.extend(["--out", &out]);
    ok(&common::dagger_lab(&args));
    let (dir, lab) = start_person_run("person-mario", "person-mario", &mario);
    let (status, next) = api(&lab.address, "GET", "/api/next", "");
    assert_eq!(status, 200, "{next}");
    assert_eq!(next["action"], "buttons", "{next}");
    let id = next["id"].as_u64().unwrap();
    for (body, expected) in [
        (format!("{{\"id\": {id}, \"buttons\": [true, false]}}"), 400),
        (format!("{{\"id\": {id}, \"steering\": 0.5}}"), 400),
    ] {
        let (status, answer) = api(&lab.address, "POST", "/api/label", &body);
        assert_eq!(status, expected, "{body}: {answer}");
    }
    let mut lab = lab;
    let given = script_person(&mut lab);
    assert!(given > 200, "{given} labels");
    lab.finish(None);
    same_as(&dir, &planner, "planner");
}

/// A raw request (`text`, sent as it is) to `address`: the answer's status (0: none).
fn raw(address: &str, text: &[u8]) -> u16 {
    let Ok(mut stream) = TcpStream::connect(address) else {
        return 0;
    };
    stream
        .set_read_timeout(Some(Duration::from_secs(60)))
        .unwrap();
    let _ = stream.write_all(text);
    let mut bytes = Vec::new();
    let _ = stream.read_to_end(&mut bytes);
    let head = String::from_utf8_lossy(&bytes);
    head.split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

#[test]
fn hostile_requests_each_get_their_status_and_never_stop_the_page() {
    let (_dir, lab) = start_person_run("person-hostile", "person-hostile", &SMALL_KART);
    let address = lab.address.clone();
    let address = address.as_str();
    // 200 slow clients, each holding half a request, from the start.
    let slow: Vec<TcpStream> = (0..200)
        .map(|_| {
            let mut s = TcpStream::connect(address).unwrap();
            write!(s, "GET /api/next HTTP/1.1\r\nHost: {address}\r\nX-Slow: ").unwrap();
            s
        })
        .collect();
    let started = Instant::now();
    let (status, next) = api(address, "GET", "/api/next", "");
    assert_eq!(status, 200, "{next}");
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "200 half-sent requests kept a labeller waiting {:?}",
        started.elapsed()
    );
    let id = next["id"].as_u64().expect("an id");
    let port = address.rsplit_once(':').unwrap().1;
    let big = |n: usize| format!("{{\"id\": {id}, \"pad\": \"{}\"}}", "x".repeat(n));
    let label = |body: String| ("POST", "/api/label".to_string(), body);
    let get = |path: &str| ("GET", path.to_string(), String::new());
    type Case = (&'static str, (&'static str, String, String), u16);
    let cases: Vec<Case> = vec![
        ("an unknown path", get("/nosuch"), 404),
        ("an unknown api path", get("/api/nosuch"), 404),
        ("a path outside the api", get("/../../etc/passwd"), 404),
        ("POST to the page", ("POST", "/".into(), String::new()), 405),
        (
            "DELETE a label",
            ("DELETE", "/api/label".into(), String::new()),
            405,
        ),
        (
            "PUT the next frame",
            ("PUT", "/api/next".into(), String::new()),
            405,
        ),
        ("GET the label route", get("/api/label"), 405),
        ("GET the undo route", get("/api/undo"), 405),
        (
            "POST the frames route",
            ("POST", "/api/frames".into(), String::new()),
            405,
        ),
        (
            "a frame that is not a number",
            get("/api/frame/abc.png"),
            404,
        ),
        (
            "a frame of another type",
            get(&format!("/api/frame/{id}.jpg")),
            404,
        ),
        ("a frame with no number", get("/api/frame/.png"), 404),
        (
            "a frame past 64 bits",
            get("/api/frame/99999999999999999999999.png"),
            404,
        ),
        ("a frame never given", get("/api/frame/0.png"), 404),
        (
            "a frame after the open one",
            get(&format!("/api/frame/{}.png", id + 5)),
            404,
        ),
        ("the expert without an id", get("/api/expert"), 400),
        ("the expert for a word", get("/api/expert?id=abc"), 400),
        (
            "the expert for a negative id",
            get("/api/expert?id=-1"),
            400,
        ),
        (
            "the expert for an id never given",
            get("/api/expert?id=0"),
            404,
        ),
        ("an empty label", label(String::new()), 400),
        ("a label that is not JSON", label("not json".into()), 400),
        ("a label cut short", label("{\"id\": ".into()), 400),
        ("a label that is a list", label("[]".into()), 400),
        ("a label that is null", label("null".into()), 400),
        (
            "a label with the id as text",
            label(format!("{{\"id\": \"{id}\", \"steering\": 0}}")),
            400,
        ),
        (
            "a label with a negative id",
            label("{\"id\": -1, \"steering\": 0}".into()),
            400,
        ),
        (
            "a label with a fractional id",
            label("{\"id\": 1.5, \"steering\": 0}".into()),
            400,
        ),
        (
            "a label with an id past 64 bits",
            label("{\"id\": 1e30, \"steering\": 0}".into()),
            400,
        ),
        (
            "a label with no action",
            label(format!("{{\"id\": {id}}}")),
            400,
        ),
        (
            "a steering that is a word",
            label(format!("{{\"id\": {id}, \"steering\": \"left\"}}")),
            400,
        ),
        (
            "a steering past 1",
            label(format!("{{\"id\": {id}, \"steering\": 1.5}}")),
            400,
        ),
        (
            "a steering past -1",
            label(format!("{{\"id\": {id}, \"steering\": -1.01}}")),
            400,
        ),
        (
            "a steering of NaN",
            label(format!("{{\"id\": {id}, \"steering\": NaN}}")),
            400,
        ),
        (
            "a steering past f64",
            label(format!("{{\"id\": {id}, \"steering\": 1e400}}")),
            400,
        ),
        (
            "the other game's buttons",
            label(format!(
                "{{\"id\": {id}, \"buttons\": [true, false, false, false]}}"
            )),
            400,
        ),
        (
            "an unknown field",
            label(format!("{{\"id\": {id}, \"steering\": 0, \"mood\": 1}}")),
            400,
        ),
        (
            "an id never given, after",
            label(format!("{{\"id\": {}, \"steering\": 0}}", id + 1000)),
            404,
        ),
        (
            "an id never given, zero",
            label("{\"id\": 0, \"steering\": 0}".into()),
            404,
        ),
        (
            "an id never given, before",
            label(format!("{{\"id\": {}, \"steering\": 0}}", id - 1)),
            404,
        ),
        ("a body of 70 KiB", label(big(70 << 10)), 413),
        ("a body of 10 MB", label(big(10 << 20)), 413),
        (
            "undo while driving",
            ("POST", "/api/undo".into(), String::new()),
            409,
        ),
    ];
    for (name, (method, path, body), expected) in &cases {
        let (status, answer) = api(address, method, path, body);
        assert_eq!(status, *expected, "{name}: {method} {path}: {answer}");
        assert!(
            answer["error"].is_string(),
            "{name}: no error message: {answer}"
        );
    }
    // Requests malformed below JSON, sent as they are.
    let raw_cases: Vec<(&str, Vec<u8>, &[u16])> = vec![
        ("a request line of garbage", b"GARBAGE\r\n\r\n".to_vec(), &[400]),
        ("no Host at all", b"GET /api/next HTTP/1.1\r\nConnection: close\r\n\r\n".to_vec(), &[400, 421]),
        ("another site's Host", format!("GET / HTTP/1.1\r\nHost: attacker.example:{port}\r\nConnection: close\r\n\r\n").into_bytes(), &[421]),
        ("a name that starts like ours", format!("GET /api/next HTTP/1.1\r\nHost: localhost.attacker.example:{port}\r\nConnection: close\r\n\r\n").into_bytes(), &[421]),
        ("our IP on another port", b"GET /api/next HTTP/1.1\r\nHost: 127.0.0.1:1\r\nConnection: close\r\n\r\n".to_vec(), &[421]),
        ("a label as plain text", format!("POST /api/label HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\nContent-Type: text/plain\r\nContent-Length: 28\r\n\r\n{{\"id\": 0, \"steering\": 0.0}}  ").into_bytes(), &[400]),
        ("a label with no content type", format!("POST /api/label HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\nContent-Length: 2\r\n\r\n{{}}").into_bytes(), &[400]),
        ("a header of 1 MB", format!("GET /api/next HTTP/1.1\r\nHost: {address}\r\nX-Big: {}\r\nConnection: close\r\n\r\n", "y".repeat(1 << 20)).into_bytes(), &[431, 0]),
        ("a body longer than it says", format!("POST /api/label HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: 3\r\n\r\n{{\"id\": 0, \"steering\": 0}}").into_bytes(), &[400]),
        ("a content length that is not a number", format!("POST /api/label HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\nContent-Length: lots\r\n\r\n{{}}").into_bytes(), &[400]),
    ];
    // (A header past hyper's limit is answered 431 and the connection closed mid-send, which
    // can reset it before the answer is read: 0.)
    for (name, text, expected) in &raw_cases {
        let status = raw(address, text);
        assert!(
            expected.contains(&status),
            "{name}: {status}, expected one of {expected:?}"
        );
    }
    // A label given, then the same frame again: it was driven past.
    let steering = format!("{{\"id\": {id}, \"steering\": 0}}");
    let (status, answer) = api(address, "POST", "/api/label", &steering);
    assert_eq!(status, 200, "a good label: {answer}");
    let (status, answer) = api(address, "POST", "/api/label", &steering);
    assert_eq!(status, 409, "a label given twice: {answer}");
    // A thousand connections one after another, then the page still answers.
    for k in 0..1_000 {
        let (status, _) = http(address, "GET", "/api/frames", "");
        assert_eq!(status, 200, "connection {k}");
    }
    let (status, next) = api(address, "GET", "/api/next", "");
    assert_eq!(status, 200, "{next}");
    assert!(
        cases.len() + raw_cases.len() + 2 >= 50,
        "a suite of at least 50 requests"
    );
    // The slow clients are closed once they have been idle for the server's limit.
    let waited = Instant::now();
    for mut s in slow {
        s.set_read_timeout(Some(Duration::from_secs(45))).unwrap();
        let mut rest = Vec::new();
        let _ = s.read_to_end(&mut rest);
    }
    assert!(
        waited.elapsed() < Duration::from_secs(45),
        "the half-sent requests were not timed out: {:?}",
        waited.elapsed()
    );
    lab.kill();
}

/// A request as the page whose client cookie is `client` (`headers` on top): status and JSON.
fn as_page(
    address: &str,
    client: &str,
    method: &str,
    path: &str,
    body: &str,
) -> (u16, serde_json::Value) {
    let headers = format!("Host: {address}\r\nCookie: dagger_lab_client={client}\r\n");
    let (status, _, bytes) = http_with(address, &headers, method, path, body);
    (
        status,
        serde_json::from_slice(&bytes).unwrap_or(serde_json::Value::Null),
    )
}

#[test]
fn two_pages_labelling_at_once_get_frames_of_their_own_and_undo_their_own() {
    let (_dir, mut lab) = start_person_run("person-two-pages", "person-two-pages", &SMALL_KART);
    let address = lab.address.clone();
    let address = address.as_str();
    // The page the run serves gives each browser a client cookie of its own.
    let (_, head, _) = http_with(address, &format!("Host: {address}\r\n"), "GET", "/", "");
    assert!(
        head.to_ascii_lowercase()
            .contains("set-cookie: dagger_lab_client="),
        "{head}"
    );
    // Page A drives, with the machine expert's answers, until the learner's frames are asked.
    let started = Instant::now();
    let first = loop {
        assert!(
            started.elapsed() < PATIENCE,
            "no batch of the learner's frames came"
        );
        let (status, next) = as_page(address, "a", "GET", "/api/next", "");
        if status != 200 || next["busy"] == true {
            std::thread::sleep(Duration::from_millis(20));
            continue;
        }
        assert_ne!(next["done"], true, "the run ended before labelling");
        let id = next["id"].as_u64().unwrap();
        if next["mode"] == "label" && next["left"].as_u64().unwrap() >= 4 {
            break id;
        }
        let body = expert_label(address, id);
        let (status, answer) = as_page(address, "a", "POST", "/api/label", &body);
        assert_eq!(status, 200, "{answer}");
    };
    let label = |id: u64| format!("{{\"id\": {id}, \"steering\": 0.25}}");
    // Page B is given another frame than A's, and cannot label A's.
    let (status, next) = as_page(address, "b", "GET", "/api/next", "");
    assert_eq!(status, 200, "{next}");
    let second = next["id"].as_u64().unwrap();
    assert_ne!(second, first, "two pages were given the same frame");
    let (status, answer) = as_page(address, "b", "POST", "/api/label", &label(first));
    assert_eq!(status, 409, "B labelled A's frame: {answer}");
    // Each labels its own; neither relabels the other's.
    let (status, answer) = as_page(address, "a", "POST", "/api/label", &label(first));
    assert_eq!(status, 200, "{answer}");
    let (status, answer) = as_page(address, "b", "POST", "/api/label", &label(second));
    assert_eq!(status, 200, "{answer}");
    let (status, answer) = as_page(address, "a", "POST", "/api/label", &label(second));
    assert_eq!(status, 409, "A relabelled B's frame: {answer}");
    // Each undo withdraws the undoer's own label, whatever came last.
    let (status, answer) = as_page(address, "a", "POST", "/api/undo", "{}");
    assert_eq!(status, 200, "{answer}");
    assert_eq!(answer["id"].as_u64(), Some(first), "A's undo: {answer}");
    let (status, answer) = as_page(address, "b", "POST", "/api/undo", "{}");
    assert_eq!(
        answer["id"].as_u64(),
        Some(second),
        "B's undo ({status}): {answer}"
    );
    let (status, answer) = as_page(address, "b", "POST", "/api/undo", "{}");
    assert_eq!(status, 409, "B has nothing left to undo: {answer}");
    // A label replayed after its undo is a label again (the frame is open once more).
    let (status, answer) = as_page(address, "a", "POST", "/api/label", &label(first));
    assert_eq!(status, 200, "{answer}");
    // The rest by both pages in turn, with the machine expert's answers, to the run's end.
    let started = Instant::now();
    'run: for turn in 0.. {
        assert!(started.elapsed() < PATIENCE, "the run asked for too long");
        let page = ["a", "b"][turn % 2];
        let (status, next) = as_page(address, page, "GET", "/api/next", "");
        if status == 0 && lab.child.try_wait().unwrap().is_some() {
            break 'run;
        }
        if status != 200 || next["busy"] == true {
            std::thread::sleep(Duration::from_millis(10));
            continue;
        }
        if next["done"] == true {
            break 'run;
        }
        let body = expert_label(address, next["id"].as_u64().unwrap());
        let (status, answer) = as_page(address, page, "POST", "/api/label", &body);
        assert!(status == 200 || status == 409, "{page}: {body}: {answer}");
    }
    lab.finish(None);
}

/// A small kart run of HG-DAgger: the expert's laps and iteration 1 driven, iteration 2's lap
/// watched.
const HG_KART: [&str; 11] = small_kart("hg-dagger");

/// A run's results.csv, and its `expert_labels` column, row by row.
fn expert_labels(dir: &Path) -> (String, Vec<usize>) {
    let results = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let labels = results
        .lines()
        .skip(1)
        .map(|line| line.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    (results, labels)
}

/// HG-DAgger with a person: after the first iteration (which the person drives) the page shows
/// the learner driving, its steering on every frame (`mode: watch`); a frame answered with the
/// learner's own steering lets it pass, one answered otherwise is the person's takeover. Only
/// the takeovers are expert labels (results.csv's `expert_labels`).
#[test]
fn a_person_watching_hg_dagger_labels_only_the_frames_they_take_over() {
    let (dir, lab) = start_person_run("person-hg", "person-hg", &HG_KART);
    let address = lab.address.clone();
    let address = address.as_str();
    let (mut driven, mut watched, mut takeovers) = (0usize, 0usize, 0usize);
    let started = Instant::now();
    loop {
        assert!(started.elapsed() < PATIENCE, "the run asked for too long");
        let (status, next) = api(address, "GET", "/api/next", "");
        if status != 200 || next["busy"] == true {
            std::thread::sleep(Duration::from_millis(20));
            continue;
        }
        if next["done"] == true {
            break;
        }
        let id = next["id"].as_u64().unwrap();
        let body = match next["mode"].as_str() {
            Some("drive") => {
                driven += 1;
                expert_label(address, id)
            }
            Some("watch") => {
                watched += 1;
                assert_eq!(next["iteration"], 2, "{next}");
                let learner = next["learner"]["steering"]
                    .as_f64()
                    .unwrap_or_else(|| panic!("a watched frame shows the learner: {next}"));
                // Every seventh frame a hard turn the other way: a takeover.
                let steering = if watched % 7 == 0 {
                    takeovers += 1;
                    if learner > 0.0 {
                        -1.0
                    } else {
                        1.0
                    }
                } else {
                    learner
                };
                format!("{{\"id\": {id}, \"steering\": {steering}}}")
            }
            other => panic!("mode {other:?} in an hg-dagger run: {next}"),
        };
        let (status, answer) = api(address, "POST", "/api/label", &body);
        assert_eq!(status, 200, "{body}: {answer}");
    }
    lab.finish(None);
    assert!(
        watched > 100 && takeovers > 10,
        "{watched} watched, {takeovers} taken over"
    );
    let (results, labels) = expert_labels(&dir);
    assert_eq!(labels.len(), 2, "{results}");
    assert_eq!(
        labels[1] - labels[0],
        takeovers,
        "each takeover (and nothing else) of iteration 2 is a label: {results}"
    );
    assert!(
        driven > labels[0],
        "the person drove the expert's laps and iteration 1"
    );
}

/// The page itself through an `hg-dagger` run: headless Chromium's scripted person answers
/// every frame, the watched ones too (with the machine expert's action, so a takeover wherever
/// it is off the learner's), and the run ends with takeovers as its only later labels.
#[test]
fn the_page_watches_an_hg_dagger_run_to_its_end() {
    let (dir, lab) = start_person_run("person-hg-page", "person-hg-page", &HG_KART);
    let mut chromium = browser(&lab, "person-hg-page-profile");
    lab.finish(Some(&mut chromium));
    let (results, labels) = expert_labels(&dir);
    assert_eq!(labels.len(), 2, "{results}");
    assert!(
        labels[1] < 2 * labels[0],
        "iteration 2 labels its takeovers only: {results}"
    );
    // Every frame of iteration 2's lap went through the page (watched, answered), though
    // only the takeovers among them are labels.
    let watched = std::fs::read_dir(dir.join("person"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.extension().is_some_and(|x| x == "csv") && p.to_string_lossy().contains("labels-")
        })
        .flat_map(|p| {
            std::fs::read_to_string(p)
                .unwrap()
                .lines()
                .skip(1)
                .map(String::from)
                .collect::<Vec<_>>()
        })
        .filter(|row| row.split(',').nth(2) == Some("train") && row.split(',').nth(3) == Some("2"))
        .count();
    assert_eq!(watched, labels[0], "one lap watched, frame by frame");
}
