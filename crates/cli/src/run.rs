//! `pintwin run FILE`: one episode per site of a scenario on the chosen backend.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use pintwin_core::{Arm, ForceTorqueSensor, Observer};
use pintwin_episode::{
    BatchTotals, EpisodeOptions, EpisodeReport, Scenario, derive_seed, run_episode, sample_world,
    start_joints,
};
use pintwin_kinematics::UrKinematics;
use pintwin_pim::Proposer;
use serde::Serialize;

use crate::Backend;
use crate::backend;

/// What `pintwin run` was asked to do.
#[derive(Debug)]
pub(crate) struct RunArgs {
    pub(crate) file: PathBuf,
    pub(crate) backend: Backend,
    pub(crate) host: Option<String>,
    pub(crate) seed: Option<u64>,
    pub(crate) params: Option<PathBuf>,
    pub(crate) json: Option<PathBuf>,
    pub(crate) record: Option<PathBuf>,
    pub(crate) connect: Option<String>,
    pub(crate) dry_run: bool,
    pub(crate) script_port: u16,
    pub(crate) stall_periods: f64,
}

#[derive(Serialize)]
struct BatchJson<'a> {
    scenario: &'a str,
    seed: u64,
    totals: BatchTotals,
    episodes: &'a [EpisodeReport],
}

/// Runs the scenario; returns success when every episode finished (inserted or judged
/// un-insertable).
pub(crate) fn run(args: &RunArgs) -> anyhow::Result<ExitCode> {
    let mut scenario = Scenario::load(&args.file)?;
    if let Some(p) = &args.params {
        scenario.params = scenario.params.overlay(p)?;
    }
    if args.backend == Backend::Rtde && args.host.is_none() {
        anyhow::bail!("--backend rtde needs --host ADDR (the controller's address)");
    }
    let seed = args.seed.unwrap_or(scenario.seed);
    let mut observer = crate::record::open(
        args.record.as_deref(),
        args.connect.as_deref(),
        &scenario.name,
    )?;
    let kinematics = UrKinematics::ur10();
    let sites = scenario.sites();
    let mut reports = Vec::with_capacity(sites.len());
    for site in &sites {
        let truth = sample_world(&scenario, site, seed);
        let task = scenario.perceived_task(site);
        let q0 = start_joints(&kinematics, &task, scenario.start_height_m)?;
        let mut proposer = Proposer::new(
            &scenario.component,
            &scenario.board,
            &scenario.params.pim,
            derive_seed(seed, &[2, site.index as u64]),
        )
        .context("building the goal proposer")?;
        let options = EpisodeOptions::default();
        let report = match args.backend {
            Backend::Sim => {
                let arm_seed = derive_seed(seed, &[3, site.index as u64]);
                let mut arm = backend::sim(&truth, &scenario, q0, arm_seed, &kinematics)?;
                observer.observe(&pintwin_core::Event::Scene {
                    task: Box::new(truth.task.clone()),
                    defects: Some(truth.defects.clone()),
                });
                let mut r = run_episode(
                    &mut arm,
                    &task,
                    &scenario.params,
                    &mut proposer,
                    &kinematics,
                    &mut observer,
                    &options,
                )
                .with_context(|| format!("episode at site {}", site.index))?;
                r.damaged_pins = Some(backend::sim_inner(&arm).damaged_pins().len());
                r
            }
            Backend::Rtde => {
                let host = args.host.as_deref().unwrap_or_default();
                let mut arm = crate::rtde::connect(
                    host,
                    args.script_port,
                    args.stall_periods,
                    args.dry_run,
                    &scenario,
                    &kinematics,
                )?;
                run_on(
                    &mut arm,
                    &task,
                    &scenario,
                    &mut proposer,
                    &kinematics,
                    &mut observer,
                    &options,
                )
                .with_context(|| format!("episode at site {} over RTDE", site.index))?
            }
        };
        print_summary(&scenario, site.index, sites.len(), &report);
        reports.push(report);
    }
    let totals = BatchTotals::of(&reports);
    if sites.len() > 1 {
        println!(
            "batch: {}/{} inserted, {} attempts, {} collisions, peak {:.2} N, {} damaged pins",
            totals.inserted,
            totals.episodes,
            totals.attempts,
            totals.collisions,
            totals.peak_force_n,
            totals.damaged_pins
        );
    }
    if let Some(path) = &args.json {
        let text = if reports.len() == 1 {
            serde_json::to_string_pretty(&reports[0])?
        } else {
            serde_json::to_string_pretty(&BatchJson {
                scenario: &scenario.name,
                seed,
                totals,
                episodes: &reports,
            })?
        };
        write_atomic(path, text.as_bytes())?;
    }
    crate::record::finish(observer)?;
    Ok(ExitCode::SUCCESS)
}

fn run_on<A: Arm + ForceTorqueSensor + ?Sized>(
    arm: &mut A,
    task: &pintwin_core::Task,
    scenario: &Scenario,
    proposer: &mut Proposer,
    kinematics: &UrKinematics,
    observer: &mut impl Observer,
    options: &EpisodeOptions,
) -> anyhow::Result<EpisodeReport> {
    Ok(run_episode(
        arm,
        task,
        &scenario.params,
        proposer,
        kinematics,
        observer,
        options,
    )?)
}

fn print_summary(scenario: &Scenario, site: usize, sites: usize, r: &EpisodeReport) {
    let mut out = std::io::stdout().lock();
    let label = if sites > 1 {
        format!("{} site {site}", scenario.name)
    } else {
        scenario.name.clone()
    };
    let _ = writeln!(out, "{label}:");
    for a in &r.attempt_log {
        let _ = writeln!(
            out,
            "  attempt {:>2}: goal offset ({:+.3}, {:+.3}) mm, p = {:.2}, {}, peak {:.2} N",
            a.attempt,
            a.goal_offset_xy_m[0] * 1e3,
            a.goal_offset_xy_m[1] * 1e3,
            a.success_probability,
            a.outcome,
            a.peak_force_n
        );
    }
    let damaged = r
        .damaged_pins
        .map_or_else(|| "unknown".to_owned(), |d| d.to_string());
    let _ = writeln!(
        out,
        "  {}: {} ({} attempts, t_insert {:.2} s, {} collisions, peak {:.2} N, above 5 N {:.3} s, \
         {} damaged pins, {:.1} s covered)",
        r.outcome,
        r.reason,
        r.attempts,
        r.t_insert_s,
        r.collisions,
        r.peak_force_n,
        r.time_above_5n_s,
        damaged,
        r.duration_s
    );
}

/// Writes `bytes` to `path` through a temporary file and a rename, so a crash never leaves a
/// half-written file.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
