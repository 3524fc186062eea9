//! The final held-out comparison decides what a run returns: the learned parameters when the
//! paired comparison shows them no worse than the start, else the start, with both written.

use pintwin_slm::{ParamSpace, RolloutJob, RolloutMetrics, RolloutRunner, TrainConfig};

use crate::common::config;

/// A quadratic reward over the normalised searched values whose optimum during training
/// (`train_at`) may differ from the one on the held-out worlds (`eval_at`): a training
/// fitness that misleads, as a noisy or too small budget does. Held-out worlds scale the
/// penalty by a world factor in [0.5, 1.5), so the paired differences spread.
struct Misleading {
    space: ParamSpace,
    train_at: Vec<f64>,
    eval_at: Vec<f64>,
}

impl Misleading {
    fn normalised(&self, job: &RolloutJob) -> Vec<f64> {
        self.space
            .dims
            .iter()
            .zip(self.space.values_of(&job.params))
            .map(|(d, v)| (v - d.min) / (d.max - d.min))
            .collect()
    }
}

impl RolloutRunner for Misleading {
    fn run(&self, job: &RolloutJob) -> RolloutMetrics {
        let held_out = job.iteration == usize::MAX;
        let target = if held_out {
            &self.eval_at
        } else {
            &self.train_at
        };
        let d2: f64 = self
            .normalised(job)
            .iter()
            .zip(target)
            .map(|(u, t)| (u - t).powi(2))
            .sum();
        let world = 0.5 + (job.world_seed % 1000) as f64 / 1000.0;
        RolloutMetrics {
            success: true,
            outcome: pintwin_core::EpisodeOutcome::Inserted.into(),
            attempts: 1,
            reward: -d2 * if held_out { world } else { 1.0 },
            ..Default::default()
        }
    }

    fn failed_reward(&self) -> f64 {
        -10.0
    }
}

const TEXT: &str = "[train]\nphase = \"occt_sia\"\nscenario = \"../nominal.toml\"\n\
                    iterations = 12\npopulation = 6\nelite = 3\nsigma0 = 0.3\nseed = 1\n\
                    episodes_per_candidate = 1\n";

fn run(c: &TrainConfig, r: &Misleading, out: &std::path::Path) -> pintwin_slm::TrainOutcome {
    let options = pintwin_slm::TrainOptions {
        threads: Some(2),
        out_dir: out.to_owned(),
        resume: false,
    };
    let o = pintwin_slm::train_with(c, r, r, &options, &mut |_| {}).unwrap();
    pintwin_slm::write_outputs(out, c, &o).unwrap();
    o
}

/// The start, moved by `shift` in every normalised coordinate (kept inside the range).
fn shifted(space: &ParamSpace, shift: f64) -> Vec<f64> {
    space
        .start_normalised()
        .iter()
        .map(|u| {
            if u + shift <= 1.0 {
                u + shift
            } else {
                u - shift
            }
        })
        .collect()
}

#[test]
fn a_learned_set_worse_on_the_held_out_worlds_is_not_returned() {
    let c = config(&format!("{TEXT}eval_rollouts = 16\n"));
    let r = Misleading {
        space: c.space.clone(),
        train_at: shifted(&c.space, 0.4),
        eval_at: c.space.start_normalised(),
    };
    let dir = tempfile::tempdir().unwrap();
    let o = run(&c, &r, dir.path());
    let ev = &o.evaluation;
    assert!(ev.gain < 0.0 && ev.gain_se > 0.0, "{ev:?}");
    assert!(!ev.learned_is_no_worse());
    assert!(o.kept_start);
    assert_eq!(o.params, o.start_params);
    assert_eq!(o.values, o.start_values);
    assert_ne!(o.learned_values, o.start_values, "the search moved");
    // Both sets are written; params.toml and learned.toml hold the start and say so.
    let params = pintwin_episode::Params::load(&dir.path().join("params.toml")).unwrap();
    assert_eq!(params, o.start_params);
    let kept = |f: &str| {
        pintwin_episode::Params::default()
            .overlay(&dir.path().join(f))
            .unwrap()
    };
    assert_eq!(kept("learned.toml"), kept("start.toml"));
    assert_eq!(
        c.space.values_of(&kept("cmaes-mean.toml")),
        c.space.values_of(&o.learned_params)
    );
    let head = std::fs::read_to_string(dir.path().join("learned.toml")).unwrap();
    assert!(
        head.starts_with("# pintwin train: the start parameters are kept"),
        "{head}"
    );
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(
        md.contains("**Verdict: the start parameters are kept"),
        "{md}"
    );
}

#[test]
fn a_learned_set_better_on_the_held_out_worlds_is_returned() {
    let c = config(&format!("{TEXT}eval_rollouts = 16\n"));
    let target = shifted(&c.space, 0.4);
    let r = Misleading {
        space: c.space.clone(),
        train_at: target.clone(),
        eval_at: target,
    };
    let dir = tempfile::tempdir().unwrap();
    let o = run(&c, &r, dir.path());
    let ev = &o.evaluation;
    assert!(
        ev.gain - 2.0 * ev.gain_se > 0.0 && ev.gain_se > 0.0,
        "{ev:?}"
    );
    assert!(!o.kept_start);
    assert_eq!(o.params, o.learned_params);
    assert_eq!(o.values, o.learned_values);
    let params = pintwin_episode::Params::load(&dir.path().join("params.toml")).unwrap();
    assert_eq!(params, o.learned_params);
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(
        md.contains("**Verdict: the learned parameters are returned"),
        "{md}"
    );
}

#[test]
fn one_held_out_rollout_cannot_tell_and_keeps_the_start() {
    let short = TEXT.replace("iterations = 12", "iterations = 3");
    let c = config(&format!("{short}eval_rollouts = 1\n"));
    let target = shifted(&c.space, 0.4);
    let r = Misleading {
        space: c.space.clone(),
        train_at: target.clone(),
        eval_at: target,
    };
    let dir = tempfile::tempdir().unwrap();
    let o = run(&c, &r, dir.path());
    assert!(o.evaluation.gain > 0.0, "{:?}", o.evaluation);
    assert!(o.kept_start, "a single world gives no standard error");
    assert_eq!(o.params, o.start_params);
}
