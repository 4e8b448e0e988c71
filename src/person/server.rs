//! The person's page and its JSON API, served by axum on a thread of its own. The server
//! holds no state of the run: each request is passed to the run's thread
//! ([`Work`]) and answered with what it says; once the run has closed its
//! desk, every request hears `{"done": true}`.
//!
//! - `GET /`: the page (from the binary; nothing is fetched from elsewhere).
//! - `GET /api/next`: the frame that needs an action, `{"done": false, "id", "mode", "iteration",
//!   "index", "of", "image", ...}`; `{"done": true}` once the run needs no more; `{"done":
//!   false, "busy": true}` after 20 s of the run being busy elsewhere (ask again).
//! - `GET /api/frames`: the open request's frames and their labels so far.
//! - `GET /api/frame/ID.png`: a frame's picture.
//! - `POST /api/label`: `{"id", "steering"}` or `{"id", "buttons": [left, right, jump, speed]}`;
//!   404 for an unknown id, 409 for a frame the run has gone past (or one labelled before this
//!   batch opened), 422 for a value out of range or a body that does not parse, 500 when the
//!   label could not be written (post it again), 503 when the run was busy for 20 s, 410 once
//!   the run needs no more.
//! - `POST /api/undo`: withdraws the last label given in the open batch of the learner's frames.
//! - `GET /api/expert?id=N`: the machine expert's action, only with `--serve-expert-answers`.

use std::sync::mpsc::Sender;

use anyhow::{Context, Result};
use axum::extract::{Path, Query, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde_json::{json, Value};
use tokio::sync::oneshot;

use super::api::{LabelPost, Refusal, Work, PATIENCE};

/// The page, built into the binary.
const PAGE: &str = include_str!("page.html");

/// Starts serving on `listener` (already bound, so that a taken address is refused before
/// the run starts), passing requests to `work`.
pub fn serve(
    listener: std::net::TcpListener,
    work: Sender<Work>,
    expert_answers: bool,
) -> Result<()> {
    listener
        .set_nonblocking(true)
        .context("cannot serve the person's page")?;
    let mut app = Router::new()
        .route("/", get(page))
        .route("/api/next", get(next))
        .route("/api/frames", get(frames))
        .route("/api/frame/{file}", get(frame))
        .route("/api/label", post(label))
        .route("/api/undo", post(undo));
    if expert_answers {
        app = app.route("/api/expert", get(machine_answer));
    }
    let app = app.with_state(work);
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("cannot start the person page's server")?;
    std::thread::Builder::new()
        .name("person-page".into())
        .spawn(move || {
            runtime.block_on(async move {
                match tokio::net::TcpListener::from_std(listener) {
                    Ok(listener) => {
                        if let Err(e) = axum::serve(listener, app).await {
                            eprintln!("person: the page's server stopped: {e}");
                        }
                    }
                    Err(e) => eprintln!("person: cannot serve the page: {e}"),
                }
            })
        })
        .context("cannot start the person page's server")?;
    Ok(())
}

/// What a request to the run came back with.
enum Answer<T> {
    Given(T),
    /// The run did not answer within [`PATIENCE`].
    Busy,
    /// The run has closed its desk.
    Done,
}

/// Passes a request to the run and waits for its answer, at most [`PATIENCE`].
async fn ask<T>(work: &Sender<Work>, make: impl FnOnce(oneshot::Sender<T>) -> Work) -> Answer<T> {
    let (reply, answer) = oneshot::channel();
    if work.send(make(reply)).is_err() {
        return Answer::Done;
    }
    match tokio::time::timeout(PATIENCE, answer).await {
        Ok(Ok(value)) => Answer::Given(value),
        Ok(Err(_)) => Answer::Done,
        Err(_) => Answer::Busy,
    }
}

fn done() -> Response {
    Json(json!({ "done": true })).into_response()
}

fn busy() -> Response {
    (
        StatusCode::SERVICE_UNAVAILABLE,
        Json(json!({ "done": false, "busy": true, "error": "the lab is busy (fitting, testing): ask again" })),
    )
        .into_response()
}

fn refused(refusal: Refusal) -> Response {
    let status = StatusCode::from_u16(refusal.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
    (status, Json(json!({ "error": refusal.message }))).into_response()
}

fn answered(answer: Answer<Result<Value, Refusal>>) -> Response {
    match answer {
        Answer::Given(Ok(value)) => Json(value).into_response(),
        Answer::Given(Err(refusal)) => refused(refusal),
        Answer::Busy => busy(),
        Answer::Done => (
            StatusCode::GONE,
            Json(json!({ "done": true, "error": "the run needs no more actions" })),
        )
            .into_response(),
    }
}

async fn page() -> Response {
    ([(header::CONTENT_TYPE, "text/html; charset=utf-8")], PAGE).into_response()
}

async fn next(State(work): State<Sender<Work>>) -> Response {
    match ask(&work, Work::Next).await {
        Answer::Given(value) => Json(value).into_response(),
        Answer::Busy => Json(json!({ "done": false, "busy": true })).into_response(),
        Answer::Done => done(),
    }
}

async fn frames(State(work): State<Sender<Work>>) -> Response {
    match ask(&work, Work::Frames).await {
        Answer::Given(value) => Json(value).into_response(),
        Answer::Busy => busy(),
        Answer::Done => done(),
    }
}

async fn frame(State(work): State<Sender<Work>>, Path(file): Path<String>) -> Response {
    let Some(id) = file
        .strip_suffix(".png")
        .and_then(|n| n.parse::<u64>().ok())
    else {
        return refused(Refusal {
            status: 404,
            message: format!("no frame `{file}`: frames are /api/frame/ID.png"),
        });
    };
    match ask(&work, |reply| Work::Image(id, reply)).await {
        Answer::Given(Ok(png)) => (
            [
                (header::CONTENT_TYPE, "image/png"),
                (header::CACHE_CONTROL, "no-store"),
            ],
            png,
        )
            .into_response(),
        Answer::Given(Err(refusal)) => refused(refusal),
        Answer::Busy => busy(),
        Answer::Done => refused(Refusal {
            status: 410,
            message: "the run needs no more actions".into(),
        }),
    }
}

async fn label(
    State(work): State<Sender<Work>>,
    body: Result<Json<LabelPost>, axum::extract::rejection::JsonRejection>,
) -> Response {
    match body {
        Ok(Json(post)) => answered(ask(&work, |reply| Work::Label(post, reply)).await),
        Err(rejection) => refused(Refusal {
            status: 422,
            message: format!("{}: {}", rejection.body_text(), super::api::POST_FORMAT),
        }),
    }
}

async fn undo(State(work): State<Sender<Work>>) -> Response {
    answered(ask(&work, Work::Undo).await)
}

/// `?id=N`.
#[derive(serde::Deserialize)]
struct FrameId {
    id: u64,
}

async fn machine_answer(
    State(work): State<Sender<Work>>,
    query: Result<Query<FrameId>, axum::extract::rejection::QueryRejection>,
) -> Response {
    match query {
        Ok(Query(FrameId { id })) => {
            answered(ask(&work, |reply| Work::MachineAnswer(id, reply)).await)
        }
        Err(rejection) => refused(Refusal {
            status: 422,
            message: format!("{}: ask /api/expert?id=N", rejection.body_text()),
        }),
    }
}
