//! A simulated run on its own thread, paced to the wall clock (or as fast as it goes),
//! obeying the operator's [`LoopCommand`]s: what the dashboard and `reorient run` drive.
//!
//! The simulation itself stays in lockstep on its virtual clock ([`PegSim`]), so a paced
//! run computes exactly what an unpaced one does; pacing only sleeps between control
//! periods until the wall clock catches up. Observers subscribe to the simulation's
//! telemetry before it is spawned; they never slow it down (a lagging subscriber loses
//! its oldest records).

use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TryRecvError, unbounded};

use crate::runtime::lockstep::PegSim;

use crate::runtime::step::RunSummary;
use crate::telemetry::StopReason;
use crate::telemetry::records::LoopCommand;

/// How a run relates to the wall clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pace {
    /// Simulated time runs `speed` times as fast as the wall clock (1 = real time).
    RealTime { speed: f64 },
    /// No sleeping: as fast as the machine computes it.
    AsFastAsPossible,
}

/// What the thread does when the supervisor stops the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AfterStop {
    /// End the thread and return the summary (headless runs).
    End,
    /// Wait for the operator: a new target starts a new reorientation from where the peg
    /// is; `Quit` (or dropping the handle) ends the thread. An emergency stop stays
    /// stopped (a new target is taken but not pursued) until `ResetEmergencyStop`, which
    /// resumes toward the target in force.
    AwaitCommands,
}

/// The running simulation's handle.
pub struct LiveHandle {
    commands: Sender<LoopCommand>,
    errors: Receiver<String>,
    join: JoinHandle<RunSummary>,
}

impl LiveHandle {
    /// Hand a command to the loop; false when the loop has ended.
    pub fn send(&self, command: LoopCommand) -> bool {
        self.commands.send(command).is_ok()
    }

    /// A sender of commands to the loop, for another thread (the live server's clients).
    pub fn command_sender(&self) -> Sender<LoopCommand> {
        self.commands.clone()
    }

    /// Commands the loop refused, with the reason (a gain that is not finite, a target
    /// off the pad...), oldest first.
    pub fn refusals(&self) -> Vec<String> {
        self.errors.try_iter().collect()
    }

    /// Whether the loop's thread has ended.
    pub fn is_finished(&self) -> bool {
        self.join.is_finished()
    }

    /// Wait for the loop to end — after its stop with [`AfterStop::End`], after `Quit`
    /// with [`AfterStop::AwaitCommands`] — and return its summary. (Dropping the handle
    /// without waiting ends the loop as `Quit` does.)
    pub fn wait(self) -> Result<RunSummary, String> {
        let result = self
            .join
            .join()
            .map_err(|_| "the simulation thread panicked".to_owned());
        drop(self.commands);
        result
    }
}

/// Run `sim` on a new thread.
pub fn spawn(sim: PegSim, pace: Pace, after_stop: AfterStop) -> Result<LiveHandle, String> {
    if let Pace::RealTime { speed } = pace
        && !(speed.is_finite() && speed > 0.0)
    {
        return Err(format!(
            "the speed must be positive and finite, got {speed}"
        ));
    }
    let (commands, inbox) = unbounded();
    let (refused, errors) = unbounded();
    let join = std::thread::Builder::new()
        .name("reorient-sim".into())
        .spawn(move || run_loop(sim, pace, after_stop, &inbox, &refused))
        .map_err(|e| format!("cannot start the simulation thread: {e}"))?;
    Ok(LiveHandle {
        commands,
        errors,
        join,
    })
}

/// How long a stopped loop that is not paced waits for a command between monitoring
/// periods.
const IDLE_POLL: Duration = Duration::from_millis(50);

fn run_loop(
    mut sim: PegSim,
    pace: Pace,
    after_stop: AfterStop,
    inbox: &Receiver<LoopCommand>,
    refused: &Sender<String>,
) -> RunSummary {
    let mut started = (Instant::now(), sim.now());
    loop {
        if let Some(reason) = sim.stopped() {
            if after_stop == AfterStop::End || reason == StopReason::OperatorQuit {
                return sim.summary();
            }
            let final_stop = reason == StopReason::EmergencyStop;
            // Stopped: the sensors and the telemetry go on, one monitoring period at the
            // run's pace, until a command starts again (or ends the thread).
            let wait = match pace {
                Pace::RealTime { speed } => {
                    let (wall0, sim0) = started;
                    let due = (sim.now() + sim.control_dt() - sim0) / speed;
                    Duration::from_secs_f64(due.max(0.0)).saturating_sub(wall0.elapsed())
                }
                Pace::AsFastAsPossible => IDLE_POLL,
            };
            match inbox.recv_timeout(wait) {
                Ok(LoopCommand::Quit) | Err(RecvTimeoutError::Disconnected) => {
                    return sim.summary();
                }
                Ok(command @ LoopCommand::SetTarget(_)) if !final_stop => {
                    sim.rearm();
                    obey(&mut sim, command, refused);
                }
                Ok(command) => obey(&mut sim, command, refused),
                Err(RecvTimeoutError::Timeout) => sim.monitor(),
            }
            if sim.stopped().is_none() {
                // A new run (a target, a reset emergency stop): paced from now.
                started = (Instant::now(), sim.now());
            }
            continue;
        }
        // Every command waiting is applied before the next period.
        loop {
            match inbox.try_recv() {
                Ok(command) => obey(&mut sim, command, refused),
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    let _ = sim.command(LoopCommand::Quit);
                    return sim.summary();
                }
            }
        }
        if sim.cycle().is_none()
            && let Pace::RealTime { speed } = pace
        {
            let (wall0, sim0) = started;
            let due = Duration::from_secs_f64(((sim.now() - sim0) / speed).max(0.0));
            if let Some(wait) = due.checked_sub(wall0.elapsed()) {
                std::thread::sleep(wait);
            }
        }
    }
}

fn obey(sim: &mut PegSim, command: LoopCommand, refused: &Sender<String>) {
    let what = format!("{command:?}");
    if let Err(why) = sim.command(command) {
        let _ = refused.send(format!("{what} refused: {why}"));
    }
}
