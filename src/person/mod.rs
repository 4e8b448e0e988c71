//! A person as the expert (`--expert person`): the lab serves a page in a browser, shows the
//! person the frames the run needs an action for (driving, when the expert's action is
//! played; labelling, for the states the learned policy visited, a batch at a time) and
//! records every answer in `DIR/person/` as it arrives, so that a run stopped and resumed
//! asks again only for frames it has no label of.
//!
//! The parts: [`Teacher`] is a task's expert (a machine one, or a [`Person`] beside that
//! machine one, whose answers the labels are compared with); [`asked`] is what the run asks
//! about (a state, where, the learner's action); [`desk`] is the run's side of a
//! conversation with the page (everything that touches the game runs on the run's thread);
//! [`server`] is the HTTP front (axum) that passes the page's requests to it; [`store`]
//! keeps the labels on disk; [`summary`] writes the table and picture of the person against
//! the machine expert.

pub mod api;
pub mod asked;
pub mod desk;
pub mod server;
pub mod store;
pub mod summary;

use std::net::SocketAddr;
use std::path::Path;
use std::sync::Mutex;

use anyhow::Result;
use imitation::seed::Rng;
use imitation::{Action, Ask, Env, Expert, Query};

pub use desk::Desk;

pub use crate::run_folder::PERSON_FOLDER;

/// Why the person's flags were refused.
pub const FLAGS_NEED_PERSON: &str =
    "--listen, --show-learner, --serve-expert-answers and --token are for a run with --expert \
     person";

/// Closes a person's desk when dropped ([`Sitting::close`]), however the run ends.
pub struct Closing<'a>(pub &'a dyn Sitting);

impl Drop for Closing<'_> {
    fn drop(&mut self) {
        self.0.close();
    }
}

/// The address the page is served at unless `--listen` says otherwise: loopback only.
pub const DEFAULT_LISTEN: &str = "127.0.0.1:8765";

/// How the person's page is served (flags of `mario` and `kart`, outside the run's settings:
/// they change nothing the run computes). A run keeps them in `DIR/person/serving.toml`
/// (the address as bound, so a port 0 becomes the one picked), and a resume without them
/// serves as the run did, so that a page left open finds the lab again; given, they win.
#[derive(clap::Args, Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PersonOptions {
    /// With `--expert person`: the address to serve the page at. Loopback (the default) is
    /// reachable from this machine only; 0.0.0.0:PORT lets anyone who can reach the machine
    /// label for the run. Port 0 picks a free one (printed).
    #[arg(long, default_value = DEFAULT_LISTEN)]
    pub listen: SocketAddr,
    /// With `--expert person`: show the learned policy's own action on the frames it
    /// visited (off, so that the person is not anchored by it).
    #[arg(long)]
    pub show_learner: bool,
    /// With `--expert person`, for tests and scripts: `GET /api/expert?id=N` answers the
    /// machine expert's action on frame N (so a script can stand in for the person). Off by
    /// default: a person should answer for themselves.
    #[arg(long)]
    pub serve_expert_answers: bool,
    /// With `--expert person`: the token every request to the page must carry (the page's
    /// URL as `?token=TOKEN`, then its cookie; scripts send `Authorization: Bearer TOKEN`).
    /// Off loopback one is made at random unless given; on loopback none unless given.
    #[arg(long, value_parser = parse_token)]
    #[serde(default)]
    pub token: Option<String>,
}

/// The shortest `--token` taken: a guessable one would protect nothing.
pub const MIN_TOKEN_CHARS: usize = 16;

/// A `--token`: at least [`MIN_TOKEN_CHARS`] letters, digits, `-` or `_` (so that it stands
/// in a URL as it is).
fn parse_token(text: &str) -> Result<String, String> {
    if text.len() < MIN_TOKEN_CHARS
        || !text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        return Err(format!(
            "a token is at least {MIN_TOKEN_CHARS} letters, digits, '-' or '_', got {} \
             characters",
            text.chars().count()
        ));
    }
    Ok(text.to_string())
}

/// Where a run keeps how its page was served, in its person folder.
pub const SERVING_FILE: &str = "serving.toml";

impl PersonOptions {
    /// How the run in `out` served its page, if it kept it (runs from before did not).
    pub fn saved(out: &Path) -> Result<Option<PersonOptions>> {
        let path = out.join(PERSON_FOLDER).join(SERVING_FILE);
        if !path.exists() {
            return Ok(None);
        }
        crate::config::read(&path).map(Some)
    }

    /// Keeps these options, served at `bound`, in the run folder `out`.
    pub fn save(&self, out: &Path, bound: SocketAddr) -> Result<()> {
        use anyhow::Context as _;
        let folder = out.join(PERSON_FOLDER);
        std::fs::create_dir_all(&folder)
            .with_context(|| format!("cannot create {}", folder.display()))?;
        let path = folder.join(SERVING_FILE);
        let kept = PersonOptions {
            listen: bound,
            ..self.clone()
        };
        // It holds the token: for its owner's eyes only, from its first byte.
        imitation::files::write_atomically_private(&path, crate::config::write(&kept).as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(())
    }

    /// These options with the token the page needs: the one given, or off loopback one made
    /// at random (128 bits from the system's source).
    pub fn with_token(&self) -> Result<PersonOptions> {
        if self.token.is_some() || self.listen.ip().is_loopback() {
            return Ok(self.clone());
        }
        let mut bytes = [0u8; 16];
        getrandom::fill(&mut bytes)
            .map_err(|e| anyhow::anyhow!("cannot make a token for the page ({e}): give --token"))?;
        let token = bytes.iter().map(|b| format!("{b:02x}")).collect();
        Ok(PersonOptions {
            token: Some(token),
            ..self.clone()
        })
    }

    /// The page's URL for a person to open, served at `bound` (an unspecified address is
    /// shown as loopback, this machine's own way in).
    pub fn url(&self, bound: SocketAddr) -> String {
        let mut shown = bound;
        if bound.ip().is_unspecified() {
            shown.set_ip(std::net::Ipv4Addr::LOCALHOST.into());
        }
        match &self.token {
            Some(token) => format!("http://{shown}/?token={token}"),
            None => format!("http://{shown}/"),
        }
    }

    /// Binds the page's address (before the run writes anything, so that a taken address
    /// leaves no half run folder behind).
    pub fn bind(&self) -> Result<std::net::TcpListener> {
        use anyhow::Context as _;
        std::net::TcpListener::bind(self.listen)
            .with_context(|| format!("cannot listen at {} (--listen)", self.listen))
    }
}

impl Default for PersonOptions {
    fn default() -> Self {
        PersonOptions {
            listen: DEFAULT_LISTEN.parse().expect("a valid address"),
            show_learner: false,
            serve_expert_answers: false,
            token: None,
        }
    }
}

/// A task's expert: a machine (a planner, pure pursuit) or a person, who is shown the frames
/// in a browser ([`Person`]).
pub enum Teacher<E: Env, X> {
    /// The machine expert.
    Machine(X),
    /// A person, with the machine expert beside them for comparison.
    Person(Box<Person<E, X>>),
}

impl<E, X> Teacher<E, X>
where
    E: Env,
    E::State: std::fmt::Debug,
    X: Expert<E> + Send,
{
    /// The person, if it is one, as a run sees it ([`crate::tasks::Task::person`]).
    pub fn sitting(&self) -> Option<&dyn Sitting> {
        match self {
            Teacher::Machine(_) => None,
            Teacher::Person(p) => Some(p.as_ref()),
        }
    }
}

impl<E, X> Expert<E> for Teacher<E, X>
where
    E: Env,
    E::State: std::fmt::Debug,
    X: Expert<E> + Send,
{
    fn act(&self, env: &E, state: &E::State, rng: &mut Rng) -> Action {
        match self {
            Teacher::Machine(x) => x.act(env, state, rng),
            Teacher::Person(p) => p.answer(env, &[asked::Asked::driving(state, None)])[0],
        }
    }

    fn act_at(&self, env: &E, state: &E::State, rng: &mut Rng, query: &Query) -> Action {
        match self {
            Teacher::Machine(x) => x.act_at(env, state, rng, query),
            Teacher::Person(p) => p.answer(env, &[asked::Asked::driving(state, Some(*query))])[0],
        }
    }

    fn watch(
        &self,
        env: &E,
        state: &E::State,
        rng: &mut Rng,
        query: &Query,
        proposed: Action,
    ) -> Action {
        match self {
            Teacher::Machine(x) => x.watch(env, state, rng, query, proposed),
            Teacher::Person(p) => {
                p.answer(env, &[asked::Asked::watching(state, *query, proposed)])[0]
            }
        }
    }

    fn intends(&self, env: &E, state: &E::State, query: &Query) -> Option<Action> {
        match self {
            Teacher::Machine(x) => x.intends(env, state, query),
            Teacher::Person(_) => None,
        }
    }

    fn labels_in_batches(&self) -> bool {
        match self {
            Teacher::Machine(x) => x.labels_in_batches(),
            Teacher::Person(_) => true,
        }
    }

    fn label_all(&self, env: &E, asks: &[Ask<'_, E::State>]) -> Vec<Action> {
        match self {
            Teacher::Machine(x) => x.label_all(env, asks),
            Teacher::Person(p) => {
                let asked: Vec<asked::Asked<'_, E::State>> =
                    asks.iter().map(asked::Asked::labelling).collect();
                p.answer(env, &asked)
            }
        }
    }
}

/// A person as the expert: while a run has its [`Desk`] open, every action asked of it is
/// asked of the person at the page; the machine expert answers beside them, for the
/// comparison in the report (and, with `--serve-expert-answers`, for a script in their
/// place).
pub struct Person<E: Env, X> {
    /// The machine expert the person's answers are compared with.
    pub machine: X,
    /// Draws a state as the page shows it.
    pub picture: fn(&E, &E::State) -> Result<image::RgbaImage>,
    desk: Mutex<Option<Desk>>,
}

impl<E: Env, X> Person<E, X> {
    /// A person beside `machine`, their frames drawn by `picture`; no desk is open yet.
    pub fn new(machine: X, picture: fn(&E, &E::State) -> Result<image::RgbaImage>) -> Self {
        Person {
            machine,
            picture,
            desk: Mutex::new(None),
        }
    }
}

impl<E, X> Person<E, X>
where
    E: Env,
    E::State: std::fmt::Debug,
    X: Expert<E>,
{
    /// The person's answers to `asked`, in order: from the labels kept in the run's folder
    /// where it has them, from the page for the others (this waits for the person).
    fn answer(&self, env: &E, asked: &[asked::Asked<'_, E::State>]) -> Vec<Action> {
        let mut desk = self.desk.lock().unwrap_or_else(|e| e.into_inner());
        let desk = desk.as_mut().expect(
            "the person expert was asked for an action without an open desk: only an \
             experiment run (`kart`, `mario`) opens one",
        );
        desk.answer(env, self, asked)
    }
}

/// What an experiment run does with a task's person, whatever its game.
pub trait Sitting: Sync {
    /// Serves the page on `listener` and makes the run's folder `out` the home of the labels
    /// (read back when `resume`); `iterations` and `rate` are shown on the page.
    fn open(
        &self,
        out: &Path,
        listener: std::net::TcpListener,
        options: &PersonOptions,
        iterations: u32,
        rate: f64,
        action: imitation::ActionSpace,
    ) -> Result<SocketAddr>;
    /// Tells the page which algorithm the run trains now.
    fn starting(&self, algorithm: &str);
    /// Writes the table and picture of the person against the machine expert.
    fn write_summary(&self, out: &Path) -> Result<()>;
    /// Tells the page that the run needs no more actions.
    fn close(&self);
}

impl<E, X> Sitting for Person<E, X>
where
    E: Env,
    E::State: std::fmt::Debug,
    X: Expert<E> + Send,
{
    fn open(
        &self,
        out: &Path,
        listener: std::net::TcpListener,
        options: &PersonOptions,
        iterations: u32,
        rate: f64,
        action: imitation::ActionSpace,
    ) -> Result<SocketAddr> {
        let desk = Desk::open(out, listener, options, iterations, rate, action)?;
        let address = desk.address();
        *self.desk.lock().unwrap_or_else(|e| e.into_inner()) = Some(desk);
        Ok(address)
    }

    fn starting(&self, algorithm: &str) {
        if let Some(desk) = self.desk.lock().unwrap_or_else(|e| e.into_inner()).as_mut() {
            desk.algorithm = algorithm.to_string();
        }
    }

    fn write_summary(&self, out: &Path) -> Result<()> {
        match &*self.desk.lock().unwrap_or_else(|e| e.into_inner()) {
            Some(desk) => summary::write(out, desk.store()),
            None => Ok(()),
        }
    }

    fn close(&self) {
        // Dropping the desk drops the end of the page's requests: the server answers
        // `{"done": true}` from then on. A moment for the page's waiting request to hear it
        // before the command ends.
        if self
            .desk
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
            .is_some()
        {
            std::thread::sleep(std::time::Duration::from_millis(300));
        }
    }
}

/// A fingerprint of a state (FNV-1a over its `Debug` text): what a label is kept under, with
/// where it was asked, so that the same state met again at the same place (the first
/// iteration of two algorithms, a resumed run's replay) is answered from the label the person
/// gave it ([`store`]).
pub fn fingerprint<S: std::fmt::Debug>(state: &S) -> u64 {
    use std::fmt::Write as _;
    struct Fnv(u64);
    impl std::fmt::Write for Fnv {
        fn write_str(&mut self, s: &str) -> std::fmt::Result {
            for &b in s.as_bytes() {
                self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
            }
            Ok(())
        }
    }
    let mut hash = Fnv(0xcbf2_9ce4_8422_2325);
    write!(hash, "{state:?}").expect("hashing does not fail");
    hash.0
}
