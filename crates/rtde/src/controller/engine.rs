//! The virtual controller's loop: accepts one RTDE client at a time, answers its setup,
//! applies its inputs, runs the control program's register protocol and publishes outputs.

use std::net::{Shutdown, TcpListener};
use std::sync::atomic::Ordering;
use std::sync::mpsc::{RecvTimeoutError, TryRecvError};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use pintwin_core::{Arm, ArmCommand, ForceTorqueSensor};

use super::VcStats;
use super::faults::FaultCell;
use super::model::Model;
use super::options::{Pacing, VcOptions};
use super::session::{Session, setup, spawn_reader};
use crate::client::handshake::{PROTOCOL_VERSION, max_frequency_hz};
use crate::client::state::SAFETY_MODE_PROTECTIVE_STOP;
use crate::link::Link;
use crate::program::{
    IN_DOUBLE_Q, IN_DOUBLE_QD, IN_INT_MODE, IN_INT_SETPOINT_SEQ, IN_INT_WATCHDOG, Mode,
    OUT_INT_CYCLE_ACK, OUT_INT_SETPOINT_ACK,
};
use crate::{
    ControlProgram, ControllerVersion, Direction, MessageLevel, Package, RtdeError, TextMessage,
    variables,
};

/// How long the loop waits before rechecking faults, scripts and shutdown.
const POLL: Duration = Duration::from_millis(5);
const SOURCE: &str = "VirtualController";

pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// What handling one package asks of the loop.
#[derive(PartialEq)]
enum Handled {
    Nothing,
    /// A cycle package (a new watchdog counter) arrived.
    Cycle,
}

pub(crate) struct Engine<A> {
    pub(crate) arm: Arc<Mutex<A>>,
    pub(crate) faults: Arc<FaultCell>,
    pub(crate) stats: Arc<Mutex<VcStats>>,
    pub(crate) scripts: Arc<Mutex<Vec<String>>>,
    pub(crate) options: VcOptions,
    pub(crate) period_s: f64,
    pub(crate) version: ControllerVersion,
    pub(crate) model: Model,
    cycles: u64,
}

impl<A: Arm + ForceTorqueSensor> Engine<A> {
    pub(crate) fn new(
        arm: Arc<Mutex<A>>,
        faults: Arc<FaultCell>,
        stats: Arc<Mutex<VcStats>>,
        scripts: Arc<Mutex<Vec<String>>>,
        options: VcOptions,
    ) -> Result<Self, RtdeError> {
        let (period_s, state, wrench) = {
            let mut a = lock(&arm);
            (
                a.period_s(),
                a.read_state().map_err(RtdeError::Arm)?,
                a.read_wrench().map_err(RtdeError::Arm)?,
            )
        };
        let version = options
            .controller_version
            .unwrap_or_else(|| super::options::default_version(period_s));
        let model = Model::new(state, wrench, &options.world_from_base);
        Ok(Self {
            arm,
            faults,
            stats,
            scripts,
            options,
            period_s,
            version,
            model,
            cycles: 0,
        })
    }

    fn killed(&self) -> bool {
        self.faults.killed.load(Ordering::Acquire)
    }

    /// Accepts and serves clients until killed.
    pub(crate) fn run(&mut self, listener: &TcpListener) -> Result<(), RtdeError> {
        let local = listener
            .local_addr()
            .map(|a| a.to_string())
            .unwrap_or_default();
        listener
            .set_nonblocking(true)
            .map_err(|e| RtdeError::io(&local, &e))?;
        while !self.killed() {
            match listener.accept() {
                Ok((stream, _)) => {
                    let _ = stream.set_nonblocking(false);
                    let _ = stream.set_write_timeout(Some(self.options.write_timeout));
                    lock(&self.stats).sessions += 1;
                    let (incoming, reader) = match spawn_reader(&stream) {
                        Ok(r) => r,
                        Err(_) => continue,
                    };
                    let mut session = Session {
                        link: Link::new(stream, Direction::ToController),
                        incoming,
                        outputs: None,
                        inputs: None,
                        publish_every: 1,
                        streaming: false,
                        next_id: 1,
                    };
                    // A client's error ends its session only; the controller keeps serving.
                    let _ = self.serve_session(&mut session);
                    let _ = session.link.stream.shutdown(Shutdown::Both);
                    let _ = reader.join();
                    // The program's inputs are gone: stop it as its watchdog would.
                    if self.model.program.is_some() {
                        self.halt_program();
                    }
                }
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => std::thread::sleep(POLL),
                Err(e) => return Err(RtdeError::io(&local, &e)),
            }
        }
        Ok(())
    }

    fn serve_session(&mut self, s: &mut Session) -> Result<(), RtdeError> {
        let period = Duration::from_secs_f64(self.period_s);
        let mut next_tick = Instant::now();
        loop {
            if self.killed() {
                return Ok(());
            }
            if self.apply_faults(s)? {
                return Ok(());
            }
            self.pick_up_program(s)?;
            let now = Instant::now();
            let lock_step = self.options.pacing == Pacing::LockStep;
            if !s.streaming {
                self.receive(s, now + POLL)?;
            } else if lock_step && self.model.program.is_some() {
                let kick_deadline = self.watchdog_deadline();
                if kick_deadline.is_some_and(|d| now >= d) {
                    self.trip_watchdog(s)?;
                    continue;
                }
                let until = kick_deadline.map_or(now + POLL, |d| d.min(now + POLL));
                if self.receive(s, until)? == Handled::Cycle {
                    // Faults raised while waiting take effect before the setpoint is applied.
                    if self.apply_faults(s)? {
                        return Ok(());
                    }
                    let step = self.model.program.is_some();
                    self.cycle(s, step)?;
                }
            } else {
                if now < next_tick {
                    self.receive(s, next_tick)?;
                    continue;
                }
                if self.watchdog_deadline().is_some_and(|d| now >= d) {
                    self.trip_watchdog(s)?;
                }
                // Without a running program the lock-step world stands still.
                self.cycle(s, !lock_step)?;
                next_tick += period;
                if next_tick < Instant::now() {
                    lock(&self.stats).late_cycles += 1;
                    next_tick = Instant::now() + period;
                }
            }
        }
    }

    /// Receives and handles packages until `until` or a cycle package.
    fn receive(&mut self, s: &mut Session, until: Instant) -> Result<Handled, RtdeError> {
        let peer = s.link.peer.clone();
        let closed = || RtdeError::ConnectionClosed { peer: peer.clone() };
        loop {
            let now = Instant::now();
            let next = if now >= until {
                match s.incoming.try_recv() {
                    Ok(p) => p,
                    Err(TryRecvError::Empty) => return Ok(Handled::Nothing),
                    Err(TryRecvError::Disconnected) => return Err(closed()),
                }
            } else {
                match s.incoming.recv_timeout(until - now) {
                    Ok(p) => p,
                    Err(RecvTimeoutError::Timeout) => return Ok(Handled::Nothing),
                    Err(RecvTimeoutError::Disconnected) => return Err(closed()),
                }
            };
            if self.handle(s, next?)? == Handled::Cycle {
                return Ok(Handled::Cycle);
            }
        }
    }

    fn message(&self, s: &mut Session, level: MessageLevel, text: &str) -> Result<(), RtdeError> {
        let mut message = text.to_owned();
        message.truncate(255);
        s.link.send(&Package::TextMessage(TextMessage {
            message,
            source: SOURCE.to_owned(),
            level,
        }))
    }

    fn handle(&mut self, s: &mut Session, pkg: Package) -> Result<Handled, RtdeError> {
        let faults = self.faults.lock().clone();
        match pkg {
            Package::RequestProtocolVersion { version } => {
                let accepted = version == PROTOCOL_VERSION && !faults.refuse_protocol_version;
                s.link.send(&Package::ProtocolVersionReply { accepted })?;
            }
            Package::GetControllerVersion => {
                let v = faults.version_override.unwrap_or(self.version);
                s.link.send(&Package::ControllerVersion(v))?;
            }
            Package::SetupOutputs {
                frequency_hz,
                variables: names,
            } => {
                let max_hz = max_frequency_hz(&self.version).unwrap_or(500.0);
                let ok_freq = frequency_hz > 0.0 && frequency_hz <= max_hz;
                let (reply, recipe) = setup(
                    &names,
                    variables::output_type,
                    s,
                    ok_freq && !s.streaming,
                    &faults.unknown_variables,
                );
                if recipe.is_some() {
                    s.outputs = recipe;
                    let controller_hz = 1.0 / self.period_s;
                    s.publish_every = ((controller_hz / frequency_hz).round() as u64).max(1);
                }
                if !ok_freq {
                    self.message(
                        s,
                        MessageLevel::Error,
                        &format!("frequency {frequency_hz} Hz is outside (0, {max_hz}] Hz"),
                    )?;
                }
                s.link.send(&Package::SetupOutputsReply(reply))?;
            }
            Package::SetupInputs { variables: names } => {
                let (reply, recipe) = setup(
                    &names,
                    variables::input_type,
                    s,
                    !s.streaming,
                    &faults.unknown_variables,
                );
                if recipe.is_some() {
                    s.inputs = recipe;
                }
                s.link.send(&Package::SetupInputsReply(reply))?;
            }
            Package::Start => {
                let success = s.outputs.is_some();
                s.streaming = success;
                s.link.send(&Package::StartReply { success })?;
                if success {
                    // The first package goes out at once (the client's start state).
                    self.publish(s)?;
                }
            }
            Package::Pause => {
                s.streaming = false;
                s.link.send(&Package::PauseReply { success: true })?;
            }
            Package::TextMessage(_) => {}
            Package::Data(d) => return self.apply_inputs(s, &d),
            other => {
                return Err(RtdeError::UnexpectedPackage {
                    expected: "a request or input data",
                    received: other.code_char(),
                });
            }
        }
        Ok(Handled::Nothing)
    }

    fn apply_inputs(
        &mut self,
        s: &mut Session,
        d: &crate::DataPackage,
    ) -> Result<Handled, RtdeError> {
        let Some(recipe) = &s.inputs else {
            self.message(s, MessageLevel::Error, "input data without an input recipe")?;
            return Ok(Handled::Nothing);
        };
        let values = match recipe.decode(d) {
            Ok(v) => v,
            Err(e) => {
                self.message(s, MessageLevel::Error, &e.to_string())?;
                return Ok(Handled::Nothing);
            }
        };
        lock(&self.stats).input_packages += 1;
        let mut kicked = false;
        for ((name, _), value) in recipe.fields.iter().zip(&values) {
            kicked |= self.model.set_input(name, value);
        }
        let counter = self.model.in_int[IN_INT_WATCHDOG as usize];
        let stop = Mode::from_i32(self.model.in_int[IN_INT_MODE as usize]) == Mode::Stop;
        let Some(running) = self.model.program.as_mut() else {
            return Ok(Handled::Nothing);
        };
        if kicked {
            running.last_kick = Instant::now();
        }
        if stop && !running.stopped {
            running.stopped = true;
            lock(&self.arm).stop().map_err(RtdeError::Arm)?;
        }
        if kicked && counter != running.last_counter {
            running.last_counter = counter;
            if self.options.pacing == Pacing::LockStep {
                return Ok(Handled::Cycle);
            }
        }
        Ok(Handled::Nothing)
    }

    /// One controller cycle: the program's register protocol, one arm tick (if `step`),
    /// then the data package.
    fn cycle(&mut self, s: &mut Session, step: bool) -> Result<(), RtdeError> {
        if step {
            let t0 = Instant::now();
            let fault = self.step_arm();
            self.model.execution_time_s = t0.elapsed().as_secs_f64();
            self.cycles += 1;
            lock(&self.stats).cycles += 1;
            if let Err(e) = fault {
                self.halt_program();
                self.message(s, MessageLevel::Error, &e.to_string())?;
            }
        }
        let due =
            self.options.pacing == Pacing::LockStep || self.cycles.is_multiple_of(s.publish_every);
        if due { self.publish(s) } else { Ok(()) }
    }

    fn step_arm(&mut self) -> Result<(), RtdeError> {
        let m = &mut self.model;
        let mut arm = lock(&self.arm);
        if let Some(running) = m.program.as_mut() {
            if Mode::from_i32(m.in_int[IN_INT_MODE as usize]) == Mode::Servo {
                let q0 = IN_DOUBLE_Q as usize;
                let qd0 = IN_DOUBLE_QD as usize;
                let mut cmd = ArmCommand::hold(m.target_q);
                cmd.q_rad.copy_from_slice(&m.in_double[q0..q0 + 6]);
                cmd.qd_rad_s.copy_from_slice(&m.in_double[qd0..qd0 + 6]);
                arm.command(&cmd).map_err(RtdeError::Arm)?;
                running.stopped = false;
                m.target_q = cmd.q_rad;
                m.target_qd = cmd.qd_rad_s;
                m.out_int[OUT_INT_SETPOINT_ACK as usize] = m.in_int[IN_INT_SETPOINT_SEQ as usize];
                lock(&self.stats).setpoints_applied += 1;
            }
            m.out_int[OUT_INT_CYCLE_ACK as usize] = m.in_int[IN_INT_WATCHDOG as usize];
        }
        arm.wait_next_cycle().map_err(RtdeError::Arm)?;
        m.state = arm.read_state().map_err(RtdeError::Arm)?;
        m.wrench = arm.read_wrench().map_err(RtdeError::Arm)?;
        Ok(())
    }

    fn publish(&mut self, s: &mut Session) -> Result<(), RtdeError> {
        if !s.streaming || self.faults.lock().stalled {
            return Ok(());
        }
        let Some(recipe) = &s.outputs else {
            return Ok(());
        };
        let values: Vec<_> = recipe
            .fields
            .iter()
            .map(|(name, ty)| self.model.output(name, *ty))
            .collect();
        let pkg = Package::Data(recipe.encode(&values)?);
        s.link.send(&pkg)?;
        lock(&self.stats).published += 1;
        Ok(())
    }

    fn watchdog_deadline(&self) -> Option<Instant> {
        let running = self.model.program.as_ref()?;
        let timeout = self
            .options
            .watchdog_override
            .unwrap_or_else(|| Duration::from_secs_f64(1.0 / running.program.watchdog_min_hz));
        Some(running.last_kick + timeout)
    }

    fn trip_watchdog(&mut self, s: &mut Session) -> Result<(), RtdeError> {
        self.halt_program();
        lock(&self.stats).watchdog_trips += 1;
        self.message(
            s,
            MessageLevel::Warning,
            "watchdog: input_int_register_25 not updated; program stopped",
        )?;
        self.publish(s)
    }

    /// Stops the program and the arm.
    pub(crate) fn halt_program(&mut self) {
        self.model.end_program();
        let _ = lock(&self.arm).stop();
    }

    /// Applies injected faults; returns whether the session must end.
    fn apply_faults(&mut self, s: &mut Session) -> Result<bool, RtdeError> {
        let mut f = self.faults.lock();
        let close = std::mem::take(&mut f.close_socket);
        let stop_program = std::mem::take(&mut f.stop_program);
        let protective = f.protective_stop.take();
        drop(f);
        if close {
            return Ok(true);
        }
        let mut changed = false;
        match protective {
            Some(true) => {
                self.model.safety_mode = SAFETY_MODE_PROTECTIVE_STOP;
                self.halt_program();
                changed = true;
            }
            Some(false) => {
                self.model.safety_mode = crate::client::state::SAFETY_MODE_NORMAL;
                changed = true;
            }
            None => {}
        }
        if stop_program && self.model.program.is_some() {
            self.halt_program();
            changed = true;
        }
        if changed {
            self.publish(s)?;
        }
        Ok(false)
    }

    fn pick_up_program(&mut self, s: &mut Session) -> Result<(), RtdeError> {
        let Some(script) = lock(&self.scripts).drain(..).next_back() else {
            return Ok(());
        };
        // A new program replaces the running one, as on a real controller.
        if self.model.program.is_some() {
            self.halt_program();
        }
        match ControlProgram::recognise(&script) {
            Some(_) if self.model.safety_mode == SAFETY_MODE_PROTECTIVE_STOP => {
                self.message(
                    s,
                    MessageLevel::Error,
                    "cannot start a program during a protective stop",
                )?;
            }
            Some(program) => {
                self.model.start_program(program);
                lock(&self.stats).programs_started += 1;
            }
            None => {
                lock(&self.stats).unrecognised_programs += 1;
                self.message(
                    s,
                    MessageLevel::Warning,
                    "program not recognised: the virtual controller runs only the pintwin control program",
                )?;
            }
        }
        self.publish(s)
    }
}
