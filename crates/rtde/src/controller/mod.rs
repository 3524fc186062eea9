//! `VirtualController`: serves RTDE and the script port from any `Arm + ForceTorqueSensor`,
//! so that RTDE clients (the project's backend, or third-party ones) can drive it like a UR.

mod engine;
pub mod faults;
mod model;
pub mod options;
mod session;

use std::io::Read;
use std::net::{SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use pintwin_core::{Arm, ForceTorqueSensor};

use self::engine::{Engine, lock};
use self::faults::{FaultCell, FaultInjector};
use self::options::VcOptions;
use crate::RtdeError;
use crate::program::is_complete_program;

/// Time a script connection may take to deliver a complete program.
const SCRIPT_TIMEOUT: Duration = Duration::from_secs(2);
/// Longest script accepted (bytes).
const MAX_SCRIPT_LEN: usize = 1 << 20;

/// Counters of a virtual controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct VcStats {
    /// RTDE connections accepted.
    pub sessions: u64,
    /// Cycles run (ticks of the wrapped arm).
    pub cycles: u64,
    /// Data packages published.
    pub published: u64,
    /// Input data packages received.
    pub input_packages: u64,
    /// Setpoints passed to the wrapped arm's `command`.
    pub setpoints_applied: u64,
    /// Control programs started.
    pub programs_started: u64,
    /// Scripts received that are not the control program.
    pub unrecognised_programs: u64,
    /// Times the watchdog stopped the program.
    pub watchdog_trips: u64,
    /// Real-time cycles that started late by more than one period.
    pub late_cycles: u64,
}

/// A bound, not yet running, virtual controller.
pub struct VirtualController<A> {
    engine: Engine<A>,
    listener: TcpListener,
    script_listener: TcpListener,
    local_addr: SocketAddr,
    script_addr: SocketAddr,
}

impl<A> std::fmt::Debug for VirtualController<A> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VirtualController")
            .field("local_addr", &self.local_addr)
            .field("script_addr", &self.script_addr)
            .finish_non_exhaustive()
    }
}

fn bind_listener(addr: SocketAddr) -> Result<(TcpListener, SocketAddr), RtdeError> {
    let l = TcpListener::bind(addr).map_err(|e| RtdeError::io(addr, &e))?;
    let a = l.local_addr().map_err(|e| RtdeError::io(addr, &e))?;
    Ok((l, a))
}

impl<A: Arm + ForceTorqueSensor + 'static> VirtualController<A> {
    /// Binds the RTDE port at `addr` (port 0 = any) and the script port on the same IP.
    pub fn bind(addr: impl ToSocketAddrs, arm: A, options: VcOptions) -> Result<Self, RtdeError> {
        let addr = addr
            .to_socket_addrs()
            .map_err(|e| RtdeError::io("bind address", &e))?
            .next()
            .ok_or_else(|| RtdeError::Io {
                peer: "bind address".to_owned(),
                kind: std::io::ErrorKind::NotFound,
                message: "no address".to_owned(),
            })?;
        let (listener, local_addr) = bind_listener(addr)?;
        let (script_listener, script_addr) =
            bind_listener(SocketAddr::new(addr.ip(), options.script_port))?;
        let engine = Engine::new(
            Arc::new(Mutex::new(arm)),
            Arc::new(FaultCell::default()),
            Arc::new(Mutex::new(VcStats::default())),
            Arc::new(Mutex::new(Vec::new())),
            options,
        )?;
        Ok(Self {
            engine,
            listener,
            script_listener,
            local_addr,
            script_addr,
        })
    }

    /// The RTDE address.
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// The script port's address.
    pub fn script_addr(&self) -> SocketAddr {
        self.script_addr
    }

    /// A handle to inject faults (and to kill the controller, which ends [`Self::serve`]).
    pub fn faults(&self) -> FaultInjector {
        FaultInjector {
            cell: Arc::clone(&self.engine.faults),
        }
    }

    fn start_script_thread(&self) -> Result<JoinHandle<()>, RtdeError> {
        let listener = self
            .script_listener
            .try_clone()
            .map_err(|e| RtdeError::io(self.script_addr, &e))?;
        let scripts = Arc::clone(&self.engine.scripts);
        let faults = Arc::clone(&self.engine.faults);
        std::thread::Builder::new()
            .name("vc-script".to_owned())
            .spawn(move || script_loop(&listener, &scripts, &faults))
            .map_err(|e| RtdeError::io("script thread", &e))
    }

    /// Serves in the calling thread until killed through [`Self::faults`].
    pub fn serve(mut self) -> Result<(), RtdeError> {
        let script = self.start_script_thread()?;
        let result = self.engine.run(&self.listener);
        self.engine.faults.killed.store(true, Ordering::Release);
        let _ = script.join();
        result
    }

    /// Serves in background threads.
    pub fn spawn(self) -> Result<VcHandle<A>, RtdeError>
    where
        A: Send,
    {
        let script = self.start_script_thread()?;
        let arm = Arc::clone(&self.engine.arm);
        let stats = Arc::clone(&self.engine.stats);
        let faults = self.faults();
        let (local_addr, script_addr) = (self.local_addr, self.script_addr);
        let Self {
            mut engine,
            listener,
            ..
        } = self;
        let main = std::thread::Builder::new()
            .name("vc-rtde".to_owned())
            .spawn(move || engine.run(&listener))
            .map_err(|e| RtdeError::io("controller thread", &e))?;
        Ok(VcHandle {
            local_addr,
            script_addr,
            arm,
            stats,
            faults,
            threads: Some((main, script)),
        })
    }
}

/// The controller loop's thread and the script thread.
type Threads = (JoinHandle<Result<(), RtdeError>>, JoinHandle<()>);

/// A virtual controller running in background threads; dropping it kills the controller.
pub struct VcHandle<A> {
    local_addr: SocketAddr,
    script_addr: SocketAddr,
    arm: Arc<Mutex<A>>,
    stats: Arc<Mutex<VcStats>>,
    faults: FaultInjector,
    threads: Option<Threads>,
}

impl<A> std::fmt::Debug for VcHandle<A> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VcHandle")
            .field("local_addr", &self.local_addr)
            .field("script_addr", &self.script_addr)
            .finish_non_exhaustive()
    }
}

impl<A> VcHandle<A> {
    /// The RTDE address.
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// The script port's address.
    pub fn script_addr(&self) -> SocketAddr {
        self.script_addr
    }

    /// The fault injector.
    pub fn faults(&self) -> FaultInjector {
        self.faults.clone()
    }

    /// Counters so far.
    pub fn stats(&self) -> VcStats {
        *lock(&self.stats)
    }

    /// Runs `f` on the wrapped arm (between controller cycles).
    pub fn with_arm<R>(&self, f: impl FnOnce(&mut A) -> R) -> R {
        f(&mut lock(&self.arm))
    }

    fn stop_threads(&mut self) -> Result<(), RtdeError> {
        self.faults.kill();
        let Some((main, script)) = self.threads.take() else {
            return Ok(());
        };
        let _ = script.join();
        main.join().unwrap_or_else(|_| {
            Err(RtdeError::SetupFailed {
                reason: "controller thread panicked".to_owned(),
            })
        })
    }

    /// Kills the controller, waits for its threads and gives the wrapped arm back.
    pub fn shutdown(mut self) -> Result<A, RtdeError> {
        self.stop_threads()?;
        let arm = Arc::clone(&self.arm);
        drop(self);
        match Arc::try_unwrap(arm) {
            Ok(m) => Ok(m.into_inner().unwrap_or_else(|p| p.into_inner())),
            Err(_) => Err(RtdeError::SetupFailed {
                reason: "the wrapped arm is still shared".to_owned(),
            }),
        }
    }
}

impl<A> Drop for VcHandle<A> {
    fn drop(&mut self) {
        let _ = self.stop_threads();
    }
}

/// Accepts script connections; each complete program goes to the controller loop.
fn script_loop(listener: &TcpListener, scripts: &Mutex<Vec<String>>, faults: &FaultCell) {
    if listener.set_nonblocking(true).is_err() {
        return;
    }
    while !faults.killed.load(Ordering::Acquire) {
        match listener.accept() {
            Ok((stream, _)) => {
                if let Some(text) = read_script(stream, faults) {
                    lock(scripts).push(text);
                }
            }
            Err(_) => std::thread::sleep(Duration::from_millis(2)),
        }
    }
}

fn read_script(mut stream: TcpStream, faults: &FaultCell) -> Option<String> {
    stream.set_nonblocking(false).ok()?;
    stream
        .set_read_timeout(Some(Duration::from_millis(50)))
        .ok()?;
    let deadline = Instant::now() + SCRIPT_TIMEOUT;
    let mut bytes = Vec::new();
    let mut chunk = [0u8; 4096];
    while Instant::now() < deadline && !faults.killed.load(Ordering::Acquire) {
        match stream.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => {
                bytes.extend_from_slice(&chunk[..n]);
                if bytes.len() > MAX_SCRIPT_LEN {
                    return None;
                }
                if is_complete_program(&String::from_utf8_lossy(&bytes)) {
                    break;
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => break,
        }
    }
    let text = String::from_utf8(bytes).ok()?;
    is_complete_program(&text).then_some(text)
}
