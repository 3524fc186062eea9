//! `pintwin train FILE --out DIR`: one of the paper's learning phases (SLM), with a progress
//! bar, a checkpoint after every iteration (`--resume`) and the results in DIR.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use pintwin_core::{Joints, WorldTruth};
use pintwin_episode::Scenario;
use pintwin_episode::report::SECONDS_PER_PIN_CHECK;
use pintwin_kinematics::UrKinematics;
use pintwin_slm::{Progress, SECONDS_PER_QP_STEP, TrainConfig, TrainOptions};

use crate::backend;

/// What `pintwin train` was asked to do.
#[derive(Debug)]
pub(crate) struct TrainArgs {
    /// Training file (TOML, `[train]`).
    pub(crate) file: PathBuf,
    /// Output folder.
    pub(crate) out: PathBuf,
    /// Rollout threads (default: all cores).
    pub(crate) threads: Option<usize>,
    /// Continue from DIR's checkpoint.
    pub(crate) resume: bool,
}

/// Runs the training file's phase and writes its results.
pub(crate) fn train(args: &TrainArgs) -> anyhow::Result<ExitCode> {
    let config = TrainConfig::load(&args.file)?;
    eprintln!(
        "pintwin train: phase {}, {} iterations x {} candidates x {} episodes, seed {}",
        config.phase.name(),
        config.iterations,
        config.population,
        config.episodes_per_candidate,
        config.seed
    );
    eprintln!(
        "compute-cost model: t_comp = {SECONDS_PER_PIN_CHECK:e} s per PIM pin check, OCCT \
         {SECONDS_PER_QP_STEP:e} s per QP step (calibrated once; the measured units are in \
         report.md)"
    );
    let kinematics = UrKinematics::ur10();
    let factory = |truth: &WorldTruth, scenario: &Scenario, q0: Joints, seed: u64| {
        backend::sim(truth, scenario, q0, seed, &kinematics)
    };
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(config.iterations as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] iteration {pos}/{len} ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let hidden = bar.is_hidden();
    let mut on_progress = |p: &Progress| {
        for f in &p.failures {
            if !p.replayed {
                if hidden {
                    eprintln!("rollout failed: {f}");
                } else {
                    bar.println(format!("rollout failed: {f}"));
                }
            }
        }
        bar.set_position(p.iteration as u64);
        bar.set_message(format!(
            "best {:.3} mean {:.3} {:.1} rollouts/s{}",
            p.best_reward,
            p.mean_reward,
            p.rollouts_per_s,
            if p.replayed { " (replayed)" } else { "" }
        ));
        if hidden && !p.replayed {
            eprintln!(
                "iteration {}/{}: best {:.3}, mean {:.3}, {:.1} rollouts/s",
                p.iteration, p.iterations, p.best_reward, p.mean_reward, p.rollouts_per_s
            );
        }
    };
    let options = TrainOptions {
        threads: args.threads,
        out_dir: args.out.clone(),
        resume: args.resume,
    };
    let outcome = pintwin_slm::train(&config, &factory, &options, &mut on_progress)
        .with_context(|| format!("training {}", args.file.display()))?;
    bar.finish_and_clear();
    pintwin_slm::write_outputs(&args.out, &config, &outcome)
        .with_context(|| format!("writing the results into {}", args.out.display()))?;
    let ev = &outcome.evaluation;
    println!(
        "{}: {} rollouts in {:.1} s on {} threads ({:.1} s evaluation)",
        config.phase.name(),
        outcome
            .history
            .iter()
            .map(|h| h.rollouts.len())
            .sum::<usize>(),
        outcome.wall_s,
        outcome.threads,
        outcome.eval_wall_s
    );
    if let Some(k) = outcome.converged_after {
        println!(
            "  converged after {k} of {} iterations (step below tol_x = {})",
            config.iterations, config.tol_x
        );
    }
    for (d, v) in config.space.dims.iter().zip(&outcome.values) {
        println!("  {} = {v}", d.key);
    }
    println!(
        "held-out evaluation ({} rollouts each): start mean reward {:.3} (sd {:.3}, success {:.2}), \
         learned {:.3} (sd {:.3}, success {:.2})",
        ev.rollouts,
        ev.start.mean_reward,
        ev.start.sd_reward,
        ev.start.success_rate,
        ev.learned.mean_reward,
        ev.learned.sd_reward,
        ev.learned.success_rate
    );
    println!(
        "  learned minus start on the same held-out rollouts: {:+.3} (standard error {:.3})",
        ev.gain, ev.gain_se
    );
    if ev.learned_is_worse() {
        eprintln!(
            "warning: the learned parameters did worse than the start on the held-out rollouts \
             (by more than two standard errors); the training fitness was too noisy for this \
             budget (more episodes per candidate or iterations), so do not use them as they are"
        );
    }
    println!(
        "wrote {}/params.toml, learned.toml, curve.csv, curve.png, report.md",
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
