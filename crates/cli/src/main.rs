//! `pintwin`: run, check, train and serve insertion scenarios on the twin or a real UR10.

mod backend;
mod check;
mod kin;
mod pim_bench;
mod record;
mod rtde;
mod run;
mod train;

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
    /// Run a scenario: one insertion episode per site on the chosen backend.
    Run {
        /// Scenario file (TOML).
        file: PathBuf,
        /// Where to run.
        #[arg(long, value_enum, default_value_t = Backend::Sim)]
        backend: Backend,
        /// Controller address for `--backend rtde` (HOST or HOST:PORT, port 30004 by default).
        #[arg(long)]
        host: Option<String>,
        /// Port of the controller's script interface (RTDE backend).
        #[arg(long, default_value_t = 30002)]
        script_port: u16,
        /// RTDE backend: stream state and log the commands it would send, sending none.
        #[arg(long)]
        dry_run: bool,
        /// RTDE backend: a data package late by this many controller periods is a stalled
        /// stream (raise it only against a lock-step virtual controller, whose cycles take as
        /// long as the twin's physics).
        #[arg(long, default_value_t = 2.0)]
        stall_periods: f64,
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
        /// Stream the run to a running rerun viewer at this URL instead of a file.
        #[arg(long, value_name = "URL")]
        connect: Option<String>,
    },
    /// Serve the scenario's twin as a UR controller over RTDE (and its script port).
    ServeRtde {
        /// Scenario file (TOML).
        file: PathBuf,
        /// Address of the RTDE port.
        #[arg(long, default_value = "127.0.0.1:30004")]
        bind: String,
        /// Port of the script interface on the same IP (0: any free port).
        #[arg(long, default_value_t = 30002)]
        script_port: u16,
        /// Seed of the twin's world (as `pintwin run --seed`).
        #[arg(long)]
        seed: Option<u64>,
        /// Advance one controller cycle per client cycle instead of at wall-clock rate, so a
        /// run over RTDE reproduces a run on the twin.
        #[arg(long)]
        lock_step: bool,
    },
    /// Learn the stack's parameters (the paper's SLM) from a training file.
    Train {
        /// Training file (`scenarios/train/*.toml`).
        file: PathBuf,
        /// Output folder: checkpoint, params.toml, curve.csv, report.md.
        #[arg(long)]
        out: PathBuf,
        /// Rollout threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Continue from the checkpoint in `--out`.
        #[arg(long)]
        resume: bool,
    },
    /// Forward kinematics: the pose at joint angles Q1..Q6 (rad).
    Fk {
        /// Which frame to print.
        #[arg(long, value_enum, default_value_t = kin::Frame::Tool)]
        frame: kin::Frame,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Joint angles (rad).
        #[arg(num_args = 6, allow_negative_numbers = true, required = true)]
        q: Vec<f64>,
    },
    /// Inverse kinematics: every joint solution of the tool pose X Y Z (m) RX RY RZ (rad).
    Ik {
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Position (m) and rotation vector (rad).
        #[arg(num_args = 6, allow_negative_numbers = true, required = true)]
        pose: Vec<f64>,
    },
    /// The PIM benchmark: PIM against the random baseline on seeded defective-chip tasks.
    PimBench {
        /// Number of tasks.
        #[arg(long, default_value_t = 100)]
        tasks: usize,
        /// Seed of the task set.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Write the result as JSON to this file.
        #[arg(long, value_name = "OUT")]
        json: Option<PathBuf>,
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
            script_port,
            dry_run,
            stall_periods,
            seed,
            params,
            json,
            record,
            connect,
        } => run::run(&run::RunArgs {
            file,
            connect,
            backend,
            host,
            seed,
            params,
            json,
            record,
            dry_run,
            script_port,
            stall_periods,
        }),
        Command::ServeRtde {
            file,
            bind,
            script_port,
            seed,
            lock_step,
        } => rtde::serve(&rtde::ServeArgs {
            file: &file,
            bind: &bind,
            script_port,
            seed,
            lock_step,
        }),
        Command::Train {
            file,
            out,
            threads,
            resume,
        } => train::train(&train::TrainArgs {
            file,
            out,
            threads,
            resume,
        }),
        Command::Fk { frame, json, q } => kin::fk(&q, frame, json),
        Command::Ik { json, pose } => kin::ik(&pose, json),
        Command::PimBench { tasks, seed, json } => {
            pim_bench::pim_bench(tasks, seed, json.as_deref())
        }
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("pintwin: {e:#}");
            let bad_training_file = matches!(
                e.downcast_ref::<pintwin_slm::SlmError>(),
                Some(
                    pintwin_slm::SlmError::Parse { .. }
                        | pintwin_slm::SlmError::Invalid { .. }
                        | pintwin_slm::SlmError::Scenario(_)
                )
            );
            if e.downcast_ref::<pintwin_episode::ScenarioError>().is_some() || bad_training_file {
                ExitCode::from(EXIT_BAD_INPUT)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
