//! The signals that end a dashboard: SIGTERM (a `kill`), SIGHUP (the terminal went away)
//! and SIGINT (a `kill -INT`; Ctrl-C in raw mode arrives as a key). Each ends the event
//! loop like `q`, so the terminal is restored on the way out, and the process then exits
//! with 128 + the signal's number, as a shell expects of a process a signal ended.

use crossbeam_channel::{Receiver, unbounded};
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::iterator::{Handle, Signals};

/// The signals the dashboard ends on.
pub const ENDING_SIGNALS: [i32; 3] = [SIGTERM, SIGHUP, SIGINT];

/// The signal's name, for the message on the way out.
pub fn signal_name(signal: i32) -> &'static str {
    match signal {
        SIGTERM => "SIGTERM",
        SIGHUP => "SIGHUP",
        SIGINT => "SIGINT",
        _ => "a signal",
    }
}

/// The signals caught while the dashboard runs; dropping it restores their default
/// actions' handling by the thread's end.
pub struct CaughtSignals {
    pub received: Receiver<i32>,
    handle: Handle,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl CaughtSignals {
    /// Catch [`ENDING_SIGNALS`] from now on.
    pub fn catch() -> std::io::Result<Self> {
        let mut signals = Signals::new(ENDING_SIGNALS)?;
        let handle = signals.handle();
        let (tx, received) = unbounded();
        let thread = std::thread::Builder::new()
            .name("dashboard-signals".into())
            .spawn(move || {
                for signal in signals.forever() {
                    if tx.send(signal).is_err() {
                        return;
                    }
                }
            })?;
        Ok(Self {
            received,
            handle,
            thread: Some(thread),
        })
    }
}

impl Drop for CaughtSignals {
    fn drop(&mut self) {
        self.handle.close();
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}
