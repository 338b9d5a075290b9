//! The HTTP side: one page and one WebSocket, both behind a random token.
//!
//! `GET /?token=T` serves the page ([`PAGE`]); `GET /ws?token=T` upgrades
//! to the WebSocket a [`Session`] renders into. Any other token (or none)
//! gets `403 Forbidden`, so another user of the machine, or a web page in
//! the user's own browser, cannot drive the renderer without the URL.

use crate::protocol::{ClientMessage, Hello, SurfaceInfo};
use crate::session::{Outgoing, Request, Session};
use crate::state::Source;
use axum::extract::ws::rejection::WebSocketUpgradeRejection;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{Query, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use std::collections::HashMap;
use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;
use tokio::sync::{mpsc, oneshot};

/// The page: plain HTML, CSS and JavaScript, embedded in the binary.
pub const PAGE: &str = include_str!("page.html");

/// Where to listen.
#[derive(Clone, Copy, Debug)]
pub struct ViewOptions {
    /// The address to bind (default 127.0.0.1: this machine only).
    pub host: IpAddr,
    /// The port; 0 picks a free one.
    pub port: u16,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self { host: IpAddr::from([127, 0, 0, 1]), port: 0 }
    }
}

/// Why the viewer could not start.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// Binding the address failed (in use, not permitted, not local).
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address asked for.
        addr: SocketAddr,
        /// Why.
        source: std::io::Error,
    },
    /// The operating system gave no random bytes for the token, or no thread.
    #[error("starting the viewer: {0}")]
    Start(String),
}

/// A running viewer: the server thread and its URL.
pub struct Viewer {
    url: String,
    addr: SocketAddr,
    stop: Option<oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

struct App {
    source: Arc<Source>,
    token: String,
}

impl Viewer {
    /// Binds `opts`' address and serves `source` from a background thread
    /// until [`stop`](Self::stop) (or drop).
    ///
    /// # Errors
    /// [`ViewError::Bind`] if the address cannot be bound,
    /// [`ViewError::Start`] if no token or thread could be made.
    pub fn start(source: Source, opts: &ViewOptions) -> Result<Self, ViewError> {
        let addr = SocketAddr::new(opts.host, opts.port);
        let listener = std::net::TcpListener::bind(addr).map_err(|source| ViewError::Bind { addr, source })?;
        listener.set_nonblocking(true).map_err(|source| ViewError::Bind { addr, source })?;
        let local = listener.local_addr().map_err(|source| ViewError::Bind { addr, source })?;
        let token = new_token()?;
        let url = format!("http://{local}/?token={token}");
        let app = Arc::new(App { source: Arc::new(source), token });
        let (stop, stopped) = oneshot::channel::<()>();
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(|e| ViewError::Start(format!("the async runtime: {e}")))?;
        let thread = std::thread::Builder::new()
            .name("dsr-view server".into())
            .spawn(move || {
                runtime.block_on(async move {
                    let Ok(listener) = tokio::net::TcpListener::from_std(listener) else { return };
                    let router = Router::new()
                        .route("/", get(page))
                        .route("/ws", get(socket))
                        .fallback(|| async { StatusCode::NOT_FOUND })
                        .with_state(app);
                    tokio::select! {
                        _ = axum::serve(listener, router) => {}
                        _ = stopped => {}
                    }
                });
            })
            .map_err(|e| ViewError::Start(format!("the server thread: {e}")))?;
        Ok(Self { url, addr: local, stop: Some(stop), thread: Some(thread) })
    }

    /// The page's URL, token included.
    pub fn url(&self) -> &str {
        &self.url
    }

    /// The address bound (the port chosen when 0 was asked for).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Stops serving: the listener closes and every connection with it.
    pub fn stop(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        self.shutdown();
    }
}

/// 128 random bits as 32 hexadecimal digits.
fn new_token() -> Result<String, ViewError> {
    let mut b = [0u8; 16];
    getrandom::fill(&mut b).map_err(|e| ViewError::Start(format!("no random bytes for the token: {e}")))?;
    Ok(b.iter().map(|x| format!("{x:02x}")).collect())
}

impl App {
    /// Whether the query carries the token (compared in constant time).
    fn allowed(&self, q: &HashMap<String, String>) -> bool {
        let Some(t) = q.get("token") else { return false };
        t.len() == self.token.len() && t.bytes().zip(self.token.bytes()).fold(0u8, |a, (x, y)| a | (x ^ y)) == 0
    }
}

fn forbidden() -> Response {
    (StatusCode::FORBIDDEN, "403 Forbidden: this viewer needs the token of the URL dsr printed\n").into_response()
}

async fn page(State(app): State<Arc<App>>, Query(q): Query<HashMap<String, String>>) -> Response {
    if !app.allowed(&q) {
        return forbidden();
    }
    (
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CACHE_CONTROL, "no-store"),
            // the token is in the URL: never send it on
            (header::REFERRER_POLICY, "no-referrer"),
        ],
        PAGE,
    )
        .into_response()
}

async fn socket(
    State(app): State<Arc<App>>,
    Query(q): Query<HashMap<String, String>>,
    ws: Result<WebSocketUpgrade, WebSocketUpgradeRejection>,
) -> Response {
    // the token first: without it, even a malformed request learns nothing
    if !app.allowed(&q) {
        return forbidden();
    }
    match ws {
        Ok(ws) => ws.on_upgrade(move |s| connection(s, app)),
        Err(e) => e.into_response(),
    }
}

/// One page: the hello, then inputs in and frames out until either side closes.
async fn connection(mut ws: WebSocket, app: Arc<App>) {
    let (tx, mut rx) = mpsc::channel::<Outgoing>(2);
    let Ok(session) = Session::start(app.source.clone(), tx) else { return };
    let source = &app.source;
    let hello = Hello {
        kind: "hello",
        width: source.scene.width,
        height: source.scene.height,
        input: source.initial_input(),
        surfaces: source
            .scene
            .surfaces
            .iter()
            .map(|s| {
                let v = &source.scene.volumes[s.volume];
                let (min, max) = v.grid().finite_range().unwrap_or((0.0, 1.0));
                SurfaceInfo { volume: v.name.clone(), min: f64::from(min), max: f64::from(max) }
            })
            .collect(),
        scene_size: {
            let (lo, hi) = source.scene.world_bounds();
            (hi - lo).max_element().max(1e-6)
        },
    };
    let Ok(text) = serde_json::to_string(&hello) else { return };
    if ws.send(Message::Text(text.into())).await.is_err() {
        return;
    }
    loop {
        tokio::select! {
            m = ws.recv() => match m {
                Some(Ok(Message::Text(t))) => match serde_json::from_str::<ClientMessage>(&t) {
                    Ok(ClientMessage::Input(i)) => session.submit(*i),
                    Ok(ClientMessage::Pick { x, y }) => session.request(Request::Pick(x, y)),
                    Ok(ClientMessage::Toml) => session.request(Request::Toml),
                    Err(e) => {
                        let msg = serde_json::json!({ "type": "error", "message": format!("bad message: {e}") });
                        if ws.send(Message::Text(msg.to_string().into())).await.is_err() {
                            break;
                        }
                    }
                },
                Some(Ok(Message::Close(_))) | None | Some(Err(_)) => break,
                Some(Ok(_)) => {}
            },
            o = rx.recv() => match o {
                Some(Outgoing::Frame(b)) => {
                    if ws.send(Message::Binary(b.into())).await.is_err() {
                        break;
                    }
                }
                Some(Outgoing::Text(t)) => {
                    if ws.send(Message::Text(t.into())).await.is_err() {
                        break;
                    }
                }
                None => break,
            },
        }
    }
    drop(rx);
    drop(session);
}
