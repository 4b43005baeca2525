//! `pinhole serve`: the interactive viewer in the browser. The flags are
//! parsed here; the server is the `pinhole-serve` crate.

use std::net::IpAddr;
use std::path::PathBuf;

/// `pinhole serve [MODEL|SCENE.toml] [--host] [--port] [--models DIR] [--open]`.
#[derive(clap::Args, Debug)]
pub struct ServeArgs {
    /// A model or scene file shown first (default: the built-in scene).
    pub model: Option<PathBuf>,
    /// The address to listen on; anything but loopback gets a warning line.
    #[arg(long, default_value = "127.0.0.1")]
    pub host: IpAddr,
    /// The port (0: any free one; the URL printed says which).
    #[arg(long, default_value_t = 8000)]
    pub port: u16,
    /// The folder whose models the page lists and opens (only files under
    /// it are read).
    #[arg(long, value_name = "DIR")]
    pub models: Option<PathBuf>,
    /// The largest upload, in MiB.
    #[arg(long, default_value_t = 256, value_name = "MIB")]
    pub max_upload: u64,
    /// Open the page in the desktop's browser.
    #[arg(long)]
    pub open: bool,
}

/// Serves until Ctrl-C.
pub fn run(args: &ServeArgs) -> pinhole::Result<()> {
    let config = pinhole_serve::Config {
        host: args.host,
        port: args.port,
        model: args.model.clone(),
        models: args.models.clone(),
        max_upload: args.max_upload.saturating_mul(1 << 20),
        ..pinhole_serve::Config::default()
    };
    pinhole_serve::run(config, args.open)
}
