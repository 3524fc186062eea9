//! `pintwin pim-bench`: the paper's PIM benchmark, the PIM against the random baseline.

use std::path::Path;
use std::process::ExitCode;

use pintwin_pim::bench::{BenchConfig, run};

/// Runs `tasks` seeded tasks and prints (and optionally writes) the comparison.
pub(crate) fn pim_bench(tasks: usize, seed: u64, json: Option<&Path>) -> anyhow::Result<ExitCode> {
    if tasks == 0 {
        anyhow::bail!("--tasks must be at least 1");
    }
    let config = BenchConfig {
        tasks,
        seed,
        ..BenchConfig::default()
    };
    eprintln!("pim-bench: {tasks} defective-chip tasks, seed {seed}, 20 trials each");
    let report = run(&config)?;
    let text = serde_json::to_string_pretty(&report)?;
    println!("{text}");
    if let Some(p) = json {
        crate::run::write_atomic(p, text.as_bytes())?;
    }
    Ok(ExitCode::SUCCESS)
}
