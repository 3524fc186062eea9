//! Stopping a training on the robot at a rollout boundary: Ctrl-C (SIGINT) once finishes the
//! running rollout, twice stops the arm at once; `--max-wall-s` stops before a rollout that
//! would start after the budget.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use pintwin_core::{Arm, ArmCommand, ArmError, ArmState, ForceTorqueSensor, Tick, Wrench};

/// Why and when the run stops.
#[derive(Debug)]
pub(crate) struct StopFlags {
    /// Ctrl-C once: no new rollout starts.
    pub(crate) soft: Arc<AtomicBool>,
    /// Ctrl-C twice: the arm stops at its next command.
    pub(crate) hard: Arc<AtomicBool>,
    deadline: Option<(Instant, f64)>,
}

impl StopFlags {
    /// No stop requested; `max_wall_s` from now, no new rollout starts (a budget beyond what
    /// the clock can represent is no budget).
    pub(crate) fn new(max_wall_s: Option<f64>) -> Self {
        let deadline = max_wall_s.and_then(|s| {
            let budget = Duration::try_from_secs_f64(s).ok()?;
            Some((Instant::now().checked_add(budget)?, s))
        });
        Self {
            soft: Arc::new(AtomicBool::new(false)),
            hard: Arc::new(AtomicBool::new(false)),
            deadline,
        }
    }

    /// Why no new rollout may start, if one may not.
    pub(crate) fn reason(&self) -> Option<String> {
        if self.soft.load(Ordering::Relaxed) {
            return Some("Ctrl-C: stopped at a rollout boundary".to_owned());
        }
        match self.deadline {
            Some((at, s)) if Instant::now() >= at => {
                Some(format!("--max-wall-s {s}: the wall-clock budget is spent"))
            }
            _ => None,
        }
    }

    /// Routes SIGINT to the flags: the first sets `soft` (and says so), the second `hard`.
    #[cfg(unix)]
    pub(crate) fn catch_ctrl_c(&self) -> anyhow::Result<()> {
        use anyhow::Context;
        let mut signals = signal_hook::iterator::Signals::new([signal_hook::consts::SIGINT])
            .context("installing the Ctrl-C handler")?;
        let (soft, hard) = (Arc::clone(&self.soft), Arc::clone(&self.hard));
        std::thread::Builder::new()
            .name("ctrl-c".to_owned())
            .spawn(move || {
                for _ in signals.forever() {
                    if soft.swap(true, Ordering::Relaxed) {
                        hard.store(true, Ordering::Relaxed);
                        eprintln!("\npintwin train: Ctrl-C again: stopping the arm now");
                    } else {
                        eprintln!(
                            "\npintwin train: Ctrl-C: finishing the running rollout, then \
                             writing the checkpoint and stopping (Ctrl-C again stops the arm \
                             at once)"
                        );
                    }
                }
            })
            .context("starting the Ctrl-C thread")?;
        Ok(())
    }

    /// Without Unix signals, Ctrl-C ends the process as by default.
    #[cfg(not(unix))]
    pub(crate) fn catch_ctrl_c(&self) -> anyhow::Result<()> {
        Ok(())
    }
}

/// An arm that stops at once, and refuses every later command, when `hard` is set.
pub(crate) struct Interruptible<A> {
    inner: A,
    hard: Arc<AtomicBool>,
}

impl<A> Interruptible<A> {
    /// `inner` watched by `hard`.
    pub(crate) fn new(inner: A, hard: Arc<AtomicBool>) -> Self {
        Self { inner, hard }
    }
}

impl<A: Arm> Arm for Interruptible<A> {
    fn read_state(&mut self) -> Result<ArmState, ArmError> {
        self.inner.read_state()
    }
    fn command(&mut self, cmd: &ArmCommand) -> Result<(), ArmError> {
        if self.hard.load(Ordering::Relaxed) {
            let _ = self.inner.stop();
            return Err(ArmError::Stopped {
                reason: "Ctrl-C twice: the arm was stopped at once".to_owned(),
            });
        }
        self.inner.command(cmd)
    }
    fn wait_next_cycle(&mut self) -> Result<Tick, ArmError> {
        self.inner.wait_next_cycle()
    }
    fn stop(&mut self) -> Result<(), ArmError> {
        self.inner.stop()
    }
    fn period_s(&self) -> f64 {
        self.inner.period_s()
    }
}

impl<A: ForceTorqueSensor> ForceTorqueSensor for Interruptible<A> {
    fn read_wrench(&mut self) -> Result<Wrench, ArmError> {
        self.inner.read_wrench()
    }
}

/// An arm that ends after `cycles` controller cycles (a dry run's length).
pub(crate) struct CycleBudget<A> {
    inner: A,
    left: u64,
    cycles: u64,
}

impl<A> CycleBudget<A> {
    /// `inner` for `cycles` cycles.
    pub(crate) fn new(inner: A, cycles: u64) -> Self {
        Self {
            inner,
            left: cycles,
            cycles,
        }
    }

    /// The wrapped arm.
    pub(crate) fn inner(&self) -> &A {
        &self.inner
    }
}

impl<A: Arm> Arm for CycleBudget<A> {
    fn read_state(&mut self) -> Result<ArmState, ArmError> {
        self.inner.read_state()
    }
    fn command(&mut self, cmd: &ArmCommand) -> Result<(), ArmError> {
        self.inner.command(cmd)
    }
    fn wait_next_cycle(&mut self) -> Result<Tick, ArmError> {
        if self.left == 0 {
            return Err(ArmError::Stopped {
                reason: format!("the dry run's {} controller cycles are over", self.cycles),
            });
        }
        self.left -= 1;
        self.inner.wait_next_cycle()
    }
    fn stop(&mut self) -> Result<(), ArmError> {
        self.inner.stop()
    }
    fn period_s(&self) -> f64 {
        self.inner.period_s()
    }
}

impl<A: ForceTorqueSensor> ForceTorqueSensor for CycleBudget<A> {
    fn read_wrench(&mut self) -> Result<Wrench, ArmError> {
        self.inner.read_wrench()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spent_budget_stops_and_one_beyond_the_clock_never_does() {
        let spent = StopFlags::new(Some(1e-9));
        std::thread::sleep(Duration::from_millis(1));
        assert!(spent.reason().is_some_and(|r| r.contains("--max-wall-s")));
        // 1e300 s is finite and positive (it passes the flag's check) but no `Instant` holds it.
        assert_eq!(StopFlags::new(Some(1e300)).reason(), None);
        assert_eq!(StopFlags::new(None).reason(), None);
    }
}
