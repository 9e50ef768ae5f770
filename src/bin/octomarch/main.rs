//! The `octomarch` command line. Exit codes: 0 success, 1 failure while running,
//! 2 bad input or usage. `--json` prints one JSON object on stdout; human text goes to stderr.

mod animate;
mod args;
mod bench;
mod export_cmd;
mod progress;
mod quality_cmd;
mod render_cmd;
mod window_cmd;

use args::{Cli, Command};
use clap::Parser;
use std::process::ExitCode;

/// A failure with its exit code: 2 for bad input, 1 for failures while running.
#[derive(Debug)]
pub struct Failure {
    /// Exit code.
    pub code: u8,
    /// One-line message (printed after `error: `).
    pub message: String,
}

impl Failure {
    /// Bad input or usage (exit 2).
    pub fn input(message: impl Into<String>) -> Self {
        Failure { code: 2, message: message.into() }
    }
    /// Something failed while running (exit 1).
    pub fn runtime(message: impl Into<String>) -> Self {
        Failure { code: 1, message: message.into() }
    }
}

impl From<octomarch::ScriptError> for Failure {
    fn from(e: octomarch::ScriptError) -> Self {
        Failure::input(e.to_string())
    }
}

/// Loads a scene at time `t` and shows its warnings on stderr (they never stop the command).
pub(crate) fn load_scene(name: &str, t: f64) -> Result<octomarch::Scene, octomarch::ScriptError> {
    let scene = octomarch::load_scene(name, t)?;
    for w in &scene.warnings {
        eprintln!("warning: {name}: {w}");
    }
    Ok(scene)
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if e.use_stderr() => {
            // One line, like every other bad input: clap's own message, without its usage block.
            let text = e.render().to_string();
            eprintln!("{}", text.lines().next().unwrap_or("error: bad arguments"));
            return ExitCode::from(2);
        }
        Err(e) => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    let result = match cli.command {
        None => render_cmd::default_run(),
        Some(Command::Render(a)) => render_cmd::run(a),
        Some(Command::Bench(a)) => bench::run(a),
        Some(Command::Window(a)) => window_cmd::run(a),
        Some(Command::Error(a)) => quality_cmd::error(a),
        Some(Command::Pareto(a)) => quality_cmd::pareto(a),
        Some(Command::Animate(a)) => animate::run(a),
        Some(Command::Gif(a)) => animate::gif(a),
        Some(Command::Check(a)) => quality_cmd::check(a),
        Some(Command::Export(a)) => export_cmd::run(a),
        Some(Command::Scenes) => {
            for (name, about, _) in octomarch::BUILTIN_SCENES {
                println!("{name:24} {about}");
            }
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", f.message.lines().next().unwrap_or("failed"));
            ExitCode::from(f.code)
        }
    }
}
