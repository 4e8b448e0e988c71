//! The run's side of the conversation with the person's page. The run's thread, when it needs
//! actions, opens a request (one frame while the person drives; the learner's visited frames
//! of a batch of episodes while they label), then answers the page's requests ([`Work`],
//! passed on by the [`server`](super::server)) until every frame of the request has its
//! label: it draws frames, checks and records labels, withdraws them on undo. The game is
//! touched on this thread only.

use std::net::SocketAddr;
use std::path::Path;
use std::sync::mpsc::{Receiver, Sender};
use std::time::Instant;

use anyhow::Result;
use imitation::{Action, ActionSpace, Env, Expert, Query, Split};
use serde_json::{json, Value};

use super::api::{mode_name, split_name, ActionKind, Client, LabelPost, Refusal, Work};
use super::asked::Asked;
use super::store::{Key, Row, Store};
use super::{fingerprint, Person, PersonOptions};

/// How long a frame given to one page is kept from the others (a page that stopped answering
/// gives its frames back after it).
pub const LEASE: std::time::Duration = std::time::Duration::from_secs(60);

/// The run's end of the page: the work the server passes on, the labels kept, and what the
/// page shows besides the frame.
pub struct Desk {
    /// The algorithm the run trains now, for the page.
    pub algorithm: String,
    work: Receiver<Work>,
    address: SocketAddr,
    store: Store,
    options: PersonOptions,
    kind: ActionKind,
    iterations: u32,
    rate: f64,
    next_id: u64,
    /// The first id this sitting gave: one below it the run never gave (in this sitting).
    first_id: u64,
    opened: Instant,
    /// The episode driven now (split, iteration, index) and the decisions seen in it, and
    /// the length of the last one driven before it: the page's estimate of the frames a lap.
    driving: Option<((Split, u32, u64), u32)>,
    last_driven: Option<u32>,
}

/// A frame of the open request.
struct Open {
    id: u64,
    /// Its place in the request's `asked`.
    index: usize,
    key: Key,
    label: Option<Action>,
    /// Whether its label was kept from before the request opened (an algorithm before this
    /// one used it, or a sitting before a resume): it cannot be changed here.
    before: bool,
    machine: Option<Action>,
}

impl Desk {
    /// Reads the labels kept in `out` (none on a fresh run), keeps how the page is served
    /// and serves it on `listener`.
    pub fn open(
        out: &Path,
        listener: std::net::TcpListener,
        options: &PersonOptions,
        iterations: u32,
        rate: f64,
        space: ActionSpace,
    ) -> Result<Desk> {
        let kind = ActionKind::of(space)?;
        let store = Store::open(&out.join(super::PERSON_FOLDER), kind)?;
        let address = listener.local_addr()?;
        options.save(out, address)?;
        let (sender, work): (Sender<Work>, Receiver<Work>) = std::sync::mpsc::channel();
        super::server::serve(
            listener,
            sender,
            options.serve_expert_answers,
            options.token.clone(),
        )?;
        // Ids unique across sittings, so that a page left open while the lab was stopped and
        // resumed cannot take a new frame for an old one (and small enough for a JavaScript
        // number: about 1.8e15).
        let first_id = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(1, |d| d.as_millis() as u64 * 1000);
        Ok(Desk {
            algorithm: String::new(),
            work,
            address,
            store,
            options: options.clone(),
            kind,
            iterations,
            rate,
            next_id: first_id,
            first_id,
            opened: Instant::now(),
            driving: None,
            last_driven: None,
        })
    }

    /// Where the page is served.
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// The labels kept.
    pub fn store(&self) -> &Store {
        &self.store
    }

    /// The person's answers to `asked`: those kept from before, and the others from the page.
    pub fn answer<E, X>(
        &mut self,
        env: &E,
        person: &Person<E, X>,
        asked: &[Asked<'_, E::State>],
    ) -> Vec<Action>
    where
        E: Env,
        E::State: std::fmt::Debug,
        X: Expert<E>,
    {
        let drives = asked.iter().all(|a| a.query.is_none_or(|q| q.drives));
        if drives {
            self.note_driving(asked.first().and_then(|a| a.query));
        }
        let mut frames: Vec<Open> = Vec::with_capacity(asked.len());
        for (index, a) in asked.iter().enumerate() {
            let key = Key::new(fingerprint(a.state), a.query);
            let label = self.store.label(key);
            frames.push(Open {
                id: self.next_id,
                index,
                key,
                label,
                before: label.is_some(),
                machine: None,
            });
            self.next_id += 1;
        }
        // Who labelled each label given in this request, in order, for each asker's undo; and
        // which page each frame was last given to, and when (two pages get frames of their own).
        let mut given: Vec<(Client, u64)> = Vec::new();
        let mut leases: Vec<Option<(Client, Instant)>> = vec![None; frames.len()];
        while frames.iter().any(|f| f.label.is_none()) {
            let work = self
                .work
                .recv()
                .expect("the person's page server stopped: its thread ended");
            // Work whose asker has gone (the page waited no longer, and heard "busy") is not
            // done: the page asks again, and a label it believes refused is not kept.
            if work.abandoned() {
                continue;
            }
            match work {
                Work::Next(client, reply) => {
                    let free =
                        |k: usize| frames[k].label.is_none() && !other_page(&leases[k], &client);
                    let answer = match (0..frames.len()).find(|&k| free(k)) {
                        Some(k) => {
                            // A script without a page's cookie takes no frame from
                            // the pages.
                            if !client.is_empty() {
                                leases[k] = Some((client, Instant::now()));
                            }
                            self.next_json(asked, &frames, k, drives)
                        }
                        None => json!({
                            "done": false,
                            "busy": true,
                            "error": "the frames left are another page's: ask again",
                        }),
                    };
                    let _ = reply.send(answer);
                }
                Work::Frames(reply) => {
                    let _ = reply.send(self.frames_json(&frames, drives));
                }
                Work::Image(id, reply) => {
                    let picture = self.open_frame(&frames, id).and_then(|k| {
                        let state = asked[frames[k].index].state;
                        let frame = (person.picture)(env, state).map_err(|e| {
                            Refusal::new(500, format!("cannot draw frame {id}: {e:#}"))
                        })?;
                        png(&frame).map_err(|e| Refusal::new(500, e))
                    });
                    let _ = reply.send(picture);
                }
                Work::Label(post, client, reply) => {
                    let answer = self
                        .open_frame(&frames, post.id)
                        .and_then(|k| claim(&frames[k], &leases[k], &given, &client))
                        .and_then(|()| self.label(env, person, asked, &mut frames, &post, drives));
                    if answer.is_ok() {
                        given.push((client, post.id));
                    }
                    let _ = reply.send(answer);
                }
                Work::Undo(client, reply) => {
                    let answer = self.undo(asked, &mut frames, &mut given, &client, drives);
                    let _ = reply.send(answer);
                }
                Work::MachineAnswer(id, reply) => {
                    let answer = self.open_frame(&frames, id).map(|k| {
                        let action = machine_answer(env, person, &asked[frames[k].index]);
                        frames[k].machine = Some(action);
                        json!({ "id": id, "action": self.kind.to_json(action) })
                    });
                    let _ = reply.send(answer);
                }
            }
        }
        frames
            .iter()
            .map(|f| f.label.expect("every frame is labelled"))
            .collect()
    }

    fn next_json<S>(
        &self,
        asked: &[Asked<'_, S>],
        frames: &[Open],
        k: usize,
        drives: bool,
    ) -> Value {
        let f = &frames[k];
        let a = &asked[f.index];
        let (split, iteration, episode, step) = match a.query {
            Some(q) => (
                split_name(q.episode.split),
                q.episode.iteration,
                Some(q.episode.index),
                Some(q.step),
            ),
            None => ("report", 0, None, None),
        };
        // The learner drives and the person may take over: the page must show its action.
        let watching = drives && a.learner.is_some();
        let mut next = json!({
            "done": false,
            "id": f.id,
            "mode": if watching { "watch" } else { mode_name(drives) },
            "algorithm": self.algorithm,
            "split": split,
            "iteration": iteration,
            "iterations": self.iterations,
            "episode": episode,
            "step": step,
            "index": if drives { step.map_or(0, u64::from) } else { k as u64 },
            "of": if drives { json!(self.last_driven) } else { json!(frames.len()) },
            "left": frames.iter().filter(|f| f.label.is_none()).count(),
            "image": format!("/api/frame/{}.png", f.id),
            "action": match self.kind { ActionKind::Steering => "steering", ActionKind::Buttons(_) => "buttons" },
            "rate": self.rate,
            "labels": self.store.labelled(),
            "seconds": self.opened.elapsed().as_secs_f64(),
        });
        if self.options.show_learner || watching {
            if let Some(learner) = a.learner {
                next["learner"] = self.kind.to_json(learner);
            }
        }
        if let Some(spread) = a.uncertainty {
            next["uncertainty"] = json!(spread);
        }
        next
    }

    fn frames_json(&self, frames: &[Open], drives: bool) -> Value {
        let list: Vec<Value> = frames
            .iter()
            .enumerate()
            .map(|(k, f)| {
                json!({
                    "id": f.id,
                    "index": k,
                    "label": f.label.map(|a| self.kind.to_json(a)),
                })
            })
            .collect();
        json!({ "mode": mode_name(drives), "frames": list })
    }

    /// Follows the episodes driven, for the estimate of a lap's frames.
    fn note_driving(&mut self, query: Option<Query>) {
        let Some(q) = query else { return };
        let episode = (q.episode.split, q.episode.iteration, q.episode.index);
        match &mut self.driving {
            Some((now, seen)) if *now == episode => *seen = (*seen).max(q.step + 1),
            _ => {
                if let Some((_, seen)) = self.driving {
                    self.last_driven = Some(seen);
                }
                self.driving = Some((episode, q.step + 1));
            }
        }
    }

    /// The place of frame `id` in the open request, or why it has none: 409 for a frame
    /// the run has gone past, 404 for an id it never gave (in this sitting: below its first,
    /// or past the last).
    fn open_frame(&self, frames: &[Open], id: u64) -> Result<usize, Refusal> {
        if let Some(k) = frames.iter().position(|f| f.id == id) {
            return Ok(k);
        }
        let first = frames.first().map_or(self.next_id, |f| f.id);
        Err(if (self.first_id..first).contains(&id) {
            Refusal::new(
                409,
                format!("frame {id} has been answered and the run has gone past it"),
            )
        } else {
            Refusal::new(
                404,
                format!("no frame {id}: ask /api/next for the frame that needs an action"),
            )
        })
    }

    /// Writes the label (or, `label` empty, the withdrawal) of frame `k`.
    fn keep<S>(
        &mut self,
        asked: &[Asked<'_, S>],
        frame: &Open,
        drives: bool,
        label: String,
        machine: Option<Action>,
    ) -> Result<()> {
        let row = Row::new(
            self.store.len() as u64,
            &self.algorithm,
            asked[frame.index].query,
            drives,
            frame.key.state,
            label,
            machine.map(|m| self.kind.to_text(m)).unwrap_or_default(),
        );
        self.store.record(frame.key, row)
    }

    fn label<E, X>(
        &mut self,
        env: &E,
        person: &Person<E, X>,
        asked: &[Asked<'_, E::State>],
        frames: &mut [Open],
        post: &LabelPost,
        drives: bool,
    ) -> Result<Value, Refusal>
    where
        E: Env,
        X: Expert<E>,
    {
        let k = self.open_frame(frames, post.id)?;
        if drives && frames[k].label.is_some() {
            return Err(Refusal::new(
                409,
                format!("frame {} was driven past", post.id),
            ));
        }
        if frames[k].before {
            return Err(Refusal::new(
                409,
                format!(
                    "frame {} was labelled before this batch opened (by you, for an earlier \
                     algorithm or before the run was resumed): its label stays",
                    post.id
                ),
            ));
        }
        let action = self
            .kind
            .parse_post(post)
            .map_err(|message| Refusal::new(400, message))?;
        let a = &asked[frames[k].index];
        let machine = match frames[k].machine {
            Some(m) => m,
            None => machine_answer(env, person, a),
        };
        self.keep(
            asked,
            &frames[k],
            drives,
            self.kind.to_text(action),
            Some(machine),
        )
        .map_err(|e| {
            Refusal::new(
                500,
                format!("the label was not kept ({e:#}); post it again"),
            )
        })?;
        let key = frames[k].key;
        frames[k].machine = Some(machine);
        // The same state twice in one request is one frame to the person.
        for f in frames.iter_mut().filter(|f| f.key == key) {
            f.label = Some(action);
        }
        Ok(
            json!({ "ok": true, "id": post.id, "left": frames.iter().filter(|f| f.label.is_none()).count() }),
        )
    }

    fn undo<S>(
        &mut self,
        asked: &[Asked<'_, S>],
        frames: &mut [Open],
        given: &mut Vec<(Client, u64)>,
        client: &Client,
        drives: bool,
    ) -> Result<Value, Refusal> {
        if drives {
            return Err(Refusal::new(
                409,
                "while you drive, the game has gone on from the frame you answered: undo works \
                 on the learner's frames",
            ));
        }
        // The last label given in this batch that still stands (a frame labelled twice is
        // in the list twice).
        let k = loop {
            let place = given
                .iter()
                .rposition(|(c, _)| c == client)
                .ok_or_else(|| {
                    Refusal::new(409, "no label you gave in this batch is left to undo")
                })?;
            let (_, id) = given.remove(place);
            if let Some(k) = frames.iter().position(|f| f.id == id && f.label.is_some()) {
                break k;
            }
        };
        let id = frames[k].id;
        self.keep(asked, &frames[k], drives, String::new(), frames[k].machine)
            .map_err(|e| Refusal::new(500, format!("the undo was not kept ({e:#}); undo again")))?;
        let key = frames[k].key;
        for f in frames.iter_mut().filter(|f| f.key == key) {
            f.label = None;
        }
        Ok(json!({ "ok": true, "id": id }))
    }
}

/// Whether `lease` keeps a frame for a page other than `client`'s (given to it within
/// [`LEASE`]).
fn other_page(lease: &Option<(Client, Instant)>, client: &Client) -> bool {
    lease
        .as_ref()
        .is_some_and(|(page, at)| page != client && at.elapsed() <= LEASE)
}

/// Whether `client` may label `frame`: not one given to another page within [`LEASE`], nor
/// one another page labelled in this request (`given`, who labelled what, in order).
fn claim(
    frame: &Open,
    lease: &Option<(Client, Instant)>,
    given: &[(Client, u64)],
    client: &Client,
) -> Result<(), Refusal> {
    let labelled_by = given
        .iter()
        .rev()
        .find(|(_, id)| *id == frame.id)
        .map(|(c, _)| c);
    if frame.label.is_some() && labelled_by.is_some_and(|c| c != client) {
        return Err(Refusal::new(
            409,
            format!("frame {} was labelled at another page", frame.id),
        ));
    }
    match lease {
        Some((_, at)) if other_page(lease, client) => Err(Refusal::new(
            409,
            format!(
                "frame {} is another page's (given to it {:.0} s ago): ask /api/next for one \
                 of yours",
                frame.id,
                at.elapsed().as_secs_f64()
            ),
        )),
        _ => Ok(()),
    }
}

/// The machine expert's action on `a`, with the randomness the roll-outs give it there.
fn machine_answer<E: Env, X: Expert<E>>(
    env: &E,
    person: &Person<E, X>,
    a: &Asked<'_, E::State>,
) -> Action {
    match a.query {
        Some(q) => {
            let mut rng = imitation::seed::expert_rng(q.episode.seed, q.step);
            person.machine.act_at(env, a.state, &mut rng, &q)
        }
        None => {
            let mut rng = imitation::seed::expert_rng(0, 0);
            person.machine.act(env, a.state, &mut rng)
        }
    }
}

/// A picture as PNG, compressed for speed (it is drawn for one look).
fn png(frame: &image::RgbaImage) -> Result<Vec<u8>, String> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder as _;
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Sub)
        .write_image(
            frame.as_raw(),
            frame.width(),
            frame.height(),
            image::ColorType::Rgba8,
        )
        .map_err(|e| format!("cannot encode a frame: {e}"))?;
    Ok(bytes)
}
