//! `UrRtdeArm`: the `Arm` and `ForceTorqueSensor` of a UR controller over RTDE.

use std::net::SocketAddr;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use pintwin_core::{
    Arm, ArmCommand, ArmError, ArmState, ForceTorqueSensor, Tick, Wrench, pose_to_xyz_rotvec,
};

use super::handshake::{self, Setup};
use super::options::{RtdeOptions, RunMode};
use super::state::ControllerState;
use super::stream::{Reader, Shared, Writer, lock_writer};
use super::watch::StallWatch;
use crate::link::Received;
use crate::{ControlProgram, ControllerVersion, Package, RtdeError, TextMessage};

/// What a dry run would have sent.
#[derive(Debug, Clone, PartialEq)]
pub enum DryRunEntry {
    /// A setpoint, with the tick it was given in.
    Command {
        /// Ticks since connect.
        tick: u64,
        /// The setpoint.
        command: ArmCommand,
    },
    /// A stop.
    Stop {
        /// Ticks since connect.
        tick: u64,
    },
}

/// Counters of one connection.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StreamStats {
    /// Controller cycles seen since the program started (data packages received).
    pub cycles: u64,
    /// Data packages that were superseded before the control loop read them.
    pub skipped: u64,
    /// Setpoints sent.
    pub setpoints_sent: u64,
    /// Cycles the control loop came back for more than one period late.
    pub loop_late: u64,
    /// The largest lateness of the control loop (microseconds beyond one period).
    pub max_loop_late_us: u64,
    /// Deadlines at which a package had arrived that the reader had not handed over yet (the
    /// backend's own scheduling delay, not the controller's silence), waited out.
    pub reader_late: u64,
    /// The latest the stall watch judged a deadline after it passed (microseconds): its own
    /// scheduling delay, which lengthens the silence it reports.
    pub max_watch_late_us: u64,
    /// The host's freezes were watched: the controller runs on this host and the pinned
    /// real-time tickers could start (see `freeze`).
    pub freeze_watched: bool,
    /// Silences whose stall verdict was put off because a CPU of this host froze during them.
    pub freeze_credits: u64,
    /// The longest such put-off (microseconds).
    pub max_freeze_credit_us: u64,
    /// The reader thread got the real-time priority it asked for.
    pub reader_realtime: bool,
}

/// How long `reconnect` waits before asking again for inputs still held by the closed connection.
const IN_USE_RETRY: Duration = Duration::from_millis(5);

static NEXT_TOKEN: AtomicU32 = AtomicU32::new(1);

/// A token for a new control program instance: never 0 (0 means no program), unique per
/// process and connection.
fn next_token() -> i32 {
    let n = NEXT_TOKEN.fetch_add(1, Ordering::Relaxed);
    let mixed =
        (std::process::id().wrapping_mul(2_654_435_761) ^ n.wrapping_mul(40_503)) & 0x7fff_ffff;
    i32::try_from(mixed.max(1)).unwrap_or(1)
}

/// `stall_timeout_periods` controller periods at `frequency_hz`.
fn stall_timeout(options: &RtdeOptions, frequency_hz: f64) -> Duration {
    Duration::from_secs_f64(options.stall_timeout_periods.max(0.0) / frequency_hz)
}

/// A UR arm driven over RTDE by the project's control program.
///
/// Each driver cycle sends exactly one input package (the setpoint given to `command` since
/// the last cycle, or hold), then waits for the next data package. Every fault stops the arm
/// and is latched: motion is refused until [`UrRtdeArm::reconnect`].
#[derive(Debug)]
pub struct UrRtdeArm {
    host: String,
    options: RtdeOptions,
    version: ControllerVersion,
    frequency_hz: f64,
    token: i32,
    shared: Arc<Shared>,
    writer: Option<Arc<Mutex<Writer>>>,
    reader: Option<JoinHandle<()>>,
    watch: Option<JoinHandle<()>>,
    current: ControllerState,
    last_seq: u64,
    stats: StreamStats,
    pending: Option<ArmCommand>,
    stopped: bool,
    fault: Option<RtdeError>,
    dry_run_log: Vec<DryRunEntry>,
    /// When the control loop last got its cycle.
    last_cycle_end: Option<Instant>,
}

fn wait_state(
    setup: &mut Setup,
    deadline: Instant,
    accept: &dyn Fn(&ControllerState) -> Result<bool, RtdeError>,
) -> Result<Option<ControllerState>, RtdeError> {
    loop {
        match setup.link.recv_until(deadline)? {
            Received::Package(Package::Data(d)) => {
                let state = ControllerState::from_values(&setup.outputs.decode(&d)?)?;
                if accept(&state)? {
                    return Ok(Some(state));
                }
            }
            Received::Package(Package::TextMessage(m)) => setup.messages.push(m),
            Received::Package(p) => {
                return Err(RtdeError::UnexpectedPackage {
                    expected: "data package",
                    received: p.code_char(),
                });
            }
            Received::Idle => return Ok(None),
        }
    }
}

impl UrRtdeArm {
    /// Connects to the controller at `host` (`"ADDR:PORT"`, or `"ADDR"` for port 30004),
    /// negotiates the recipes, sends the control program (live mode) and waits until it runs.
    pub fn connect(host: &str, options: RtdeOptions) -> Result<Self, RtdeError> {
        let addr = handshake::resolve(host)?;
        let mut setup = handshake::handshake(addr, &options)?;
        let token = next_token();
        handshake::start(&mut setup, options.reply_timeout)?;
        let live = options.mode == RunMode::Live;
        let first_deadline = Instant::now() + options.reply_timeout;
        let first =
            wait_state(&mut setup, first_deadline, &|_| Ok(true))?.ok_or(RtdeError::Timeout {
                what: "first data package",
                timeout_s: options.reply_timeout.as_secs_f64(),
            })?;
        let peer = setup.link.peer.clone();
        let clone = |s: &std::net::TcpStream| s.try_clone().map_err(|e| RtdeError::io(&peer, &e));

        let (writer, start_state) = match (&setup.inputs, live) {
            (Some(inputs), true) => {
                // Clean registers (hold at the current position) before the program reads them.
                let mut w = Writer::new(
                    clone(&setup.link.stream)?,
                    peer.clone(),
                    inputs.clone(),
                    first.actual_q_rad,
                );
                w.send_cycle(None, false)?;
                // The program reads them in its first cycle: wait until the controller holds
                // them (and a lock-step controller takes the counter for its first value).
                let counter = w.counter();
                let held_deadline = Instant::now() + options.reply_timeout;
                let held = wait_state(&mut setup, held_deadline, &|s| {
                    Ok(s.watchdog_counter == counter)
                })?;
                if held.is_none() {
                    return Err(RtdeError::Timeout {
                        what: "clean input registers",
                        timeout_s: options.reply_timeout.as_secs_f64(),
                    });
                }
                let program = ControlProgram {
                    token,
                    watchdog_min_hz: options.watchdog_min_frequency_hz,
                    period_s: 1.0 / setup.frequency_hz,
                    lookahead_time_s: options.servo.lookahead_time_s,
                    gain: options.servo.gain,
                    stop_deceleration_rad_s2: options.servo.stop_deceleration_rad_s2,
                    tcp: {
                        let (t, r) = pose_to_xyz_rotvec(&options.flange_from_tool);
                        [t[0], t[1], t[2], r[0], r[1], r[2]]
                    },
                };
                let script_addr = SocketAddr::new(addr.ip(), options.script_port);
                handshake::send_program(script_addr, &program.render(), options.connect_timeout)?;
                let deadline = Instant::now() + options.program_start_timeout;
                let running = wait_state(&mut setup, deadline, &|s| {
                    if let Some(f) = s.safety_fault() {
                        return Err(f);
                    }
                    Ok(s.program_fault(token).is_none())
                })?;
                let Some(running) = running else {
                    return Err(RtdeError::Timeout {
                        what: "control program start",
                        timeout_s: options.program_start_timeout.as_secs_f64(),
                    });
                };
                (Some(Arc::new(Mutex::new(w))), running)
            }
            _ => (None, first),
        };

        let probe = clone(&setup.link.stream)?;
        let on_this_host = match (probe.peer_addr(), probe.local_addr()) {
            (Ok(peer), Ok(local)) => super::freeze::same_host(peer.ip(), local.ip()),
            _ => false,
        };
        let shared = Arc::new(Shared::new(start_state.clone()));
        shared.lock().messages = std::mem::take(&mut setup.messages);
        let reader = Reader {
            stream: setup.link.stream,
            frames: setup.link.frames,
            peer,
            recipe: setup.outputs,
            shared: Arc::clone(&shared),
            writer: writer.clone(),
            token: live.then_some(token),
            faulting: None,
            rt_priority: options.rt_priority,
            warned: None,
        };
        let watch = StallWatch {
            shared: Arc::clone(&shared),
            writer: writer.clone(),
            probe,
            timeout: stall_timeout(&options, setup.frequency_hz),
            rt_priority: options.rt_priority,
            freezes: (options.credit_host_freezes && on_this_host && options.rt_priority.is_some())
                .then(super::freeze::FreezeWatch::start)
                .flatten(),
        };
        let handle = std::thread::Builder::new()
            .name("rtde-reader".to_owned())
            .spawn(move || reader.run())
            .map_err(|e| RtdeError::io("reader thread", &e))?;
        let watch = std::thread::Builder::new()
            .name("rtde-stall-watch".to_owned())
            .spawn(move || watch.run())
            .map_err(|e| RtdeError::io("stall watch thread", &e))?;
        Ok(Self {
            host: host.to_owned(),
            options,
            version: setup.version,
            frequency_hz: setup.frequency_hz,
            token,
            shared,
            writer,
            reader: Some(handle),
            watch: Some(watch),
            current: start_state,
            last_seq: 0,
            stats: StreamStats::default(),
            pending: None,
            stopped: false,
            fault: None,
            dry_run_log: Vec::new(),
            last_cycle_end: None,
        })
    }

    /// Closes this connection and connects again: new handshake, new control program.
    /// The only way out of a latched fault; never done implicitly.
    ///
    /// The controller releases the closed connection's inputs once it notices the close; until
    /// then they are `IN_USE` to the new one, so that answer is retried for `reply_timeout`.
    pub fn reconnect(&mut self) -> Result<(), RtdeError> {
        self.close();
        let deadline = Instant::now() + self.options.reply_timeout;
        let fresh = loop {
            match Self::connect(&self.host, self.options.clone()) {
                Err(RtdeError::InputInUse { .. }) if Instant::now() < deadline => {
                    std::thread::sleep(IN_USE_RETRY);
                }
                other => break other?,
            }
        };
        *self = fresh;
        Ok(())
    }

    /// The controller's software version.
    pub fn controller_version(&self) -> ControllerVersion {
        self.version
    }

    /// The negotiated output frequency (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.frequency_hz
    }

    /// The newest controller state the control loop has taken.
    pub fn controller_state(&self) -> &ControllerState {
        &self.current
    }

    /// The token of the control program this connection sent.
    pub fn program_token(&self) -> i32 {
        self.token
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<&RtdeError> {
        self.fault.as_ref()
    }

    /// Stream counters.
    pub fn stats(&self) -> StreamStats {
        let setpoints_sent = self
            .writer
            .as_ref()
            .map_or(0, |w| lock_writer(w).setpoints_sent);
        let s = self.shared.lock();
        StreamStats {
            setpoints_sent,
            reader_late: s.reader_late,
            max_watch_late_us: u64::try_from(s.max_watch_late.as_micros()).unwrap_or(u64::MAX),
            freeze_watched: s.freeze_watched,
            freeze_credits: s.freeze_credits,
            max_freeze_credit_us: u64::try_from(s.max_freeze_credit.as_micros())
                .unwrap_or(u64::MAX),
            reader_realtime: s.realtime,
            ..self.stats
        }
    }

    /// Text messages the controller sent.
    pub fn messages(&self) -> Vec<TextMessage> {
        self.shared.lock().messages.clone()
    }

    /// What a dry run would have sent, in order.
    pub fn dry_run_log(&self) -> &[DryRunEntry] {
        &self.dry_run_log
    }

    fn stall_timeout(&self) -> Duration {
        stall_timeout(&self.options, self.frequency_hz)
    }

    /// Counts a control loop that came back more than one period late ("control loop late by
    /// X", not a stall of the controller), and faults past `max_loop_late_s`.
    fn check_loop_lateness(&mut self) -> Result<(), RtdeError> {
        let Some(end) = self.last_cycle_end else {
            return Ok(());
        };
        let period = Duration::from_secs_f64(1.0 / self.frequency_hz);
        let late = end.elapsed().saturating_sub(period);
        if late <= period {
            return Ok(());
        }
        self.stats.loop_late += 1;
        let late_us = u64::try_from(late.as_micros()).unwrap_or(u64::MAX);
        self.stats.max_loop_late_us = self.stats.max_loop_late_us.max(late_us);
        if late.as_secs_f64() > self.options.max_loop_late_s {
            return Err(self.trip(RtdeError::LoopLate {
                late_s: late.as_secs_f64(),
                limit_s: self.options.max_loop_late_s,
            }));
        }
        Ok(())
    }

    /// Latches `fault`, stops the arm, and returns the error to report now.
    fn trip(&mut self, fault: RtdeError) -> RtdeError {
        if let Some(w) = &self.writer {
            lock_writer(w).fault_stop();
        }
        let latched = self.shared.latch(fault);
        self.pending = None;
        self.fault = Some(latched.clone());
        latched
    }

    /// Fails once a fault is latched, here or by the reader thread (which stopped the arm).
    fn refuse(&mut self) -> Result<(), RtdeError> {
        if self.fault.is_none()
            && let Some(f) = self.shared.lock().fault.clone()
        {
            self.pending = None;
            self.fault = Some(f);
        }
        match &self.fault {
            Some(f) => Err(RtdeError::Faulted {
                cause: Box::new(f.clone()),
            }),
            None => Ok(()),
        }
    }

    /// The next controller cycle, after sending this cycle's inputs.
    fn next_cycle(&mut self) -> Result<Tick, RtdeError> {
        self.refuse()?;
        self.check_loop_lateness()?;
        if let Some(w) = self.writer.clone() {
            let mut writer = lock_writer(&w);
            // Checked under the writer's lock: the reader latches a fault before it takes this
            // lock, so a setpoint is either sent before the fault is latched or not at all.
            let latched = self.shared.lock().fault.clone();
            let sent = match latched {
                Some(f) => Err(f),
                None => writer.send_cycle(self.pending.take().as_ref(), self.stopped),
            };
            drop(writer);
            if let Err(e) = sent {
                let latched = self.shared.lock().fault.clone();
                return Err(self.trip(latched.unwrap_or(e)));
            }
        }
        let timeout = self.stall_timeout();
        let sent_at = Instant::now();
        // Give up waiting even if the stall watch never ran (a host this starved cannot drive
        // an arm).
        let backstop = sent_at + (timeout * 10).max(Duration::from_millis(100));
        let shared = Arc::clone(&self.shared);
        let mut s = shared.lock();
        // The stall watch judges the silence from now on (see `StallWatch`).
        s.waiting_since = Some(sent_at);
        shared.changed.notify_all();
        loop {
            let fresh = s.seq > self.last_seq;
            if fresh && let Some(latest) = &s.latest {
                self.current = latest.clone();
                let n = s.seq - self.last_seq;
                self.stats.cycles += n;
                self.stats.skipped += n - 1;
                self.last_seq = s.seq;
            }
            if let Some(f) = s.fault.clone() {
                s.waiting_since = None;
                drop(s);
                return Err(self.trip(f));
            }
            if fresh {
                break;
            }
            let now = Instant::now();
            if now >= backstop {
                let silence_s = now.duration_since(s.last_rx).as_secs_f64();
                s.waiting_since = None;
                drop(s);
                return Err(self.trip(RtdeError::Stalled {
                    silence_s,
                    timeout_s: timeout.as_secs_f64(),
                }));
            }
            s = shared
                .changed
                .wait_timeout(s, backstop - now)
                .map(|(g, _)| g)
                .unwrap_or_else(|p| p.into_inner().0);
        }
        s.waiting_since = None;
        drop(s);
        self.last_cycle_end = Some(Instant::now());
        Ok(Tick {
            index: self.stats.cycles,
            time_s: self.current.timestamp_s,
        })
    }

    /// Stops the arm and closes the connection (the program's watchdog ends it).
    fn close(&mut self) {
        self.shared.shutdown.store(true, Ordering::Release);
        if let Some(w) = &self.writer {
            let mut w = lock_writer(w);
            if !w.is_faulted() {
                let _ = w.send_stop();
            }
            w.close();
        }
        self.shared.changed.notify_all();
        for h in [self.reader.take(), self.watch.take()]
            .into_iter()
            .flatten()
        {
            let _ = h.join();
        }
        self.writer = None;
        if self.fault.is_none() {
            self.fault = Some(RtdeError::ConnectionClosed {
                peer: format!("{} (closed by this backend)", self.host),
            });
        }
    }
}

impl Drop for UrRtdeArm {
    fn drop(&mut self) {
        self.close();
    }
}

impl Arm for UrRtdeArm {
    fn read_state(&mut self) -> Result<ArmState, ArmError> {
        self.refuse()?;
        Ok(self.current.arm_state(&self.options.world_from_base))
    }

    fn command(&mut self, cmd: &ArmCommand) -> Result<(), ArmError> {
        self.refuse()?;
        if !cmd.is_finite() {
            return Err(ArmError::NonFinite);
        }
        self.stopped = false;
        if self.options.mode == RunMode::DryRun {
            self.dry_run_log.push(DryRunEntry::Command {
                tick: self.stats.cycles,
                command: *cmd,
            });
        } else {
            self.pending = Some(*cmd);
        }
        Ok(())
    }

    fn wait_next_cycle(&mut self) -> Result<Tick, ArmError> {
        Ok(self.next_cycle()?)
    }

    fn stop(&mut self) -> Result<(), ArmError> {
        self.pending = None;
        self.stopped = true;
        if self.options.mode == RunMode::DryRun {
            self.dry_run_log.push(DryRunEntry::Stop {
                tick: self.stats.cycles,
            });
            return Ok(());
        }
        let Some(w) = self.writer.clone() else {
            return self.refuse().map_err(ArmError::from);
        };
        let mut w = lock_writer(&w);
        if w.is_faulted() {
            // Already stopped at the fault; report a stop that could not be delivered.
            return if w.fault_stop() {
                Ok(())
            } else {
                drop(w);
                self.refuse().map_err(ArmError::from)
            };
        }
        match w.send_stop() {
            Ok(()) => Ok(()),
            Err(e) => {
                drop(w);
                Err(self.trip(e).into())
            }
        }
    }

    fn period_s(&self) -> f64 {
        1.0 / self.frequency_hz
    }
}

impl ForceTorqueSensor for UrRtdeArm {
    fn read_wrench(&mut self) -> Result<Wrench, ArmError> {
        self.refuse()?;
        Ok(self.current.tool_wrench())
    }
}
