//! `pintwin train --backend rtde` against `pintwin serve-rtde --lock-step --world-port` (the
//! twin behind the virtual UR controller, loading each rollout's world): the same results as
//! the same training on the twin with one thread, byte for byte; a fault injected mid-rollout
//! (protective stop, killed controller) or a Ctrl-C stops the run with its checkpoint and
//! `--resume` ends with the uninterrupted results; between rollouts the socket moves across
//! only at or above the lift height.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;

use crate::common::{ServeRtde, pintwin, root};

/// A served controller and the flags that reach it.
struct Server {
    _serving: ServeRtde,
    /// `--host ADDR --script-port P --twin-worlds ADDR`.
    args: Vec<String>,
}

/// `serve-rtde SCENARIO --lock-step --world-port 0` on free ports, with `extra` flags.
fn serve(scenario: &str, extra: &[&str]) -> Server {
    let mut flags = vec!["--lock-step", "--world-port", "0"];
    flags.extend_from_slice(extra);
    let serving = ServeRtde::start(scenario, &flags);
    let args = vec![
        "--host".to_owned(),
        serving.addr("rtde"),
        "--script-port".to_owned(),
        serving.script_port(),
        "--twin-worlds".to_owned(),
        serving.addr("world"),
        // Lock-step cycles take as long as the twin's physics.
        "--stall-periods".to_owned(),
        "1000".to_owned(),
    ];
    Server {
        _serving: serving,
        args,
    }
}

/// The short training settings: 2 iterations of 2 candidates, 2 held-out rollouts each.
fn short(extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = [
        "train.iterations=2",
        "train.population=2",
        "train.elite=1",
        "train.eval_rollouts=2",
    ]
    .iter()
    .flat_map(|s| ["--set".to_owned(), (*s).to_owned()])
    .collect();
    v.extend(extra.iter().map(|s| (*s).to_owned()));
    v
}

fn occt_sia() -> PathBuf {
    root().join("scenarios/train/learn-occt-sia.toml")
}

/// Runs `pintwin train FILE --out OUT ARGS`; its output.
fn train(file: &Path, out: &Path, args: &[String]) -> std::process::Output {
    let mut all = vec![
        "train".to_owned(),
        file.to_str().unwrap().to_owned(),
        "--out".to_owned(),
        out.to_str().unwrap().to_owned(),
    ];
    all.extend_from_slice(args);
    let refs: Vec<&str> = all.iter().map(String::as_str).collect();
    pintwin(&refs)
}

fn ok(o: &std::process::Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The short occt_sia training on the twin with one thread (run once for every test).
fn twin_occt_sia() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        ok(&train(&occt_sia(), dir.path(), &short(&["--threads", "1"])));
        dir
    })
    .path()
}

/// The results that must be the same bytes.
fn assert_same_results(a: &Path, b: &Path) {
    for f in [
        "params.toml",
        "learned.toml",
        "cmaes-mean.toml",
        "curve.csv",
    ] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(
            x == y,
            "{f} differs:\n{}\n---\n{}",
            String::from_utf8_lossy(&x),
            String::from_utf8_lossy(&y)
        );
    }
}

/// Every rollout's reward in curve.csv.
fn rewards(dir: &Path) -> Vec<String> {
    let csv = std::fs::read_to_string(dir.join("curve.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == "reward").unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap().to_owned())
        .collect()
}

#[test]
fn occt_sia_on_the_virtual_robot_learns_what_the_twin_learns() {
    let twin = twin_occt_sia();
    let server = serve("nominal.toml", &[]);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("robot");
    let path = dir.path().join("tool-path.csv");
    let mut args = short(&["--backend", "rtde", "--tool-path", path.to_str().unwrap()]);
    args.extend(server.args.iter().cloned());
    ok(&train(&occt_sia(), &out, &args));
    assert_same_results(twin, &out);
    assert_eq!(rewards(&out).len(), 4);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("the virtual UR controller"), "{report}");
    assert!(report.contains("per rollout"), "{report}");
    check_tool_path(&path, 8);
}

/// Between rollouts the socket goes straight up while below the lift height and crosses only
/// at or above it; `rollouts` rollouts each followed by a transfer.
fn check_tool_path(path: &Path, rollouts: usize) {
    let csv = std::fs::read_to_string(path).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (phase, x, y, h, lift) = (
        col("phase"),
        col("x_m"),
        col("y_m"),
        col("height_m"),
        col("lift_height_m"),
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let f = |r: &[&str], i: usize| -> f64 { r[i].parse().unwrap() };
    let mut transfers = 0;
    let mut below_checked = 0;
    let mut i = 0;
    while i < rows.len() {
        let mut j = i;
        while j < rows.len() && rows[j][phase] == rows[i][phase] && rows[j][1..4] == rows[i][1..4] {
            j += 1;
        }
        if rows[i][phase] == "transfer" {
            transfers += 1;
            let first = &rows[i];
            let mut last_h = f(first, h);
            let mut above = false;
            for r in &rows[i..j] {
                let height = f(r, h);
                if height >= f(r, lift) {
                    above = true;
                    continue;
                }
                // Below the lift height: only on the way up, above where the transfer began.
                assert!(
                    !above,
                    "back below the lift height {} m in a transfer: {r:?}",
                    f(r, lift)
                );
                let dxy =
                    ((f(r, x) - f(first, x)).powi(2) + (f(r, y) - f(first, y)).powi(2)).sqrt();
                assert!(
                    dxy < 0.5e-3,
                    "moved {dxy} m across below the lift height: {r:?}"
                );
                assert!(
                    height >= last_h - 1e-6,
                    "moved down below the lift height: {r:?}"
                );
                last_h = height;
                below_checked += 1;
            }
        }
        i = j;
    }
    assert!(
        transfers >= rollouts,
        "{transfers} transfers for {rollouts} rollouts"
    );
    assert!(
        below_checked > 0,
        "no transfer started below the lift height"
    );
}

#[test]
fn finetune_on_the_virtual_robot_learns_what_the_twin_learns() {
    let previous = twin_occt_sia().join("learned.toml");
    let file = root().join("scenarios/train/finetune.toml");
    let set = format!("train.previous_params=[{:?}]", previous.to_str().unwrap());
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("twin"), dir.path().join("robot"));
    ok(&train(
        &file,
        &a,
        &short(&["--set", &set, "--threads", "1"]),
    ));
    let server = serve("bent-pin.toml", &[]);
    let mut args = short(&["--set", &set, "--backend", "rtde"]);
    args.extend(server.args.iter().cloned());
    ok(&train(&file, &b, &args));
    assert_same_results(&a, &b);
}

/// A run stopped by `fault` (with `--inject-fault`), then resumed on a new controller.
fn fault_then_resume(fault: &str, expect: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("robot");
    let server = serve("nominal.toml", &["--inject-fault", fault]);
    let mut args = short(&["--backend", "rtde"]);
    args.extend(server.args.iter().cloned());
    let o = train(&occt_sia(), &out, &args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("rollout aborted") && err.contains(expect),
        "{err}"
    );
    assert!(err.contains("--resume"), "says what to do: {err}");
    assert!(!out.join("params.toml").exists());
    drop(server);
    // The operator's recovery: a controller that serves again.
    let server = serve("nominal.toml", &[]);
    resume_gives_the_twins_results(&out, &server);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("Aborted") && report.contains(expect),
        "{report}"
    );
}

#[test]
fn a_protective_stop_mid_rollout_aborts_it_and_resume_gives_the_uninterrupted_result() {
    // The third rollout's 100th cycle: inside its episode (each takes over 300).
    fault_then_resume("protective-stop@3:100", "protective stop");
}

#[test]
fn a_killed_controller_mid_rollout_aborts_it_and_resume_gives_the_uninterrupted_result() {
    // The fifth rollout (the held-out evaluation's first) at its 50th cycle.
    fault_then_resume("kill@5:50", "connection");
}

/// `--resume` of the OCCT/SIA training in `out` against `server` ends with the files of the
/// same training on the twin.
fn resume_gives_the_twins_results(out: &Path, server: &Server) {
    let mut args = short(&["--backend", "rtde", "--resume"]);
    args.extend(server.args.iter().cloned());
    ok(&train(&occt_sia(), out, &args));
    assert_same_results(twin_occt_sia(), out);
}

/// A `pintwin train` run in the background, its stderr read line by line.
struct Training {
    child: std::process::Child,
    err: BufReader<std::process::ChildStderr>,
    /// Everything read so far.
    seen: String,
}

impl Training {
    /// Starts `pintwin ARGS` from the project's root with stderr piped.
    fn start(args: &[String]) -> Self {
        let mut child = Command::new(env!("CARGO_BIN_EXE_pintwin"))
            .args(args)
            .current_dir(root())
            .stdin(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let err = BufReader::new(child.stderr.take().unwrap());
        Self {
            child,
            err,
            seen: String::new(),
        }
    }

    /// Reads stderr up to the first line containing `marker`.
    fn read_until(&mut self, marker: &str) {
        loop {
            let mut line = String::new();
            let n = self.err.read_line(&mut line).unwrap();
            assert!(n > 0, "ended before {marker:?}: {}", self.seen);
            self.seen.push_str(&line);
            if line.contains(marker) {
                return;
            }
        }
    }

    /// Sends SIGINT, as Ctrl-C does.
    fn interrupt(&self) {
        let status = Command::new("kill")
            .args(["-INT", &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
    }

    /// Waits for the end: the exit code and the rest of stderr.
    fn finish(mut self) -> (Option<i32>, String, String) {
        let mut rest = String::new();
        std::io::Read::read_to_string(&mut self.err, &mut rest).unwrap();
        let code = self.child.wait().unwrap().code();
        (code, self.seen, rest)
    }
}

/// `pintwin train` of the OCCT/SIA phase over RTDE against `server`, writing to `out`, with
/// `extra` arguments.
fn robot_training_args(out: &Path, server: &Server, extra: &[&str]) -> Vec<String> {
    let mut args = vec![
        "train".to_owned(),
        occt_sia().to_str().unwrap().to_owned(),
        "--out".to_owned(),
        out.to_str().unwrap().to_owned(),
    ];
    args.extend(extra.iter().map(|a| (*a).to_owned()));
    args.extend(short(&["--backend", "rtde"]));
    args.extend(server.args.iter().cloned());
    args
}

#[test]
fn ctrl_c_twice_stops_the_arm_at_once_and_resume_gives_the_uninterrupted_result() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("robot");
    let server = serve("nominal.toml", &[]);
    let mut run = Training::start(&robot_training_args(&out, &server, &[]));
    run.read_until("rollout 1/2");
    run.interrupt();
    // The first is announced before the second is sent.
    run.read_until("Ctrl-C: finishing the running rollout");
    run.interrupt();
    let (code, seen, rest) = run.finish();
    assert_eq!(code, Some(1), "{seen}{rest}");
    assert!(
        rest.contains("Ctrl-C again: stopping the arm now")
            && rest.contains("Ctrl-C twice: the arm was stopped at once"),
        "{seen}{rest}"
    );
    // The checkpoint is whole, and the run goes on from it to the uninterrupted result.
    assert!(out.join("checkpoint.json").is_file(), "{seen}{rest}");
    resume_gives_the_twins_results(&out, &server);
}

#[test]
fn ctrl_c_stops_at_a_rollout_boundary_and_resume_gives_the_uninterrupted_result() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("robot");
    let path = dir.path().join("tool-path.csv");
    let server = serve("nominal.toml", &[]);
    let tool_path = ["--tool-path", path.to_str().unwrap()];
    let mut run = Training::start(&robot_training_args(&out, &server, &tool_path));
    // After the first rollout finished, the second is under way (or its world loading).
    run.read_until("rollout 1/2");
    run.interrupt();
    let (code, seen, rest) = run.finish();
    assert_eq!(code, Some(1), "{seen}{rest}");
    assert!(rest.contains("Ctrl-C"), "{rest}");
    assert!(
        rest.contains("stands still at the start pose") && rest.contains("--resume"),
        "{rest}"
    );
    // The checkpoint holds the rollouts finished (at least the first) and the arm was left
    // at the start: the tool path ends with the transfer back to it.
    let cp = std::fs::read_to_string(out.join("checkpoint.json")).unwrap();
    assert!(cp.contains("\"interrupted\""), "{cp}");
    let csv = std::fs::read_to_string(&path).unwrap();
    assert!(
        csv.lines().last().unwrap().starts_with("transfer,"),
        "{csv}"
    );
    resume_gives_the_twins_results(&out, &server);
}

#[test]
fn dry_run_prints_the_first_rollouts_commands_and_trains_nothing() {
    let server = serve("nominal.toml", &[]);
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec!["train".to_owned(), occt_sia().to_str().unwrap().to_owned()];
    args.extend(short(&["--backend", "rtde", "--dry-run"]));
    args.extend(server.args.iter().cloned());
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = Command::new(env!("CARGO_BIN_EXE_pintwin"))
        .args(&refs)
        .current_dir(dir.path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        text.contains("the first rollout (iteration 1, candidate 0"),
        "{text}"
    );
    let servos = text.lines().filter(|l| l.contains(": servo q_rad")).count();
    assert!(servos > 100, "{servos} servo commands: {text}");
    assert!(text.contains("0 setpoints sent"), "{text}");
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "wrote nothing"
    );
}

#[test]
fn the_pim_phase_refuses_the_robot() {
    let dir = tempfile::tempdir().unwrap();
    let file = root().join("scenarios/train/learn-pim.toml");
    let args: Vec<String> = ["--backend", "rtde", "--host", "127.0.0.1"]
        .iter()
        .map(|s| (*s).to_owned())
        .collect();
    let o = train(&file, dir.path(), &args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("pim phase learns on the geometric oracle"),
        "{err}"
    );
}

#[test]
fn a_robot_rollout_is_recorded_as_a_twin_rollout_is() {
    use pintwin_viz::decode::summarize;
    let dir = tempfile::tempdir().unwrap();
    let (twin_rrd, robot_rrd) = (dir.path().join("twin.rrd"), dir.path().join("robot.rrd"));
    let record = |rrd: &Path| {
        vec![
            "--record".to_owned(),
            rrd.to_str().unwrap().to_owned(),
            "--record-rollouts".to_owned(),
            "all".to_owned(),
        ]
    };
    let mut args = short(&["--threads", "1"]);
    args.extend(record(&twin_rrd));
    ok(&train(&occt_sia(), &dir.path().join("twin"), &args));
    let server = serve("nominal.toml", &[]);
    let mut args = short(&["--backend", "rtde"]);
    args.extend(record(&robot_rrd));
    args.extend(server.args.iter().cloned());
    ok(&train(&occt_sia(), &dir.path().join("robot"), &args));
    let (t, r) = (
        summarize(&twin_rrd).unwrap(),
        summarize(&robot_rrd).unwrap(),
    );
    let rollouts = |s: &pintwin_viz::decode::RecordingSummary| -> Vec<String> {
        s.entities
            .keys()
            .filter(|k| k.starts_with("rollouts/") || k.starts_with("evaluation/"))
            .cloned()
            .collect()
    };
    let (tk, rk) = (rollouts(&t), rollouts(&r));
    assert!(rk.len() > 8 * 10, "{rk:?}");
    // The robot's recording has every entity the twin's has, but what only the twin knows:
    // the true pin defects and the feasible region they make.
    let twin_only = |k: &str| k.contains("/pim/truth") || k.contains("/pim/feasible/");
    let missing: Vec<&String> = tk
        .iter()
        .filter(|k| !rk.contains(k) && !twin_only(k))
        .collect();
    assert!(missing.is_empty(), "not recorded on the robot: {missing:?}");
    assert!(rk.iter().all(|k| !twin_only(k)), "the robot knows no truth");
    assert!(tk.iter().any(|k| twin_only(k)));
    for p in [
        "rollouts/iteration_0001/candidate_01/episode_0000",
        "evaluation/learned/episode_0001",
    ] {
        let force = format!("{p}/plots/wrench/force");
        assert_eq!(t.temporal(&force), r.temporal(&force), "{force}");
        assert!(r.temporal(&force) > 100, "{force}");
    }
}

#[test]
fn max_wall_s_stops_at_a_rollout_boundary_and_resume_continues() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("robot");
    let server = serve("nominal.toml", &[]);
    // A budget spent before the first rollout could start.
    let mut args = short(&["--backend", "rtde", "--max-wall-s", "1e-9"]);
    args.extend(server.args.iter().cloned());
    let o = train(&occt_sia(), &out, &args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("wall-clock budget is spent") && err.contains("--resume"),
        "{err}"
    );
    resume_gives_the_twins_results(&out, &server);
}

/// The run of [`fault_then_resume`]'s protective stop on a terminal (util-linux `script` gives
/// it a pseudo-terminal), answering the operator's prompt with `answer`; its exit code.
fn on_a_terminal(out: &Path, answer: &str) -> (Option<i32>, String) {
    use std::io::Write;
    let server = serve("nominal.toml", &["--inject-fault", "protective-stop@3:100"]);
    let mut cmd = format!(
        "{} train {} --out {}",
        env!("CARGO_BIN_EXE_pintwin"),
        occt_sia().display(),
        out.display()
    );
    for a in short(&["--backend", "rtde"]).iter().chain(&server.args) {
        cmd.push(' ');
        cmd.push_str(a);
    }
    let mut child = Command::new("script")
        .args(["-qefc", &cmd, "/dev/null"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("util-linux `script` runs (it gives the run a terminal)");
    let mut stdin = child.stdin.take().unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap());
    let mut seen = String::new();
    loop {
        let mut line = String::new();
        assert!(lines.read_line(&mut line).unwrap() > 0, "no prompt: {seen}");
        seen.push_str(&line);
        if line.contains("press Enter") {
            break;
        }
    }
    stdin.write_all(answer.as_bytes()).unwrap();
    stdin.flush().unwrap();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut lines, &mut rest).unwrap();
    seen.push_str(&rest);
    (child.wait().unwrap().code(), seen)
}

#[test]
fn on_a_terminal_enter_retries_the_aborted_rollout_and_q_stops() {
    let dir = tempfile::tempdir().unwrap();
    let retried = dir.path().join("retried");
    let (code, text) = on_a_terminal(&retried, "\n");
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains("rollout aborted (iteration 2, candidate 0, episode 0)"),
        "{text}"
    );
    assert!(text.contains("protective stop"), "{text}");
    assert_same_results(twin_occt_sia(), &retried);
    let report = std::fs::read_to_string(retried.join("report.md")).unwrap();
    assert!(
        report.contains("retried after the operator recovered"),
        "{report}"
    );
    let stopped = dir.path().join("stopped");
    let (code, text) = on_a_terminal(&stopped, "q\n");
    assert_eq!(code, Some(1), "{text}");
    assert!(text.contains("--resume"), "{text}");
    assert!(!stopped.join("params.toml").exists());
}
