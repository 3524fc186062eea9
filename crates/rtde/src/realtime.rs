//! Real-time (`SCHED_FIFO`) priority for the threads that keep the RTDE cadence: taken when the
//! system permits it, otherwise one warning line and normal priority.
//!
//! A controller period is 2 to 8 ms; on a loaded host a normal-priority thread can wait longer
//! than that for a core. SDU's ur_rtde gives its interfaces' threads a real-time priority for
//! the same reason.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use thread_priority::{
    RealtimeThreadSchedulePolicy, ThreadPriority, ThreadPriorityValue, ThreadSchedulePolicy,
};

/// The priority the backend's reader and the virtual controller's cycle and writer threads ask
/// for unless told otherwise (`SCHED_FIFO` 1..=99; kernel threads sit at 99 and 50).
pub const DEFAULT_RT_PRIORITY: u8 = 80;
/// The priority for a control loop driving the backend (below the reader's, which it waits
/// for): `pintwin run --backend rtde` asks it for its control loop.
pub const DEFAULT_CONTROL_RT_PRIORITY: u8 = 70;

static WARNED: AtomicBool = AtomicBool::new(false);
static REFUSED: AtomicU64 = AtomicU64::new(0);

/// Why the calling thread did not get a real-time priority.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RealtimeError {
    /// The priority is outside 1..=99.
    #[error("real-time priority {priority} is outside 1..=99")]
    OutOfRange {
        /// The priority asked for.
        priority: u8,
    },
    /// The system refused it (no `CAP_SYS_NICE` and `RLIMIT_RTPRIO` too low, or no support).
    #[error("real-time priority {priority} refused: {reason}")]
    Refused {
        /// The priority asked for.
        priority: u8,
        /// The system's answer.
        reason: String,
    },
}

/// Switches the calling thread to `SCHED_FIFO` at `priority` (1..=99).
pub fn set_current_thread_fifo(priority: u8) -> Result<(), RealtimeError> {
    if !(1..=99).contains(&priority) {
        return Err(RealtimeError::OutOfRange { priority });
    }
    let value = ThreadPriorityValue::try_from(priority)
        .map_err(|_| RealtimeError::OutOfRange { priority })?;
    thread_priority::set_thread_priority_and_policy(
        thread_priority::thread_native_id(),
        ThreadPriority::Crossplatform(value),
        ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo),
    )
    .map_err(|e| RealtimeError::Refused {
        priority,
        reason: match e {
            thread_priority::Error::OS(code) => std::io::Error::from_raw_os_error(code).to_string(),
            other => other.to_string(),
        },
    })
}

/// Whether the calling thread runs under `SCHED_FIFO`.
pub fn current_thread_is_fifo() -> bool {
    matches!(
        thread_priority::thread_schedule_policy(),
        Ok(ThreadSchedulePolicy::Realtime(
            RealtimeThreadSchedulePolicy::Fifo
        ))
    )
}

/// How many threads of this process asked for a real-time priority and were refused.
pub fn refusals() -> u64 {
    REFUSED.load(Ordering::Relaxed)
}

/// Asks for `priority` (none: nothing asked) for the calling thread, named `thread` in the
/// warning; returns whether the thread now runs real-time. A refusal prints one line on stderr
/// (the first of the process only) and the thread goes on at normal priority. The thread is
/// not put back: ask only for threads that exist for the cadence, or processes that end with
/// the run.
pub fn request(priority: Option<u8>, thread: &str) -> bool {
    let Some(priority) = priority else {
        return false;
    };
    match set_current_thread_fifo(priority) {
        Ok(()) => true,
        Err(e) => {
            REFUSED.fetch_add(1, Ordering::Relaxed);
            if !WARNED.swap(true, Ordering::Relaxed) {
                eprintln!("warning: {thread} runs at normal priority: {e}");
            }
            false
        }
    }
}
