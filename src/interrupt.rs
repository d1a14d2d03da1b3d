//! Stopping on a signal. SIGTERM (`kill`, Slurm's preemption, Kubernetes), SIGINT (Ctrl-C)
//! and SIGUSR1 (Slurm's `--signal=B:USR1@90` before a time limit) ask a run to stop after
//! the iteration in progress, once its checkpoint is written; the process then exits with
//! [`EXIT_STOPPED`]. A second signal stops it at once, with 128 + the signal's number, as a
//! shell reports a killed process: the checkpoints are written atomically, so what was
//! checkpointed is never lost. The handlers replace an inherited "ignore" (a
//! non-interactive shell starts its background jobs, `nohup ... &` in a script among them,
//! with SIGINT ignored), so SIGINT stops those runs too.

use std::sync::atomic::{AtomicI32, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use signal_hook::consts::{SIGINT, SIGTERM, SIGUSR1};
use signal_hook::iterator::Signals;

/// The signals that stop a run.
pub const SIGNALS: [i32; 3] = [SIGTERM, SIGINT, SIGUSR1];

/// Exit status of `mphrl train` and `mphrl sweep` stopped by a signal after checkpointing:
/// the run is resumable (`--resume`, or the same sweep again). 75 is `EX_TEMPFAIL` of
/// sysexits.h, "try again later".
pub const EXIT_STOPPED: i32 = 75;

/// Signals this soon after the first are the same request: a batch system's signal often
/// reaches a process both directly and forwarded by the sweep or script that started it.
const SAME_REQUEST: Duration = Duration::from_secs(1);

/// What a second request does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnSecond {
    /// Exit at once with 128 + the signal (a training process).
    Exit,
    /// Only count it (a sweep, which forwards it to its runs and waits for them).
    Count,
}

/// The stop requests received since [`Interrupt::install`].
#[derive(Clone, Debug)]
pub struct Interrupt(Arc<State>);

#[derive(Debug)]
struct State {
    requests: AtomicUsize,
    signal: AtomicI32,
}

impl Interrupt {
    /// Handles [`SIGNALS`] from now on (in a thread of its own) for the rest of the process.
    pub fn install(on_second: OnSecond) -> std::io::Result<Self> {
        let mut signals = Signals::new(SIGNALS)?;
        let state = Arc::new(State {
            requests: AtomicUsize::new(0),
            signal: AtomicI32::new(0),
        });
        let seen = Arc::clone(&state);
        std::thread::Builder::new()
            .name("signals".into())
            .spawn(move || {
                let mut first: Option<Instant> = None;
                for signal in signals.forever() {
                    match first {
                        Some(t) if t.elapsed() < SAME_REQUEST => continue,
                        Some(_) => {}
                        None => first = Some(Instant::now()),
                    }
                    seen.signal.store(signal, Ordering::SeqCst);
                    let n = seen.requests.fetch_add(1, Ordering::SeqCst) + 1;
                    let name = signal_name(signal);
                    if n == 1 {
                        tracing::warn!(
                            "{name}: stopping after the iteration in progress and its \
                             checkpoint (a second signal stops at once)"
                        );
                    } else if on_second == OnSecond::Exit {
                        tracing::warn!("{name} again: stopping now");
                        signal_hook::low_level::exit(128 + signal);
                    }
                }
            })?;
        Ok(Self(state))
    }

    /// Stop requests received so far (signals within a second of the first count once).
    pub fn requests(&self) -> usize {
        self.0.requests.load(Ordering::SeqCst)
    }

    /// Whether a stop was requested.
    pub fn requested(&self) -> bool {
        self.requests() > 0
    }

    /// The last signal that made a request.
    pub fn signal(&self) -> Option<i32> {
        Some(self.0.signal.load(Ordering::SeqCst)).filter(|&s| s != 0)
    }
}

/// `SIGTERM`, `SIGINT`, `SIGUSR1`, or the number.
pub fn signal_name(signal: i32) -> String {
    match signal {
        SIGTERM => "SIGTERM".into(),
        SIGINT => "SIGINT".into(),
        SIGUSR1 => "SIGUSR1".into(),
        other => format!("signal {other}"),
    }
}

/// Sends `signal` to the process `pid` (a sweep forwarding a stop to its runs).
pub fn send(pid: u32, signal: i32) -> std::io::Result<()> {
    let pid = libc::pid_t::try_from(pid).map_err(std::io::Error::other)?;
    // SAFETY: kill(2) takes plain integers and touches no memory of this process.
    if unsafe { libc::kill(pid, signal) } == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}
