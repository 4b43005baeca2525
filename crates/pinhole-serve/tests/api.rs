//! The HTTP and WebSocket API against a real server on loopback (an
//! ephemeral port, stopped at the end of each test), with a raw HTTP
//! client (so a path reaches the server exactly as spelt) and a WebSocket
//! client: every endpoint and status, path traversal in every spelling,
//! oversized and malformed uploads, 100 concurrent clients, clients that
//! go away mid-frame.

use std::path::{Path, PathBuf};
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use pinhole_serve::{Config, Server};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;
use tokio_tungstenite::tungstenite::Message;

/// A folder of models for one test, removed when dropped.
struct Folder(PathBuf);

impl Folder {
    fn new(tag: &str) -> Folder {
        let root =
            std::env::temp_dir().join(format!("pinhole-serve-api-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let models = root.join("models");
        std::fs::create_dir_all(models.join("sub")).unwrap();
        std::fs::write(
            models.join("tri.obj"),
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        )
        .unwrap();
        std::fs::write(models.join("sub/cube.obj"), cube_obj()).unwrap();
        std::fs::write(models.join("broken.obj"), "v 0 0 0\nf 1 2 9\n").unwrap();
        std::fs::write(models.join("notes.txt"), "not a model\n").unwrap();
        // A file outside the folder, and links to it from inside.
        std::fs::write(
            root.join("secret.obj"),
            "# SECRET-MARKER\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        )
        .unwrap();
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(root.join("secret.obj"), models.join("link.obj")).unwrap();
            std::os::unix::fs::symlink(&root, models.join("up")).unwrap();
        }
        Folder(root)
    }

    fn models(&self) -> PathBuf {
        self.0.join("models")
    }
}

impl Drop for Folder {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn cube_obj() -> String {
    let mut s = String::new();
    for z in [0.0, 1.0] {
        for y in [0.0, 1.0] {
            for x in [0.0, 1.0] {
                s += &format!("v {x} {y} {z}\n");
            }
        }
    }
    for f in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        s += &format!("f {} {} {} {}\n", f[0], f[1], f[2], f[3]);
    }
    s
}

async fn server(config: Config) -> Server {
    pinhole_serve::start(Config { port: 0, ..config })
        .await
        .expect("the server starts")
}

/// A response: status, headers (lower-case names), body.
struct Answer {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

impl Answer {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
    fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }
}

/// One request, written as given (`host`: the Host header, none when
/// `None`), the answer read to the end.
async fn raw(
    server: &Server,
    method: &str,
    path: &str,
    host: Option<&str>,
    extra: &[(&str, &str)],
    body: &[u8],
) -> Answer {
    let mut s = TcpStream::connect(server.addr).await.unwrap();
    let mut head = format!("{method} {path} HTTP/1.1\r\n");
    if let Some(h) = host {
        head += &format!("Host: {h}\r\n");
    }
    for (n, v) in extra {
        head += &format!("{n}: {v}\r\n");
    }
    head += &format!(
        "Content-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    s.write_all(head.as_bytes()).await.unwrap();
    // The server may answer (413) before reading the whole body.
    let _ = s.write_all(body).await;
    let mut bytes = Vec::new();
    tokio::time::timeout(Duration::from_secs(120), s.read_to_end(&mut bytes))
        .await
        .expect("an answer within two minutes")
        .unwrap_or_default();
    parse(&bytes)
}

fn parse(bytes: &[u8]) -> Answer {
    let end = bytes
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("a complete head");
    let head = String::from_utf8_lossy(&bytes[..end]);
    let mut lines = head.lines();
    let status = lines
        .next()
        .unwrap()
        .split(' ')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(n, v)| (n.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect();
    let mut body = bytes[end + 4..].to_vec();
    if headers
        .iter()
        .any(|(n, v)| n == "transfer-encoding" && v == "chunked")
    {
        body = dechunk(&body);
    }
    Answer {
        status,
        headers,
        body,
    }
}

fn dechunk(mut b: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    while let Some(eol) = b.windows(2).position(|w| w == b"\r\n") {
        let n = usize::from_str_radix(std::str::from_utf8(&b[..eol]).unwrap().trim(), 16).unwrap();
        if n == 0 {
            break;
        }
        out.extend_from_slice(&b[eol + 2..eol + 2 + n]);
        b = &b[eol + 4 + n..];
    }
    out
}

async fn get(server: &Server, path: &str) -> Answer {
    let host = server.addr.to_string();
    raw(server, "GET", path, Some(&host), &[], b"").await
}

async fn post(server: &Server, path: &str, body: &[u8]) -> Answer {
    let host = server.addr.to_string();
    raw(server, "POST", path, Some(&host), &[], body).await
}

fn png_rgb(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let img = image::load_from_memory(bytes).expect("a PNG").to_rgb8();
    (img.width(), img.height(), img.into_raw())
}

/// The library's own render of the built-in scene, as `pinhole render
/// --eye --target --fov --size` makes it.
fn library_render(
    eye: [f32; 3],
    target: [f32; 3],
    w: u32,
    h: u32,
    options: &pinhole::RenderOptions,
) -> Vec<u8> {
    let scene = pinhole::scene::builtin::builtin("default").unwrap();
    let spec = pinhole::CameraSpec {
        eye: Some(glam::Vec3::from(eye)),
        target: Some(glam::Vec3::from(target)),
        fov_degrees: 30.0,
        ..Default::default()
    };
    let camera = spec.resolve(&scene, w as f32 / h as f32).unwrap();
    let frame = pinhole::render(&scene, &camera, w, h, options, None).unwrap();
    pinhole::output::to_srgb8(&frame.fb)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_endpoint_answers_with_its_status() {
    let folder = Folder::new("endpoints");
    let s = server(Config {
        models: Some(folder.models()),
        ..Config::default()
    })
    .await;
    let page = get(&s, "/").await;
    assert_eq!(page.status, 200);
    assert!(page
        .header("content-type")
        .unwrap()
        .starts_with("text/html"));
    assert!(page.text().contains("/app.js"));
    assert!(page
        .header("content-security-policy")
        .unwrap()
        .contains("default-src 'self'"));
    assert!(page.header("access-control-allow-origin").is_none());
    assert_eq!(get(&s, "/app.js").await.status, 200);
    assert_eq!(get(&s, "/style.css").await.status, 200);
    assert_eq!(get(&s, "/nothing-here").await.status, 404);
    assert_eq!(post(&s, "/api/settings", b"").await.status, 405);

    // The settings: every entry of the library's table, with its words.
    let settings: serde_json::Value =
        serde_json::from_slice(&get(&s, "/api/settings").await.body).unwrap();
    let names: Vec<&str> = settings["settings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    let table: Vec<&str> = pinhole::render::settings::SETTINGS
        .iter()
        .map(|s| s.name)
        .collect();
    assert_eq!(names, table);
    let shading = &settings["settings"][1];
    assert_eq!(shading["name"], "shading");
    assert!(shading["values"]
        .as_array()
        .unwrap()
        .iter()
        .any(|v| v == "gouraud"));

    let scene: serde_json::Value =
        serde_json::from_slice(&get(&s, "/api/scene").await.body).unwrap();
    assert_eq!(scene["name"], "builtin:default");
    assert!(scene["camera"]["eye"].is_array());

    let models: serde_json::Value =
        serde_json::from_slice(&get(&s, "/api/models").await.body).unwrap();
    let listed: Vec<&str> = models["models"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    // The links out of the folder are not listed; notes.txt is no model.
    assert_eq!(listed, ["broken.obj", "sub/cube.obj", "tri.obj"]);

    let opened = post(&s, "/api/open?name=sub/cube.obj", b"").await;
    assert_eq!(opened.status, 200, "{}", opened.text());
    assert!(opened.text().contains("\"triangles\":12"));
    assert_eq!(get(&s, "/api/open?name=tri.obj").await.status, 405);
    assert_eq!(
        post(&s, "/api/open?name=missing.obj", b"").await.status,
        404
    );
    assert_eq!(post(&s, "/api/open?name=notes.txt", b"").await.status, 415);
    let broken = post(&s, "/api/open?name=broken.obj", b"").await;
    assert_eq!(broken.status, 422, "{}", broken.text());
    assert!(broken.text().contains("broken.obj"), "{}", broken.text());
    // The model shown is still the cube.
    assert!(get(&s, "/api/scene").await.text().contains("cube.obj"));
    assert_eq!(post(&s, "/api/builtin?name=field", b"").await.status, 200);
    let bad_builtin = post(&s, "/api/builtin?name=nope", b"").await;
    assert_eq!(bad_builtin.status, 400);
    assert_eq!(post(&s, "/api/builtin?name=default", b"").await.status, 200);

    // A frame, the library's pixels exactly.
    let r = get(
        &s,
        "/api/render?width=160&height=90&eye=4,3,6&target=0,0.5,0&fov=30&shading=gouraud",
    )
    .await;
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.header("content-type"), Some("image/png"));
    let (w, h, rgb) = png_rgb(&r.body);
    assert_eq!((w, h), (160, 90));
    let mut options = pinhole::RenderOptions::default();
    pinhole::render::settings::setting("shading")
        .unwrap()
        .apply(
            &mut options,
            &pinhole::render::settings::Value::Text("gouraud".into()),
        )
        .unwrap();
    assert_eq!(
        rgb,
        library_render([4.0, 3.0, 6.0], [0.0, 0.5, 0.0], 160, 90, &options)
    );

    let npy = get(&s, "/api/render?width=16&height=9&format=npy").await;
    assert_eq!(npy.status, 200);
    assert!(npy.body.starts_with(b"\x93NUMPY"));
    assert_eq!(npy.body.len() % 16, (16 * 9 * 4) % 16);

    // Bad parameters: 400 with the settings table's message.
    let bad = get(&s, "/api/render?width=16&height=9&shading=bogus").await;
    assert_eq!(bad.status, 400);
    let mut expected_options = pinhole::RenderOptions::default();
    let expected = pinhole::render::settings::setting("shading")
        .unwrap()
        .apply(
            &mut expected_options,
            &pinhole::render::settings::Value::Text("bogus".into()),
        )
        .unwrap_err()
        .to_string();
    assert!(
        bad.text().contains(&expected),
        "{} vs {expected}",
        bad.text()
    );
    for query in [
        "max_depth=-1",
        "samples=abc",
        "no_such_setting=1",
        "width=0",
        "width=100000",
        "eye=1,2",
        "fov=wide",
        "view=xray",
        "format=gif",
        "texture=/etc/passwd",
        "environment=../secret.hdr",
        "scissor=0,0,999,999",
    ] {
        let a = get(&s, &format!("/api/render?width=16&height=9&{query}")).await;
        assert_eq!(a.status, 400, "{query}: {}", a.text());
        assert!(a.text().contains("\"error\""), "{query}");
    }
    s.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn host_and_origin_are_checked() {
    let s = server(Config::default()).await;
    let port = s.addr.port();
    for host in [
        format!("127.0.0.1:{port}"),
        format!("localhost:{port}"),
        "localhost".into(),
    ] {
        let a = raw(&s, "GET", "/api/scene", Some(&host), &[], b"").await;
        assert_eq!(a.status, 200, "{host}");
    }
    for host in [
        format!("evil.example:{port}"),
        "evil.example".into(),
        format!("127.0.0.1.evil.example:{port}"),
        format!("localhost:{}", port.wrapping_add(1)),
    ] {
        let a = raw(&s, "GET", "/", Some(&host), &[], b"").await;
        assert_eq!(a.status, 403, "{host}");
    }
    assert_eq!(raw(&s, "GET", "/", None, &[], b"").await.status, 400);
    let host = s.addr.to_string();
    let same = format!("http://{host}");
    assert_eq!(
        raw(
            &s,
            "POST",
            "/api/builtin",
            Some(&host),
            &[("Origin", &same)],
            b""
        )
        .await
        .status,
        200
    );
    for origin in ["http://evil.example", "null", &format!("https://{host}")] {
        let a = raw(
            &s,
            "POST",
            "/api/builtin",
            Some(&host),
            &[("Origin", origin)],
            b"",
        )
        .await;
        assert_eq!(a.status, 403, "{origin}");
    }
    s.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn path_traversal_is_refused_in_every_spelling() {
    let folder = Folder::new("traversal");
    let s = server(Config {
        models: Some(folder.models()),
        ..Config::default()
    })
    .await;
    let secret = folder.0.join("secret.obj");
    let absolute = secret.display().to_string();
    let spellings = [
        "../secret.obj".to_string(),
        "sub/../../secret.obj".into(),
        "..%2fsecret.obj".into(),
        "%2e%2e/secret.obj".into(),
        "%2e%2e%2fsecret.obj".into(),
        "%2E%2E%2Fsecret.obj".into(),
        "%252e%252e%252fsecret.obj".into(),
        "..%5csecret.obj".into(),
        "..\\secret.obj".into(),
        "sub%2f..%2f..%2fsecret.obj".into(),
        "./../secret.obj".into(),
        "....//secret.obj".into(),
        "%c0%ae%c0%ae/secret.obj".into(),
        absolute.clone(),
        absolute.replace('/', "%2f"),
        "//etc/passwd".into(),
        "link.obj".into(),
        "up/secret.obj".into(),
        "up/models/tri.obj/../../secret.obj".into(),
        "tri.obj%00.obj".into(),
    ];
    for name in &spellings {
        let a = post(&s, &format!("/api/open?name={name}"), b"").await;
        assert!(
            matches!(a.status, 400 | 403 | 404),
            "{name}: {} {}",
            a.status,
            a.text()
        );
        assert!(!a.text().contains("SECRET"), "{name}");
        let scene = get(&s, "/api/scene").await.text();
        assert!(scene.contains("builtin:default"), "{name} opened: {scene}");
        // The same spellings in the request line itself.
        let a = get(&s, &format!("/{name}")).await;
        assert!(matches!(a.status, 400 | 403 | 404), "/{name}: {}", a.status);
        assert!(!a.text().contains("SECRET"), "/{name}");
    }
    // The links out are refused as outside (403), not as missing.
    assert_eq!(post(&s, "/api/open?name=link.obj", b"").await.status, 403);
    assert_eq!(
        post(&s, "/api/open?name=up/secret.obj", b"").await.status,
        403
    );
    // And a name inside still opens.
    assert_eq!(
        post(&s, "/api/open?name=./sub/cube.obj", b"").await.status,
        200
    );
    // No folder at all: nothing to open.
    let bare = server(Config::default()).await;
    assert_eq!(post(&bare, "/api/open?name=tri.obj", b"").await.status, 404);
    bare.stop().await.unwrap();
    s.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn uploads_are_capped_and_malformed_models_reported() {
    let s = server(Config {
        max_upload: 1 << 20,
        ..Config::default()
    })
    .await;
    let ok = post(&s, "/api/upload?name=my%20cube.obj", cube_obj().as_bytes()).await;
    assert_eq!(ok.status, 200, "{}", ok.text());
    assert!(ok.text().contains("my cube.obj"));
    let big = vec![b'#'; (1 << 20) + 1];
    let a = post(&s, "/api/upload?name=big.obj", &big).await;
    assert_eq!(a.status, 413, "{}", a.text());
    let a = post(&s, "/api/upload?name=model.exe", b"MZ").await;
    assert_eq!(a.status, 415);
    for (name, body) in [
        ("bad.obj", &b"v 0 0 0\nf 1 2 7\n"[..]),
        (
            "bad.ply",
            b"ply\nformat ascii 1.0\nelement vertex 99999999999\nend_header\n",
        ),
        ("bad.glb", b"glTF\x02\x00\x00\x00garbage"),
        (
            "bad.stl",
            b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n",
        ),
        ("bad.toml", b"[[camera]\n"),
    ] {
        let a = post(&s, &format!("/api/upload?name={name}"), body).await;
        assert!(
            matches!(a.status, 400 | 422),
            "{name}: {} {}",
            a.status,
            a.text()
        );
        let text = a.text();
        assert!(
            text.contains(name),
            "{name}: the message names the upload: {text}"
        );
        assert!(
            !text.contains("pinhole-serve-"),
            "{name}: no server path: {text}"
        );
    }
    // The server goes on, still showing the last good upload.
    assert!(get(&s, "/api/scene").await.text().contains("my cube.obj"));
    assert_eq!(get(&s, "/api/render?width=32&height=18").await.status, 200);
    s.stop().await.unwrap();
}

/// This process's resident memory in KiB (peak, when `peak`).
fn rss_kib(peak: bool) -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let key = if peak { "VmHWM:" } else { "VmRSS:" };
    status
        .lines()
        .find(|l| l.starts_with(key))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|n| n.parse().ok())
        .unwrap_or(0)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_hundred_clients_are_answered_or_refused_and_memory_stays_bounded() {
    let s = server(Config::default()).await;
    // Warm: the scene's structures built once.
    assert_eq!(get(&s, "/api/render?width=64&height=36").await.status, 200);
    let before = rss_kib(false);
    let addr = s.addr;
    let tasks: Vec<_> = (0..100)
        .map(|i| {
            tokio::spawn(async move {
                let mut stream = TcpStream::connect(addr).await.unwrap();
                let req = format!(
                    "GET /api/render?width=1280&height=720&eye={},2,5 HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n",
                    1.0 + i as f32 * 0.01
                );
                stream.write_all(req.as_bytes()).await.unwrap();
                let mut bytes = Vec::new();
                tokio::time::timeout(Duration::from_secs(240), stream.read_to_end(&mut bytes))
                    .await
                    .expect("answered in time")
                    .unwrap();
                // Only the status is kept: the client's memory is not the server's.
                parse(&bytes).status
            })
        })
        .collect();
    let mut ok = 0;
    let mut refused = 0;
    for t in tasks {
        match t.await.unwrap() {
            200 => ok += 1,
            503 => refused += 1,
            other => panic!("status {other}"),
        }
    }
    assert_eq!(ok + refused, 100);
    assert!(ok >= 1, "some were rendered");
    assert!(refused >= 1, "beyond the queue some were refused");
    // Unbounded, 100 frames of 1280×720 (16 bytes a pixel and the
    // rasterizer's buffers) would be well over 1.5 GiB.
    let grown = rss_kib(true).saturating_sub(before);
    assert!(grown < 512 * 1024, "peak memory grew by {grown} KiB");
    assert_eq!(get(&s, "/api/scene").await.status, 200);
    s.stop().await.unwrap();
}

type Ws = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<TcpStream>>;

async fn ws(server: &Server) -> Ws {
    let (socket, _) = tokio_tungstenite::connect_async(format!("ws://{}/ws", server.addr))
        .await
        .expect("the WebSocket opens");
    socket
}

/// A frame message: header and RGB bytes.
async fn next_frame(socket: &mut Ws) -> (serde_json::Value, Vec<u8>) {
    loop {
        let m = tokio::time::timeout(Duration::from_secs(120), socket.next())
            .await
            .expect("a message in time")
            .expect("open")
            .expect("no error");
        match m {
            Message::Binary(b) => {
                let n = u32::from_le_bytes(b[..4].try_into().unwrap()) as usize;
                let header: serde_json::Value = serde_json::from_slice(&b[4..4 + n]).unwrap();
                return (header, b[4 + n..].to_vec());
            }
            Message::Text(t) => return (serde_json::from_str(t.as_str()).unwrap(), Vec::new()),
            _ => {}
        }
    }
}

fn request(id: u64, w: u32, h: u32, settings: serde_json::Value) -> Message {
    Message::Text(
        serde_json::json!({
            "id": id,
            "camera": {"eye": [4.0, 3.0, 6.0], "target": [0.0, 0.5, 0.0], "fov": 30.0},
            "width": w, "height": h, "settings": settings,
        })
        .to_string()
        .into(),
    )
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn websocket_frames_match_http_and_the_latest_request_wins() {
    let s = server(Config::default()).await;
    let mut socket = ws(&s).await;
    socket
        .send(request(1, 160, 90, serde_json::json!({})))
        .await
        .unwrap();
    let (header, rgb) = next_frame(&mut socket).await;
    assert_eq!(header["kind"], "frame");
    assert_eq!(header["id"], 1);
    let http = get(
        &s,
        "/api/render?width=160&height=90&eye=4,3,6&target=0,0.5,0&fov=30",
    )
    .await;
    assert_eq!(rgb, png_rgb(&http.body).2);

    // A bad setting: the table's message, and the socket stays open.
    socket
        .send(request(
            2,
            160,
            90,
            serde_json::json!({"max_depth": "lots"}),
        ))
        .await
        .unwrap();
    let (header, _) = next_frame(&mut socket).await;
    assert_eq!(header["status"], 400);
    assert!(header["error"].as_str().unwrap().contains("max_depth"));

    // The ray tracer: a coarse frame first, then bands that together are
    // the full-resolution frame, bit for bit.
    let trace = serde_json::json!({"renderer": "trace"});
    socket
        .send(request(3, 160, 90, trace.clone()))
        .await
        .unwrap();
    let (coarse, small) = next_frame(&mut socket).await;
    assert_eq!(coarse["kind"], "coarse");
    assert_eq!(small.len(), 40 * 22 * 3);
    let mut image = vec![0u8; 160 * 90 * 3];
    loop {
        let (h, rows) = next_frame(&mut socket).await;
        let rect: Vec<usize> = h["rect"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap() as usize)
            .collect();
        image[rect[1] * 160 * 3..(rect[1] + rect[3]) * 160 * 3].copy_from_slice(&rows);
        if h["kind"] == "last_tile" {
            break;
        }
        assert_eq!(h["kind"], "tile");
    }
    let full = get(
        &s,
        "/api/render?width=160&height=90&eye=4,3,6&target=0,0.5,0&fov=30&renderer=trace",
    )
    .await;
    assert_eq!(image, png_rgb(&full.body).2);

    // Twenty requests at once: the last is answered, older ones that were
    // still waiting are dropped, never answered after a newer one.
    for id in 10..30 {
        socket
            .send(request(id, 320, 180, serde_json::json!({})))
            .await
            .unwrap();
    }
    let mut seen = Vec::new();
    loop {
        let (h, _) = next_frame(&mut socket).await;
        let id = h["id"].as_u64().unwrap();
        assert!(
            seen.last().is_none_or(|&last| id > last),
            "{id} after {seen:?}"
        );
        seen.push(id);
        if id == 29 {
            break;
        }
    }
    assert!(seen.len() < 20, "stale requests were dropped: {seen:?}");
    socket.close(None).await.unwrap();
    s.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn clients_that_leave_mid_frame_do_not_hurt_the_server() {
    let s = server(Config::default()).await;
    for _ in 0..3 {
        // A WebSocket dropped while its traced frame renders.
        let mut socket = ws(&s).await;
        socket
            .send(request(
                1,
                960,
                540,
                serde_json::json!({"renderer": "trace"}),
            ))
            .await
            .unwrap();
        tokio::time::sleep(Duration::from_millis(20)).await;
        drop(socket);
        // An HTTP render whose client hangs up before the answer.
        let mut stream = TcpStream::connect(s.addr).await.unwrap();
        let req = format!(
            "GET /api/render?width=960&height=540 HTTP/1.1\r\nHost: {}\r\n\r\n",
            s.addr
        );
        stream.write_all(req.as_bytes()).await.unwrap();
        drop(stream);
        // Half a request line, then gone.
        let mut stream = TcpStream::connect(s.addr).await.unwrap();
        stream.write_all(b"GET /api/ren").await.unwrap();
        drop(stream);
    }
    assert_eq!(get(&s, "/api/scene").await.status, 200);
    let mut socket = ws(&s).await;
    socket
        .send(request(7, 64, 36, serde_json::json!({})))
        .await
        .unwrap();
    let (header, rgb) = next_frame(&mut socket).await;
    assert_eq!(header["id"], 7);
    assert_eq!(rgb.len(), 64 * 36 * 3);
    s.stop().await.unwrap();
}

#[test]
fn the_stopped_server_removes_its_upload_folder() {
    let runtime = tokio::runtime::Runtime::new().unwrap();
    runtime.block_on(async {
        let s = server(Config::default()).await;
        let port = s.addr.port();
        assert_eq!(
            post(&s, "/api/upload?name=c.obj", cube_obj().as_bytes())
                .await
                .status,
            200
        );
        s.stop().await.unwrap();
        let dir = std::env::temp_dir().join(format!("pinhole-serve-{}-{port}", std::process::id()));
        assert!(!Path::new(&dir).exists());
    });
}
