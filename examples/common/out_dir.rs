//! The command-line shape shared by the examples that take one OUT_DIR.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Parses `NAME OUT_DIR`, runs `run` on it, and turns errors into one line
/// on stderr (exit 2 for usage, 1 for failures).
pub fn main_with_out_dir(name: &str, run: impl FnOnce(&Path) -> Result<(), String>) -> ExitCode {
    let usage = format!("usage: cargo run --release --example {name} -- OUT_DIR");
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = match args.as_slice() {
        [a] if a == "-h" || a == "--help" => Err(usage),
        [a] if !a.starts_with('-') => Ok(PathBuf::from(a)),
        [] => Err(format!("missing OUT_DIR; {usage}")),
        _ => Err(format!("expected exactly one argument, OUT_DIR; {usage}")),
    };
    let dir = match dir {
        Ok(d) => d,
        Err(msg) => {
            eprintln!("{name}: {msg}");
            return ExitCode::from(2);
        }
    };
    match run(&dir) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{name}: {e}");
            ExitCode::FAILURE
        }
    }
}
