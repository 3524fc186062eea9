//! `pintwin`: run, check, train and serve insertion scenarios on the twin or a real UR10.

mod check;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

/// A physics-simulated digital twin of a UR10 inserting multi-pin IC sockets, and the
/// insertion stack (SIA, OCCT, PIM, SLM) that runs on it and on the real robot.
#[derive(Debug, Parser)]
#[command(name = "pintwin", version, about, long_about = None)]
struct Cli {
    /// Print a complete scenario file with every default and exit.
    #[arg(long)]
    print_defaults: bool,
    #[command(subcommand)]
    command: Option<Command>,
}

/// Where the stack runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Backend {
    /// The rapier twin.
    Sim,
    /// A Universal Robots controller over RTDE (`--host`).
    Rtde,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Validate a scenario and print what it resolved.
    Check {
        /// Scenario file (TOML).
        file: PathBuf,
    },
    /// Run a scenario: one insertion episode (or a batch) on the chosen backend.
    Run {
        /// Scenario file (TOML).
        file: PathBuf,
        /// Where to run.
        #[arg(long, value_enum, default_value_t = Backend::Sim)]
        backend: Backend,
        /// Controller address for `--backend rtde` (HOST or HOST:PORT, port 30004 by default).
        #[arg(long)]
        host: Option<String>,
        /// Seed for every random choice (overrides the scenario's).
        #[arg(long)]
        seed: Option<u64>,
        /// Parameter file (`pintwin train` writes one) laid over the scenario's parameters.
        #[arg(long)]
        params: Option<PathBuf>,
        /// Write the episode report as JSON to this file.
        #[arg(long, value_name = "OUT")]
        json: Option<PathBuf>,
        /// Write a rerun recording (.rrd) of the run to this file.
        #[arg(long, value_name = "OUT.rrd")]
        record: Option<PathBuf>,
    },
}

/// Exit codes: 0 finished, 1 runtime error, 2 bad input.
const EXIT_BAD_INPUT: u8 = 2;

fn main() -> ExitCode {
    let cli = Cli::parse();
    if cli.print_defaults {
        print!("{}", pintwin_episode::Scenario::defaults_toml());
        return ExitCode::SUCCESS;
    }
    let Some(command) = cli.command else {
        eprintln!("pintwin: no command given; try `pintwin --help`");
        return ExitCode::from(EXIT_BAD_INPUT);
    };
    let result = match command {
        Command::Check { file } => check::run(&file),
        Command::Run {
            file,
            backend,
            host,
            seed,
            params,
            json,
            record,
        } => run_stub(&file, backend, host, seed, params, json, record),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("pintwin: {e:#}");
            if e.downcast_ref::<pintwin_episode::ScenarioError>().is_some() {
                ExitCode::from(EXIT_BAD_INPUT)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

fn run_stub(
    file: &std::path::Path,
    backend: Backend,
    host: Option<String>,
    seed: Option<u64>,
    params: Option<PathBuf>,
    json: Option<PathBuf>,
    record: Option<PathBuf>,
) -> anyhow::Result<ExitCode> {
    let scenario = pintwin_episode::Scenario::load(file)?;
    if backend == Backend::Rtde && host.is_none() {
        anyhow::bail!("--backend rtde needs --host ADDR (the controller's address)");
    }
    if let Some(p) = &params {
        scenario.params.overlay(p)?;
    }
    let _ = (seed, json, record);
    eprintln!(
        "pintwin: scenario {} is valid, but the episode runner is not built yet \
         (missing: sia, occt, pim, sim, rtde, viz crates)",
        scenario.name
    );
    Ok(ExitCode::FAILURE)
}
