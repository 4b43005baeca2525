//! The `pinhole` command line: argument parsing, progress and error
//! reporting around the library. All rendering lives in the `pinhole` crate.

mod bench;
mod bench_bsp;
mod bench_trace;
mod cull;
mod render;
mod scanout;
mod texture;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A CPU renderer implementing the classic graphics pipeline.
#[derive(Parser)]
#[command(name = "pinhole", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a model (OBJ, PLY, STL) or the built-in scene to a PNG.
    Render(Box<render::RenderArgs>),
    /// Send an image down a virtual display cable (VESA/CEA timing) and
    /// write the signal as a VCD waveform.
    Scanout(scanout::ScanoutArgs),
    /// Measure the renderer on the peers' workloads.
    Bench {
        #[command(subcommand)]
        work: bench::BenchCommand,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                // No subcommand: the help, and the exit status of a usage error.
                let _ = e.print();
                return ExitCode::from(2);
            }
            // One line: clap's first line names the argument and the problem.
            let text = e.render().to_string();
            eprintln!("{}", text.lines().next().unwrap_or("error: bad arguments"));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Render(args) => render::run(&args),
        Command::Bench { work } => bench::run(&work),
        Command::Scanout(args) => scanout::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The most worker threads accepted: far more than any machine's cores,
/// few enough that starting them is cheap.
const MAX_THREADS: usize = 1024;

/// Sets the size of rayon's global pool (all cores when `None`).
pub(crate) fn set_threads(threads: Option<usize>) -> Result<(), pinhole::Error> {
    if let Some(n) = threads {
        if n == 0 {
            return Err(pinhole::Error::invalid("--threads must be at least 1"));
        }
        if n > MAX_THREADS {
            return Err(pinhole::Error::Limits(format!(
                "--threads {n} is too many: at most {MAX_THREADS}"
            )));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| pinhole::Error::invalid(format!("cannot start {n} threads: {e}")))?;
    }
    Ok(())
}
