//! `pinhole serve`: an interactive viewer in the browser. An HTTP server
//! (axum on tokio) serves one page (HTML, CSS and JavaScript modules
//! embedded in the binary: no CDN, works offline), the settings table as
//! data, the model folder's list, uploads, and frames: PNG over HTTP and
//! raw RGB over a WebSocket, where the latest request wins.
//!
//! Safe by default: loopback unless told otherwise; only files under the
//! model folder are listed or read ([`paths`]); the Host header is checked
//! on loopback (DNS rebinding) and a cross-origin Origin refused; renders
//! are bounded in number, time, size and memory; a panic in a render is a
//! 500 and the server goes on. The render core is [`engine`], through the
//! library's `SceneCache`; the async layer never depends into the library
//! otherwise, and the library has no async dependency.

pub mod api;
pub mod engine;
pub mod paths;

use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::sync::{Arc, RwLock};
use std::time::Duration;

use tokio::sync::Semaphore;

use engine::Model;
use paths::ModelDir;

/// The default upload cap: 256 MiB.
pub const DEFAULT_MAX_UPLOAD: u64 = 256 << 20;

/// How the server runs.
#[derive(Clone, Debug)]
pub struct Config {
    /// The address to bind (default 127.0.0.1).
    pub host: IpAddr,
    /// The port (0: any free one).
    pub port: u16,
    /// A model or scene file shown first (default: the built-in scene).
    pub model: Option<PathBuf>,
    /// The folder whose models the page lists and opens.
    pub models: Option<PathBuf>,
    /// The largest upload in bytes.
    pub max_upload: u64,
    /// Renders running at once.
    pub renders: usize,
    /// Requests that may wait for a render before the next gets a 503.
    pub waiting: usize,
    /// The time limit of one render request.
    pub time_limit: Duration,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            host: IpAddr::from([127, 0, 0, 1]),
            port: 8000,
            model: None,
            models: None,
            max_upload: DEFAULT_MAX_UPLOAD,
            renders: 2,
            waiting: 8,
            time_limit: Duration::from_secs(30),
        }
    }
}

/// What every request shares.
pub struct State {
    /// The configuration.
    pub config: Config,
    /// The model folder, canonical.
    pub models: Option<ModelDir>,
    /// The model shown.
    pub model: RwLock<Arc<Model>>,
    /// Render permits.
    pub renders: Arc<Semaphore>,
    /// Places in the queue for a permit.
    pub waiting: Arc<Semaphore>,
    /// One upload at a time.
    pub uploads: Arc<Semaphore>,
    /// The port actually bound (for the Host check).
    pub port: u16,
    /// Where uploads are written (removed when the server stops).
    pub upload_dir: PathBuf,
}

impl State {
    /// The model shown now.
    pub fn model(&self) -> Arc<Model> {
        self.model.read().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Shows `model` from now on.
    pub fn set_model(&self, model: Model) {
        *self.model.write().unwrap_or_else(|e| e.into_inner()) = Arc::new(model);
    }
}

/// A running server.
pub struct Server {
    /// The address it listens on.
    pub addr: SocketAddr,
    stop: tokio::sync::oneshot::Sender<()>,
    task: tokio::task::JoinHandle<std::io::Result<()>>,
}

impl Server {
    /// The page's URL.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Stops it and waits until it has stopped.
    pub async fn stop(self) -> std::io::Result<()> {
        let _ = self.stop.send(());
        self.task.await.unwrap_or(Ok(()))
    }
}

/// Loads the first model, binds, and serves in the background (on the
/// current tokio runtime).
pub async fn start(config: Config) -> pinhole::Result<Server> {
    let model = match &config.model {
        Some(path) => {
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| path.display().to_string());
            Model::load(path, &name)?
        }
        None => Model::builtin("default")?,
    };
    let models = match &config.models {
        Some(dir) => Some(ModelDir::new(dir).map_err(|e| pinhole::Error::Io {
            path: dir.clone(),
            source: e,
        })?),
        None => None,
    };
    let listener = tokio::net::TcpListener::bind((config.host, config.port))
        .await
        .map_err(|e| {
            pinhole::Error::invalid(format!(
                "cannot listen on {}:{}: {e}",
                config.host, config.port
            ))
        })?;
    let addr = listener
        .local_addr()
        .map_err(|e| pinhole::Error::invalid(format!("no local address: {e}")))?;
    let upload_dir = std::env::temp_dir().join(format!(
        "pinhole-serve-{}-{}",
        std::process::id(),
        addr.port()
    ));
    let state = Arc::new(State {
        renders: Arc::new(Semaphore::new(config.renders.max(1))),
        waiting: Arc::new(Semaphore::new(config.waiting)),
        uploads: Arc::new(Semaphore::new(1)),
        config,
        models,
        model: RwLock::new(Arc::new(model)),
        port: addr.port(),
        upload_dir: upload_dir.clone(),
    });
    let app = api::router(state);
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let task = tokio::spawn(async move {
        let served = axum::serve(
            listener,
            app.into_make_service_with_connect_info::<SocketAddr>(),
        )
        .with_graceful_shutdown(async move {
            let _ = stopped.await;
        })
        .await;
        let _ = std::fs::remove_dir_all(&upload_dir);
        served
    });
    Ok(Server { addr, stop, task })
}

/// `pinhole serve`: serves until Ctrl-C, printing the URL (and a warning
/// line when bound beyond loopback); `open` starts the desktop's browser.
pub fn run(config: Config, open: bool) -> pinhole::Result<()> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| pinhole::Error::invalid(format!("cannot start the server: {e}")))?;
    runtime.block_on(async move {
        if !config.host.is_loopback() {
            eprintln!(
                "warning: serving on {} reaches beyond this machine: anyone who can connect sees the models and can upload",
                config.host
            );
        }
        let server = start(config).await?;
        println!("pinhole serve: {}", server.url());
        if open {
            if let Err(e) = std::process::Command::new("xdg-open")
                .arg(server.url())
                .spawn()
            {
                eprintln!("warning: --open: cannot start a browser (xdg-open: {e})");
            }
        }
        let _ = tokio::signal::ctrl_c().await;
        eprintln!("pinhole serve: stopping");
        server
            .stop()
            .await
            .map_err(|e| pinhole::Error::invalid(format!("the server failed: {e}")))
    })
}
