//! The HTTP and WebSocket API (the README's table of endpoints) and the
//! checks every request passes: the Host header on loopback, no foreign
//! Origin, body size limits, security headers.
//!
//! | endpoint | answer |
//! |---|---|
//! | `GET /`, `/app.js`, `/style.css` | the page |
//! | `GET /api/settings` | the settings table as JSON |
//! | `GET /api/scene` | the model shown: name, triangles, framed camera |
//! | `GET /api/models` | the model folder's files |
//! | `POST /api/open?name=REL` | shows a model of the folder (400, 403, 404, 422) |
//! | `POST /api/builtin?name=NAME` | shows a built-in scene |
//! | `POST /api/upload?name=FILE.EXT` | shows an uploaded model (413, 415, 422, 503) |
//! | `GET /api/render?…` | a frame as PNG (`format=npy`: the depth array) (400, 503) |
//! | `GET /ws` | frames over a WebSocket, the latest request winning |

use std::collections::BTreeMap;
use std::panic::AssertUnwindSafe;
use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{DefaultBodyLimit, Query, Request as HttpRequest, State as Shared};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use futures_util::{SinkExt, StreamExt};
use pinhole::{Error, ErrorGroup};
use serde_json::json;
use tokio::sync::watch;

use crate::engine::{self, CameraRequest, Model, Rendered, Request, View};
use crate::paths::Refused;
use crate::State;

const INDEX: &str = include_str!("page/index.html");
const APP_JS: &str = include_str!("page/app.js");
const STYLE: &str = include_str!("page/style.css");

/// The largest body of a request other than an upload.
const MAX_BODY: usize = 64 << 10;
/// WebSocket connections at once.
const MAX_SOCKETS: usize = 32;
/// The largest WebSocket message from the page.
const MAX_MESSAGE: usize = 64 << 10;

/// An error answer: a status and one line.
pub struct ApiError(pub StatusCode, pub String);

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.0, Json(json!({ "error": self.1 }))).into_response()
    }
}

impl ApiError {
    fn busy(why: &str) -> ApiError {
        ApiError(StatusCode::SERVICE_UNAVAILABLE, why.to_string())
    }
}

/// The status of a library error.
fn status_of(e: &Error) -> StatusCode {
    match e.group() {
        ErrorGroup::Settings | ErrorGroup::Limits => StatusCode::BAD_REQUEST,
        ErrorGroup::BadData | ErrorGroup::Unreadable => StatusCode::UNPROCESSABLE_ENTITY,
        ErrorGroup::MissingInput => StatusCode::NOT_FOUND,
        ErrorGroup::Output => StatusCode::INTERNAL_SERVER_ERROR,
    }
}

impl From<Error> for ApiError {
    fn from(e: Error) -> ApiError {
        ApiError(status_of(&e), e.to_string())
    }
}

/// The routes, with the checks around them.
pub fn router(state: Arc<State>) -> Router {
    let upload_limit = usize::try_from(state.config.max_upload).unwrap_or(usize::MAX);
    let sockets = Arc::new(tokio::sync::Semaphore::new(MAX_SOCKETS));
    Router::new()
        .route(
            "/",
            get(|| async { page(INDEX, "text/html; charset=utf-8") }),
        )
        .route(
            "/app.js",
            get(|| async { page(APP_JS, "text/javascript; charset=utf-8") }),
        )
        .route(
            "/style.css",
            get(|| async { page(STYLE, "text/css; charset=utf-8") }),
        )
        .route(
            "/api/settings",
            get(|| async { Json(engine::settings_json()) }),
        )
        .route("/api/scene", get(scene))
        .route("/api/models", get(models))
        .route("/api/open", post(open))
        .route("/api/builtin", post(builtin))
        .route(
            "/api/upload",
            post(upload).layer(DefaultBodyLimit::max(upload_limit)),
        )
        .route("/api/render", get(render_http))
        .route("/ws", get(move |s, ws| socket(s, ws, sockets.clone())))
        .layer(DefaultBodyLimit::max(MAX_BODY))
        .layer(middleware::from_fn_with_state(state.clone(), guard))
        .layer(tower_http::catch_panic::CatchPanicLayer::custom(|_| {
            ApiError(
                StatusCode::INTERNAL_SERVER_ERROR,
                "internal error: the request panicked; the server goes on".into(),
            )
            .into_response()
        }))
        .with_state(state)
}

fn page(body: &'static str, kind: &'static str) -> Response {
    ([(header::CONTENT_TYPE, kind)], body).into_response()
}

/// Whether `host` (a Host header) names this loopback server.
fn loopback_host(host: &str, port: u16) -> bool {
    let name = match host.rsplit_once(':') {
        Some((name, p)) if !name.ends_with(':') && !host.ends_with(']') => {
            if p != port.to_string() {
                return false;
            }
            name
        }
        _ => host,
    };
    matches!(name, "localhost" | "[::1]")
        || name
            .parse::<std::net::Ipv4Addr>()
            .is_ok_and(|a| a.is_loopback())
}

/// The checks every request passes, and the headers every answer gets.
async fn guard(Shared(state): Shared<Arc<State>>, request: HttpRequest, next: Next) -> Response {
    let headers = request.headers();
    let host = headers
        .get(header::HOST)
        .and_then(|h| h.to_str().ok())
        .map(str::to_string);
    let Some(host) = host else {
        return ApiError(StatusCode::BAD_REQUEST, "no Host header".into()).into_response();
    };
    if state.config.host.is_loopback() && !loopback_host(&host, state.port) {
        return ApiError(
            StatusCode::FORBIDDEN,
            format!("Host '{host}' refused: this server answers only to its loopback address (DNS rebinding)"),
        )
        .into_response();
    }
    if let Some(origin) = headers.get(header::ORIGIN) {
        let same = origin
            .to_str()
            .ok()
            .and_then(|o| o.strip_prefix("http://"))
            .is_some_and(|o| o == host);
        if !same {
            return ApiError(
                StatusCode::FORBIDDEN,
                "cross-origin requests are refused".into(),
            )
            .into_response();
        }
    }
    let mut response = next.run(request).await;
    let h = response.headers_mut();
    for (name, value) in [
        ("x-content-type-options", "nosniff"),
        ("x-frame-options", "DENY"),
        ("cross-origin-resource-policy", "same-origin"),
        ("referrer-policy", "no-referrer"),
        (
            "content-security-policy",
            "default-src 'self'; img-src 'self' blob: data:; connect-src 'self'; frame-ancestors 'none'",
        ),
        ("cache-control", "no-store"),
    ] {
        h.insert(name, HeaderValue::from_static(value));
    }
    response
}

async fn scene(Shared(state): Shared<Arc<State>>) -> Json<serde_json::Value> {
    Json(state.model().describe())
}

async fn models(Shared(state): Shared<Arc<State>>) -> Json<serde_json::Value> {
    let list = match &state.models {
        Some(dir) => {
            let dir = dir.clone();
            tokio::task::spawn_blocking(move || dir.list())
                .await
                .unwrap_or_default()
        }
        None => Vec::new(),
    };
    Json(json!({
        "folder": state.models.is_some(),
        "models": list,
        "builtins": pinhole::scene::builtin::NAMES,
        "max_upload": state.config.max_upload,
    }))
}

/// Loads a model off the runtime's threads, a panic an error.
async fn load(
    state: &Arc<State>,
    load: impl FnOnce() -> pinhole::Result<Model> + Send + 'static,
) -> Result<Json<serde_json::Value>, ApiError> {
    let loaded =
        tokio::task::spawn_blocking(move || std::panic::catch_unwind(AssertUnwindSafe(load))).await;
    match loaded {
        Ok(Ok(Ok(model))) => {
            let described = model.describe();
            state.set_model(model);
            Ok(Json(described))
        }
        Ok(Ok(Err(e))) => Err(e.into()),
        _ => Err(ApiError(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal error: loading panicked; the server goes on".into(),
        )),
    }
}

async fn open(
    Shared(state): Shared<Arc<State>>,
    Query(q): Query<BTreeMap<String, String>>,
) -> Result<Json<serde_json::Value>, ApiError> {
    let Some(dir) = &state.models else {
        return Err(ApiError(
            StatusCode::NOT_FOUND,
            "no model folder: start the server with --models DIR".into(),
        ));
    };
    let name = q.get("name").cloned().unwrap_or_default();
    let path = dir.resolve(&name).map_err(|r| match r {
        Refused::Malformed(m) => ApiError(StatusCode::BAD_REQUEST, m),
        Refused::Outside(m) => ApiError(StatusCode::FORBIDDEN, m),
        Refused::Missing(m) => ApiError(StatusCode::NOT_FOUND, m),
    })?;
    if !crate::paths::is_model(&path) {
        return Err(ApiError(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            format!("{name}: not a model file (.obj .ply .stl .gltf .glb .toml)"),
        ));
    }
    load(&state, move || Model::load(&path, &name)).await
}

async fn builtin(
    Shared(state): Shared<Arc<State>>,
    Query(q): Query<BTreeMap<String, String>>,
) -> Result<Json<serde_json::Value>, ApiError> {
    let name = q.get("name").cloned().unwrap_or_else(|| "default".into());
    if !pinhole::scene::builtin::NAMES.contains(&name.as_str()) {
        return Err(ApiError(
            StatusCode::BAD_REQUEST,
            format!(
                "builtin: unknown scene '{name}' (expected {})",
                pinhole::scene::builtin::NAMES.join(", ")
            ),
        ));
    }
    load(&state, move || Model::builtin(&name)).await
}

async fn upload(
    Shared(state): Shared<Arc<State>>,
    Query(q): Query<BTreeMap<String, String>>,
    body: Bytes,
) -> Result<Json<serde_json::Value>, ApiError> {
    let name = q.get("name").cloned().unwrap_or_default();
    let ext = std::path::Path::new(&name)
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .filter(|e| crate::paths::MODEL_EXTENSIONS.contains(&e.as_str()))
        .ok_or_else(|| {
            ApiError(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                format!("{name:?}: an upload is a .obj, .ply, .stl, .gltf, .glb or .toml file"),
            )
        })?;
    let _one = state
        .uploads
        .clone()
        .try_acquire_owned()
        .map_err(|_| ApiError::busy("another upload is being loaded; try again"))?;
    // Written under a name of our own (the user's name is only shown).
    let dir = state.upload_dir.clone();
    let shown: String = name.chars().filter(|c| !c.is_control()).take(200).collect();
    load(&state, move || {
        std::fs::create_dir_all(&dir).map_err(|e| Error::Io {
            path: dir.clone(),
            source: e,
        })?;
        let path = dir.join(format!("upload.{ext}"));
        std::fs::write(&path, &body).map_err(|e| Error::Io {
            path: path.clone(),
            source: e,
        })?;
        drop(body);
        let model = Model::load(&path, &shown).map_err(|e| {
            // The loader names our file: name the user's instead.
            let text = e.to_string().replace(&path.display().to_string(), &shown);
            match e.group() {
                ErrorGroup::Limits => Error::Limits(text),
                _ => Error::parse(std::path::Path::new(&shown), strip_name(&text, &shown)),
            }
        });
        let _ = std::fs::remove_file(&path);
        model
    })
    .await
}

/// `text` without a leading "NAME: ".
fn strip_name(text: &str, name: &str) -> String {
    text.strip_prefix(&format!("{name}: "))
        .unwrap_or(text)
        .to_string()
}

/// Parses `x,y,z`.
fn vec3(text: &str, what: &str) -> Result<[f32; 3], ApiError> {
    let parts: Vec<f32> = text
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            ApiError(
                StatusCode::BAD_REQUEST,
                format!("{what}: expects x,y,z, got '{text}'"),
            )
        })?;
    <[f32; 3]>::try_from(parts).map_err(|_| {
        ApiError(
            StatusCode::BAD_REQUEST,
            format!("{what}: expects x,y,z, got '{text}'"),
        )
    })
}

/// The request a query string describes: `width`, `height`, `eye`,
/// `target`, `up`, `fov`, `view`, `overlay`, `format`; every other key a
/// setting of the table.
fn query_request(mut q: BTreeMap<String, String>) -> Result<(Request, bool), ApiError> {
    let bad = |m: String| ApiError(StatusCode::BAD_REQUEST, m);
    let mut number = |key: &str, default: u32| -> Result<u32, ApiError> {
        match q.remove(key) {
            None => Ok(default),
            Some(v) => v
                .parse()
                .map_err(|_| bad(format!("{key}: expects a whole number, got '{v}'"))),
        }
    };
    let width = number("width", 960)?;
    let height = number("height", 540)?;
    let camera = CameraRequest {
        eye: q.remove("eye").map(|v| vec3(&v, "eye")).transpose()?,
        target: q.remove("target").map(|v| vec3(&v, "target")).transpose()?,
        up: q.remove("up").map(|v| vec3(&v, "up")).transpose()?,
        fov: q
            .remove("fov")
            .map(|v| {
                v.parse::<f32>()
                    .map_err(|_| bad(format!("fov: expects a number, got '{v}'")))
            })
            .transpose()?,
    };
    let view = match q.remove("view") {
        Some(v) => View::parse(&v)?,
        None => View::Color,
    };
    let overlay = q
        .remove("overlay")
        .is_some_and(|v| v == "on" || v == "true");
    let npy = match q.remove("format").as_deref() {
        None | Some("png") => false,
        Some("npy") => true,
        Some(other) => return Err(bad(format!("format: expects png or npy, got '{other}'"))),
    };
    Ok((
        Request {
            camera,
            width,
            height,
            settings: q,
            view,
            overlay,
            depth_array: npy,
        },
        npy,
    ))
}

/// Renders `request` under the server's bounds: a place in the queue (503
/// when full), a permit within the time limit (503), the render itself
/// within it (503; it finishes in the background holding its permit, so
/// the bound on renders holds), a panic a 500.
pub async fn run_render(state: &Arc<State>, request: Request) -> Result<Rendered, ApiError> {
    let limit = state.config.time_limit;
    let place = state
        .waiting
        .clone()
        .try_acquire_owned()
        .map_err(|_| ApiError::busy("the server is busy rendering: try again"))?;
    let permit = tokio::time::timeout(limit, state.renders.clone().acquire_owned())
        .await
        .map_err(|_| ApiError::busy("the server is busy rendering: try again"))?
        .map_err(|_| ApiError::busy("the server is stopping"))?;
    drop(place);
    let model = state.model();
    let models = state.models.clone();
    let work = tokio::task::spawn_blocking(move || {
        let _permit = permit;
        std::panic::catch_unwind(AssertUnwindSafe(|| model.render(&request, models.as_ref())))
    });
    match tokio::time::timeout(limit, work).await {
        Err(_) => Err(ApiError::busy(&format!(
            "the render took longer than the time limit ({} s)",
            limit.as_secs()
        ))),
        Ok(Ok(Ok(result))) => result.map_err(ApiError::from),
        Ok(_) => Err(ApiError(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal error: the render panicked; the server goes on".into(),
        )),
    }
}

async fn render_http(
    Shared(state): Shared<Arc<State>>,
    Query(q): Query<BTreeMap<String, String>>,
) -> Result<Response, ApiError> {
    let (request, npy) = query_request(q)?;
    let rendered = run_render(&state, request).await?;
    let mut headers = HeaderMap::new();
    if npy {
        let depth = rendered.depth.as_deref().unwrap_or_default();
        let bytes =
            pinhole::output::npy_f32(depth, rendered.height as usize, rendered.width as usize);
        headers.insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/octet-stream"),
        );
        return Ok((headers, bytes).into_response());
    }
    let png = tokio::task::spawn_blocking(move || rendered.png())
        .await
        .map_err(|_| ApiError(StatusCode::INTERNAL_SERVER_ERROR, "internal error".into()))?;
    headers.insert(header::CONTENT_TYPE, HeaderValue::from_static("image/png"));
    Ok((headers, png).into_response())
}

async fn socket(
    Shared(state): Shared<Arc<State>>,
    ws: WebSocketUpgrade,
    sockets: Arc<tokio::sync::Semaphore>,
) -> Response {
    let Ok(place) = sockets.try_acquire_owned() else {
        return ApiError::busy("too many open views").into_response();
    };
    ws.max_message_size(MAX_MESSAGE)
        .on_upgrade(move |socket| async move {
            frames(state, socket).await;
            drop(place);
        })
}

/// What the page asked for last: an id and a request, or a message.
type Latest = Option<(u64, Result<Request, String>)>;

/// One frame message: a little-endian u32 header length, the header
/// (JSON), the RGB bytes of its rectangle.
fn frame_message(header: serde_json::Value, rgb: &[u8]) -> Message {
    let head = header.to_string().into_bytes();
    let mut out = Vec::with_capacity(4 + head.len() + rgb.len());
    out.extend_from_slice(&(head.len() as u32).to_le_bytes());
    out.extend_from_slice(&head);
    out.extend_from_slice(rgb);
    Message::Binary(out.into())
}

/// Serves one page's frames: a reader keeps only the latest request (a
/// `watch` channel: a request arriving while one renders replaces the
/// waiting one, never queues behind it), the writer renders and sends.
/// The ray tracer's frames come coarse first, then band by band, and a
/// newer request stops the bands.
async fn frames(state: Arc<State>, socket: WebSocket) {
    let (mut sink, mut stream) = socket.split();
    let (tx, mut rx) = watch::channel::<Latest>(None);
    let reader = tokio::spawn(async move {
        while let Some(Ok(message)) = stream.next().await {
            match message {
                Message::Text(text) => {
                    let parsed: Result<serde_json::Value, _> = serde_json::from_str(text.as_str());
                    let (id, request) = match parsed {
                        Ok(v) => (
                            v.get("id").and_then(|i| i.as_u64()).unwrap_or(0),
                            serde_json::from_value::<Request>(v).map_err(|e| e.to_string()),
                        ),
                        Err(e) => (0, Err(e.to_string())),
                    };
                    if tx.send(Some((id, request))).is_err() {
                        break;
                    }
                }
                Message::Close(_) => break,
                _ => {}
            }
        }
    });
    while rx.changed().await.is_ok() {
        let Some((id, request)) = rx.borrow_and_update().clone() else {
            continue;
        };
        let request = match request {
            Ok(r) => r,
            Err(e) => {
                let text = json!({ "id": id, "status": 400, "error": e }).to_string();
                if sink.send(Message::Text(text.into())).await.is_err() {
                    break;
                }
                continue;
            }
        };
        if send_frames(&state, &mut sink, &mut rx, id, request)
            .await
            .is_err()
        {
            break;
        }
    }
    reader.abort();
}

/// Whether a request is drawn progressively (the ray tracer's image, no
/// scissor of its own).
fn progressive(request: &Request) -> bool {
    request.settings.get("renderer").map(String::as_str) == Some("trace")
        && request.view == View::Color
        && !request.settings.contains_key("scissor")
        && request.width >= 64
        && request.height >= 64
}

type Sink = futures_util::stream::SplitSink<WebSocket, Message>;

/// Renders `request` and sends its frames; `Err` when the page is gone.
async fn send_frames(
    state: &Arc<State>,
    sink: &mut Sink,
    rx: &mut watch::Receiver<Latest>,
    id: u64,
    request: Request,
) -> Result<(), ()> {
    let start = std::time::Instant::now();
    let (w, h) = (request.width, request.height);
    // A frame's header: its meta, the request's id, the kind, the
    // rectangle of the full image its pixels cover, the time so far.
    let header = |r: &Rendered, kind: &str, rect: [u32; 4]| {
        let mut h = r.meta();
        h["id"] = id.into();
        h["kind"] = kind.into();
        h["rect"] = json!(rect);
        h["ms"] = (start.elapsed().as_secs_f64() * 1e3).into();
        h
    };
    let error = |e: ApiError| {
        Message::Text(
            json!({ "id": id, "status": e.0.as_u16(), "error": e.1 })
                .to_string()
                .into(),
        )
    };
    if !progressive(&request) {
        let message = match run_render(state, request).await {
            Ok(r) => frame_message(header(&r, "frame", [0, 0, w, h]), &r.rgb),
            Err(e) => error(e),
        };
        return sink.send(message).await.map_err(|_| ());
    }
    // Coarse: a quarter of each side, at once.
    let mut coarse = request.clone();
    coarse.width = (w / 4).max(1);
    coarse.height = (h / 4).max(1);
    match run_render(state, coarse).await {
        Ok(r) => {
            let m = frame_message(header(&r, "coarse", [0, 0, w, h]), &r.rgb);
            sink.send(m).await.map_err(|_| ())?;
        }
        Err(e) => return sink.send(error(e)).await.map_err(|_| ()),
    }
    // Then full resolution, band by band, while no newer request waits.
    let band = 64u32;
    let mut y = 0;
    while y < h {
        if rx.has_changed().unwrap_or(true) {
            return Ok(());
        }
        let bh = band.min(h - y);
        let mut part = request.clone();
        part.settings
            .insert("scissor".into(), format!("0,{y},{w},{bh}"));
        match run_render(state, part).await {
            Ok(r) => {
                let rows = &r.rgb[(y * w * 3) as usize..((y + bh) * w * 3) as usize];
                let kind = if y + bh >= h { "last_tile" } else { "tile" };
                let m = frame_message(header(&r, kind, [0, y, w, bh]), rows);
                sink.send(m).await.map_err(|_| ())?;
            }
            Err(e) => return sink.send(error(e)).await.map_err(|_| ()),
        }
        y += bh;
    }
    Ok(())
}
