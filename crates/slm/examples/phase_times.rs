//! Wall time of whole learning phases: `cargo run --release -p pintwin-slm --example
//! phase_times -- [--threads N] [--iterations K] FILE...` runs each training file into
//! `target/phase-times/` on the rapier twin (as `pintwin train` does, without the safety
//! layers) and prints its wall time, rollouts per second and the held-out evaluation.
//! `--iterations` replaces the files' counts, e.g. the paper's budgets: 250 for
//! `learn-occt-sia.toml`, 90 for `finetune.toml`.

use std::path::PathBuf;
use std::time::Instant;

use pintwin_core::{Joints, WorldTruth};
use pintwin_episode::Scenario;
use pintwin_sim::SimArm;
use pintwin_slm::{TrainConfig, TrainOptions};

fn sim(truth: &WorldTruth, s: &Scenario, q0: Joints, seed: u64) -> Result<SimArm, String> {
    SimArm::new(truth, &s.twin, q0, seed).map_err(|e| e.to_string())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut take = |key: &str| -> Option<usize> {
        let i = args.iter().position(|a| a == key)?;
        let v = args.get(i + 1).and_then(|t| t.parse().ok());
        args.drain(i..(i + 2).min(args.len()));
        v
    };
    let threads = take("--threads");
    let iterations = take("--iterations");
    for file in args {
        let mut config = TrainConfig::load(&PathBuf::from(&file))?;
        if let Some(k) = iterations {
            config.iterations = k;
        }
        let stem = PathBuf::from(&file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let out = PathBuf::from("target/phase-times").join(&stem);
        let options = TrainOptions {
            threads,
            out_dir: out.clone(),
            resume: false,
        };
        let t0 = Instant::now();
        let outcome = pintwin_slm::train(&config, &sim, &options, &mut |p| {
            eprintln!(
                "{stem}: iteration {}/{} best {:.3} mean {:.3} ({:.2} rollouts/s)",
                p.iteration, p.iterations, p.best_reward, p.mean_reward, p.rollouts_per_s
            );
        })?;
        let total = t0.elapsed().as_secs_f64();
        pintwin_slm::write_outputs(&out, &config, &outcome)?;
        let rollouts: usize = outcome.history.iter().map(|h| h.rollouts.len()).sum();
        let ev = &outcome.evaluation;
        println!(
            "{stem}: {rollouts} rollouts, {:.1} s training ({:.2} rollouts/s) + {:.1} s evaluation \
             = {total:.1} s on {} threads; held-out reward start {:.3} (sd {:.3}, success {:.2}, \
             t_insert {:.3} s, attempts {:.2}) -> learned {:.3} (sd {:.3}, success {:.2}, \
             t_insert {:.3} s, attempts {:.2}); values {:?}",
            outcome.wall_s,
            rollouts as f64 / outcome.wall_s.max(1e-9),
            outcome.eval_wall_s,
            outcome.threads,
            ev.start.mean_reward,
            ev.start.sd_reward,
            ev.start.success_rate,
            ev.start.mean_t_insert_s,
            ev.start.mean_attempts,
            ev.learned.mean_reward,
            ev.learned.sd_reward,
            ev.learned.success_rate,
            ev.learned.mean_t_insert_s,
            ev.learned.mean_attempts,
            outcome.values
        );
    }
    Ok(())
}
