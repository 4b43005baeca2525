//! The `pinhole` command line: argument parsing, progress and error
//! reporting around the library. All rendering lives in the `pinhole` crate.
//!
//! Modules, lowest first: `args` (shared argument helpers) and `exit`
//! (exit statuses); the commands `render/`, `bench/`, `scene_cmd`,
//! `scanout` (which renders through `render::prepare`), `serve` (the
//! `pinhole-serve` crate's viewer), using each other
//! only downwards; this file, which parses and dispatches (and prints the
//! settings table for `pinhole settings`).

mod args;
mod bench;
mod exit;
mod render;
mod scanout;
mod scene_cmd;
mod serve;

use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// A CPU renderer implementing the classic graphics pipeline.
#[derive(Parser)]
#[command(name = "pinhole", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a model (OBJ, PLY, STL), a scene file (.toml) or the built-in
    /// scene to a PNG.
    Render(Box<render::RenderArgs>),
    /// Print the built-in scene file, or check a scene file.
    Scene(scene_cmd::SceneArgs),
    /// Send an image down a virtual display cable (VESA/CEA timing) and
    /// write the signal as a VCD waveform.
    Scanout(scanout::ScanoutArgs),
    /// Print the render settings (every flag of `render`, every `[render]`
    /// key of a scene file, every Python keyword) as a Markdown table.
    Settings {
        /// Name them as flags (`--max-depth`) or as keys (`max_depth`).
        #[arg(long, value_parser = ["flag", "key"], default_value = "flag")]
        names: String,
    },
    /// Serve an interactive viewer in the browser (every setting, every
    /// stage of the pipeline) and print its URL.
    Serve(serve::ServeArgs),
    /// Measure the renderer on the peers' workloads.
    Bench {
        #[command(subcommand)]
        work: bench::BenchCommand,
    },
}

fn main() -> ExitCode {
    // The matches too: `render` asks which flags were given, so that a scene
    // file's settings fill in only the others.
    let parsed = Cli::command()
        .mut_subcommand("render", |c| c.args(render::setting_args()))
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m).map(|cli| (cli, m)));
    let (cli, matches) = match parsed {
        Ok(parsed) => parsed,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                // No subcommand: the help, and the exit status of a usage error.
                let _ = e.print();
                return ExitCode::from(exit::USAGE);
            }
            eprintln!("{}", one_line_error(&e));
            return ExitCode::from(exit::USAGE);
        }
    };
    ExitCode::from(exit::guarded(|| {
        // A PINHOLE_ISA this CPU cannot run is an error, not a silent
        // fallback.
        pinhole::math::isa::from_env()?;
        // The test of the internal-error path (crates/pinhole-cli/tests/
        // robust.rs) sets this: there is no input that panics on purpose.
        if std::env::var_os("PINHOLE_INTERNAL_PANIC").is_some() {
            panic!("PINHOLE_INTERNAL_PANIC is set");
        }
        run(cli.command, &matches)
    }))
}

fn run(command: Command, matches: &clap::ArgMatches) -> pinhole::Result<()> {
    match command {
        Command::Render(args) => render::run(&args, matches.subcommand_matches("render")),
        Command::Scene(args) => scene_cmd::run(&args),
        Command::Bench { work } => bench::run(&work),
        Command::Scanout(args) => scanout::run(&args),
        Command::Serve(args) => serve::run(&args),
        Command::Settings { names } => {
            use pinhole::render::settings::{markdown_table, Naming};
            let naming = if names == "key" {
                Naming::Key
            } else {
                Naming::Flag
            };
            print!("{}", markdown_table(naming));
            Ok(())
        }
    }
}

/// A clap error as one line: clap's first line, which names the argument
/// and the problem, followed for a value outside a closed list (the flags
/// of a `ValueEnum`) by the list, which clap puts on a later line: "…
/// '--shadows <SHADOWS>' (expected on or off)", as the flags parsed by
/// `FromStr` say it.
fn one_line_error(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let text = e.render().to_string();
    let first = text.lines().next().unwrap_or("error: bad arguments");
    let valid = match e.get(ContextKind::ValidValue) {
        Some(ContextValue::Strings(values)) if e.kind() == ErrorKind::InvalidValue => values,
        _ => return first.to_string(),
    };
    match valid.split_last() {
        Some((last, rest)) if !rest.is_empty() => {
            format!("{first} (expected {} or {last})", rest.join(", "))
        }
        Some((only, _)) => format!("{first} (expected {only})"),
        None => first.to_string(),
    }
}
