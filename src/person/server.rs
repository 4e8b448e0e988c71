//! The person's page and its JSON API, served by axum on a thread of its own. The server
//! holds no state of the run: each request is passed to the run's thread
//! ([`Work`]) and answered with what it says; once the run has closed its
//! desk, every request hears `{"done": true}`.
//!
//! - Every request whose `Host` is not the server's address gets 421 ([`host_is_ours`]).
//! - `GET /`: the page (from the binary; nothing is fetched from elsewhere).
//! - `GET /api/next`: the frame that needs an action, `{"done": false, "id", "mode", "iteration",
//!   "index", "of", "image", ...}`; `{"done": true}` once the run needs no more; `{"done":
//!   false, "busy": true}` after 20 s of the run being busy elsewhere (ask again).
//! - `GET /api/frames`: the open request's frames and their labels so far.
//! - `GET /api/frame/ID.png`: a frame's picture.
//! - `POST /api/label`: `{"id", "steering"}` or `{"id", "buttons": [left, right, jump, speed]}`;
//!   404 for an unknown id, 409 for a frame the run has gone past (or one labelled before this
//!   batch opened), 413 for a body over 64 KiB, 400 for a value out of range or a body that
//!   does not parse, 500 when the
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

/// The largest request body taken (a label is some 60 bytes); a larger one gets 413.
pub const MAX_BODY_BYTES: usize = 64 << 10;

/// The page, built into the binary.
const PAGE: &str = include_str!("page.html");

/// Starts serving on `listener` (already bound, so that a taken address is refused before
/// the run starts), passing requests to `work`.
pub fn serve(
    listener: std::net::TcpListener,
    work: Sender<Work>,
    expert_answers: bool,
    token: Option<String>,
) -> Result<()> {
    listener
        .set_nonblocking(true)
        .context("cannot serve the person's page")?;
    let listening = listener
        .local_addr()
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
    let app = app
        .fallback(no_such_request)
        .method_not_allowed_fallback(no_such_method)
        .with_state(work)
        .layer(axum::extract::DefaultBodyLimit::max(MAX_BODY_BYTES))
        .layer(axum::middleware::from_fn_with_state(
            std::sync::Arc::new(token),
            only_with_the_token,
        ))
        .layer(axum::middleware::from_fn_with_state(
            listening,
            only_our_host,
        ));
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
                        if let Err(e) = axum::serve(IdleClosing(listener), app).await {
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

/// Answers only requests whose `Host` is the address the server listens on: a page of
/// another site whose name was re-pointed at this machine (DNS rebinding) is refused with 421.
async fn only_our_host(
    State(listening): State<std::net::SocketAddr>,
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    let host = request
        .headers()
        .get(header::HOST)
        .and_then(|h| h.to_str().ok());
    match host {
        Some(host) if host_is_ours(host, listening) => next.run(request).await,
        _ => (
            StatusCode::MISDIRECTED_REQUEST,
            Json(json!({ "error": format!(
                "this server answers the Host {} (or localhost on a loopback or unspecified \
                 address), not {}",
                listening,
                host.map_or("a request without one".to_string(), |h| format!("`{h}`"))
            ) })),
        )
            .into_response(),
    }
}

/// The cookie the page keeps its token in, once opened with `?token=`.
const TOKEN_COOKIE: &str = "dagger_lab_token";

/// Answers, where the run has a token, only requests that carry it: as
/// `Authorization: Bearer TOKEN`, the page's cookie, or `?token=TOKEN` (which sets the
/// cookie, so that the page's own requests and pictures carry it); others get 401.
async fn only_with_the_token(
    State(token): State<std::sync::Arc<Option<String>>>,
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    let Some(token) = token.as_deref() else {
        return next.run(request).await;
    };
    let headers = request.headers();
    let text = |name| {
        headers
            .get(name)
            .and_then(|h: &header::HeaderValue| h.to_str().ok())
    };
    let bearer = text(header::AUTHORIZATION).and_then(|a| a.strip_prefix("Bearer "));
    let cookie = cookie(headers, TOKEN_COOKIE);
    let query = request.uri().query().and_then(|q| {
        q.split('&')
            .filter_map(|kv| kv.split_once('='))
            .find(|(k, _)| *k == "token")
            .map(|(_, v)| v)
    });
    let matches = |given: Option<&str>| given.is_some_and(|g| same_token(g, token));
    if matches(bearer) || matches(cookie) {
        return next.run(request).await;
    }
    if matches(query) {
        let mut response = next.run(request).await;
        let cookie = format!("{TOKEN_COOKIE}={token}; Path=/; HttpOnly; SameSite=Strict");
        if let Ok(value) = header::HeaderValue::from_str(&cookie) {
            response.headers_mut().append(header::SET_COOKIE, value);
        }
        return response;
    }
    (
        StatusCode::UNAUTHORIZED,
        Json(
            json!({ "error": "this run's page needs its token: open the URL the run printed \
            (http://HOST:PORT/?token=TOKEN), or send Authorization: Bearer TOKEN" }),
        ),
    )
        .into_response()
}

/// Whether `given` is `token`, compared in a time that does not depend on where they differ.
fn same_token(given: &str, token: &str) -> bool {
    given.len() == token.len()
        && given
            .bytes()
            .zip(token.bytes())
            .fold(0u8, |acc, (a, b)| acc | (a ^ b))
            == 0
}

/// Whether a `Host` header names the address the server listens on: its port, and its IP,
/// `localhost` on a loopback or unspecified (`0.0.0.0`) address, any IP literal on an
/// unspecified one; never another name, which could be anyone's.
pub fn host_is_ours(host: &str, listening: std::net::SocketAddr) -> bool {
    let (name, port) = match host.strip_prefix('[') {
        Some(rest) => match rest.split_once(']') {
            Some((name, after)) => (name, after.strip_prefix(':')),
            None => return false,
        },
        None => match host.rsplit_once(':') {
            Some((name, port)) => (name, Some(port)),
            None => (host, None),
        },
    };
    let port_ok = match port {
        Some(port) => port.parse::<u16>() == Ok(listening.port()),
        None => listening.port() == 80,
    };
    let ip = listening.ip();
    let name_ok = if name.eq_ignore_ascii_case("localhost") {
        ip.is_loopback() || ip.is_unspecified()
    } else {
        match name.parse::<std::net::IpAddr>() {
            Ok(asked) => {
                ip.is_unspecified() || asked == ip || (ip.is_loopback() && asked.is_loopback())
            }
            Err(_) => false,
        }
    };
    port_ok && name_ok
}

/// How long a connection may send and take nothing before it is closed: a client that
/// opens connections and sends half a request holds nothing for long (longer than
/// [`PATIENCE`], which a request for the next frame may wait).
pub const IDLE: std::time::Duration = std::time::Duration::from_secs(30);

/// The page's listener, whose connections close after [`IDLE`] without a byte either way.
struct IdleClosing(tokio::net::TcpListener);

impl axum::serve::Listener for IdleClosing {
    type Io = IdleStream;
    type Addr = std::net::SocketAddr;

    async fn accept(&mut self) -> (IdleStream, std::net::SocketAddr) {
        let (stream, address) = axum::serve::Listener::accept(&mut self.0).await;
        let stream = IdleStream {
            stream,
            deadline: Box::pin(tokio::time::sleep(IDLE)),
        };
        (stream, address)
    }

    fn local_addr(&self) -> std::io::Result<std::net::SocketAddr> {
        self.0.local_addr()
    }
}

/// A connection that fails with `TimedOut` once [`IDLE`] passes with nothing read or written.
struct IdleStream {
    stream: tokio::net::TcpStream,
    deadline: std::pin::Pin<Box<tokio::time::Sleep>>,
}

impl IdleStream {
    /// What a read or write came to: progress moves the deadline on; waiting past it fails.
    fn settle<T>(
        &mut self,
        cx: &mut std::task::Context<'_>,
        polled: std::task::Poll<std::io::Result<T>>,
    ) -> std::task::Poll<std::io::Result<T>> {
        use std::future::Future as _;
        use std::task::Poll;
        match polled {
            Poll::Ready(result) => {
                let next = tokio::time::Instant::now() + IDLE;
                self.deadline.as_mut().reset(next);
                Poll::Ready(result)
            }
            Poll::Pending => match self.deadline.as_mut().poll(cx) {
                Poll::Ready(()) => Poll::Ready(Err(std::io::Error::new(
                    std::io::ErrorKind::TimedOut,
                    "the client sent and took nothing for too long",
                ))),
                Poll::Pending => Poll::Pending,
            },
        }
    }
}

impl tokio::io::AsyncRead for IdleStream {
    fn poll_read(
        mut self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
        buf: &mut tokio::io::ReadBuf<'_>,
    ) -> std::task::Poll<std::io::Result<()>> {
        let polled = std::pin::Pin::new(&mut self.stream).poll_read(cx, buf);
        self.settle(cx, polled)
    }
}

impl tokio::io::AsyncWrite for IdleStream {
    fn poll_write(
        mut self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
        buf: &[u8],
    ) -> std::task::Poll<std::io::Result<usize>> {
        let polled = std::pin::Pin::new(&mut self.stream).poll_write(cx, buf);
        self.settle(cx, polled)
    }

    fn poll_flush(
        mut self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<std::io::Result<()>> {
        std::pin::Pin::new(&mut self.stream).poll_flush(cx)
    }

    fn poll_shutdown(
        mut self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<std::io::Result<()>> {
        std::pin::Pin::new(&mut self.stream).poll_shutdown(cx)
    }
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

async fn no_such_request(uri: axum::http::Uri) -> Response {
    refused(Refusal {
        status: 404,
        message: format!("no such request: {uri} (the page's API is in docs/person.md)"),
    })
}

async fn no_such_method(method: axum::http::Method, uri: axum::http::Uri) -> Response {
    refused(Refusal {
        status: 405,
        message: format!("{uri} does not take {method} (the page's API is in docs/person.md)"),
    })
}

async fn page(headers: axum::http::HeaderMap) -> Response {
    let mut response = ([(header::CONTENT_TYPE, "text/html; charset=utf-8")], PAGE).into_response();
    // Each page opened is a client of its own, for the frames it is given and its undo.
    if cookie(&headers, CLIENT_COOKIE).is_none() {
        let mut bytes = [0u8; 8];
        if getrandom::fill(&mut bytes).is_ok() {
            let id: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
            let value = format!("{CLIENT_COOKIE}={id}; Path=/; HttpOnly; SameSite=Strict");
            if let Ok(value) = header::HeaderValue::from_str(&value) {
                response.headers_mut().append(header::SET_COOKIE, value);
            }
        }
    }
    response
}

async fn next(State(work): State<Sender<Work>>, headers: axum::http::HeaderMap) -> Response {
    let client = client_of(&headers);
    match ask(&work, |reply| Work::Next(client, reply)).await {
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
    headers: axum::http::HeaderMap,
    body: Result<Json<LabelPost>, axum::extract::rejection::JsonRejection>,
) -> Response {
    let client = client_of(&headers);
    match body {
        Ok(Json(post)) => answered(ask(&work, |reply| Work::Label(post, client, reply)).await),
        // A body past the limit is 413 (axum's own status for it), anything else 400.
        Err(rejection) => refused(Refusal {
            status: match rejection.status() {
                StatusCode::PAYLOAD_TOO_LARGE => 413,
                _ => 400,
            },
            message: format!("{}: {}", rejection.body_text(), super::api::POST_FORMAT),
        }),
    }
}

async fn undo(State(work): State<Sender<Work>>, headers: axum::http::HeaderMap) -> Response {
    let client = client_of(&headers);
    answered(ask(&work, |reply| Work::Undo(client, reply)).await)
}

/// The cookie that tells two pages apart ([`super::api::Client`]).
const CLIENT_COOKIE: &str = "dagger_lab_client";

/// The value of the cookie `name` in `headers`, if it is there.
fn cookie<'a>(headers: &'a axum::http::HeaderMap, name: &str) -> Option<&'a str> {
    headers
        .get_all(header::COOKIE)
        .iter()
        .filter_map(|h| h.to_str().ok())
        .flat_map(|c| c.split(';'))
        .filter_map(|kv| kv.trim().split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v)
}

/// Which page a request comes from (its client cookie; "" without one).
fn client_of(headers: &axum::http::HeaderMap) -> super::api::Client {
    cookie(headers, CLIENT_COOKIE)
        .unwrap_or_default()
        .to_string()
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
            status: 400,
            message: format!("{}: ask /api/expert?id=N", rejection.body_text()),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::host_is_ours;

    #[test]
    fn only_the_hosts_the_server_listens_on_are_served() {
        let loopback = "127.0.0.1:8123".parse().unwrap();
        for host in [
            "127.0.0.1:8123",
            "localhost:8123",
            "LocalHost:8123",
            "[::1]:8123",
        ] {
            assert!(host_is_ours(host, loopback), "{host}");
        }
        for host in [
            "attacker.example:8123",
            "127.0.0.1:8124",
            "127.0.0.1",
            "localhost",
            "10.0.0.2:8123",
            "[::1]",
            "[::1:8123",
            "",
            "127.0.0.1:notaport",
            "localhost.attacker.example:8123",
        ] {
            assert!(!host_is_ours(host, loopback), "{host}");
        }
        let any = "0.0.0.0:80".parse().unwrap();
        for host in ["10.1.2.3", "10.1.2.3:80", "localhost", "[fe80::1]:80"] {
            assert!(host_is_ours(host, any), "{host}");
        }
        assert!(!host_is_ours("box.example", any));
        let one = "192.168.1.5:9000".parse().unwrap();
        assert!(host_is_ours("192.168.1.5:9000", one));
        assert!(!host_is_ours("localhost:9000", one));
        assert!(!host_is_ours("192.168.1.6:9000", one));
    }
}
