//! `cargo xtask ci | bench`: what CI runs, runnable locally. Depends on no project crate.

use std::process::{Command, ExitCode};

const USAGE: &str = "usage: cargo xtask <ci|test|bench>
  ci     fmt check, clippy -D warnings on all targets, tests, docs -D warnings, benches build
  test   the test command (what the README and .ci/run call)
  bench  run the criterion benches (release)";

fn main() -> ExitCode {
    let task = std::env::args().nth(1);
    let result = match task.as_deref() {
        Some("ci") => ci(),
        Some("test") => test(),
        Some("bench") => run("cargo", &["bench", "--workspace"], &[]),
        _ => {
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("xtask: {msg}");
            ExitCode::FAILURE
        }
    }
}

fn ci() -> Result<(), String> {
    run("cargo", &["fmt", "--all", "--", "--check"], &[])?;
    run(
        "cargo",
        &[
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ],
        &[],
    )?;
    test()?;
    run(
        "cargo",
        &["doc", "--workspace", "--no-deps"],
        &[("RUSTDOCFLAGS", "-D warnings")],
    )?;
    run("cargo", &["bench", "--workspace", "--no-run"], &[])
}

/// The project's test command: the one the README gives and `.ci/run` calls.
fn test() -> Result<(), String> {
    run("cargo", &["test", "--workspace", "--release"], &[])
}

fn run(program: &str, args: &[&str], env: &[(&str, &str)]) -> Result<(), String> {
    eprintln!("$ {program} {}", args.join(" "));
    let status = Command::new(program)
        .args(args)
        .envs(env.iter().copied())
        .status()
        .map_err(|e| format!("cannot start {program}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("`{program} {}` failed ({status})", args.join(" ")))
    }
}
