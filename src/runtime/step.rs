//! What every runner of the closed loop shares, the lockstep simulation and the real-time
//! pipeline alike: the operator's commands applied to the sequencer and the supervisor,
//! the plans published once each, the pushes counted, and the summary of a run.

use serde::Serialize;

use crate::geometry::{Pose, wrap_angle};
use crate::plan::sequencer::Reorienter;
use crate::runtime::supervisor::Supervisor;
use crate::tactile::calibration::CreepLaw;
use crate::telemetry::StopReason;
use crate::telemetry::bus::TelemetryBus;
use crate::telemetry::records::{LoopCommand, PlanRecord, Telemetry};

/// A pose for people: mm and degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseMmDeg {
    pub x_mm: f64,
    pub y_mm: f64,
    pub angle_deg: f64,
}

impl From<&Pose> for PoseMmDeg {
    fn from(p: &Pose) -> Self {
        Self {
            x_mm: p.position.x,
            y_mm: p.position.y,
            angle_deg: p.angle.to_degrees(),
        }
    }
}

impl std::fmt::Display for PoseMmDeg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:.2}, {:.2} mm, {:.2}°",
            self.x_mm, self.y_mm, self.angle_deg
        )
    }
}

/// One push of a run: which end, what kind, where the plan put the peg and where it went.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PushReport {
    pub end: crate::world::peg::PegEnd,
    /// `arc` or `axial`.
    pub kind: &'static str,
    pub predicted: PoseMmDeg,
    /// What the loop saw when the push ended.
    pub estimated: PoseMmDeg,
    /// The true pose then (simulations only).
    pub achieved: Option<PoseMmDeg>,
    /// Ended early: the contact left the replan bound.
    pub cut_short: bool,
}

impl PushReport {
    /// The report of `outcome`, with the true pose `truth` when known.
    pub fn of(outcome: &crate::plan::sequencer::PushOutcome, truth: Option<&Pose>) -> Self {
        Self {
            end: outcome.end,
            kind: if outcome.arc { "arc" } else { "axial" },
            predicted: (&outcome.predicted).into(),
            estimated: (&outcome.estimated).into(),
            achieved: truth.map(Into::into),
            cut_short: outcome.cut_short,
        }
    }
}

/// The summary a headless run prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    pub reached: bool,
    pub start: PoseMmDeg,
    pub target: PoseMmDeg,
    /// The seed that drew the target, when no target was given.
    pub target_seed: Option<u64>,
    pub final_error: FinalError,
    pub duration_s: f64,
    pub max_abs_theta_deg: f64,
    pub saturated_fraction: f64,
    /// Pushes that ended (each in `push_log`) and transits between the ends.
    pub pushes: usize,
    pub transits: u64,
    pub push_log: Vec<PushReport>,
    pub stop_reason: StopReason,
}

impl RunSummary {
    /// The summary of a run from `start` that ended for `reason` with the peg at `pose`,
    /// its pushes `push_log`.
    pub fn of_run(
        reason: StopReason,
        (start, pose, target): (&Pose, &Pose, &Pose),
        duration_s: f64,
        pushes: &PushCounts,
        push_log: Vec<PushReport>,
    ) -> Self {
        RunSummary {
            reached: matches!(reason, StopReason::TargetReached { .. }),
            start: start.into(),
            target: target.into(),
            target_seed: None,
            final_error: FinalError {
                x_mm: target.position.x - pose.position.x,
                y_mm: target.position.y - pose.position.y,
                angle_deg: wrap_angle(target.angle - pose.angle).to_degrees(),
            },
            duration_s,
            max_abs_theta_deg: pushes.max_theta.to_degrees(),
            saturated_fraction: if pushes.cycles > 0 {
                pushes.saturated as f64 / pushes.cycles as f64
            } else {
                0.0
            },
            pushes: push_log.len(),
            transits: pushes.transits,
            push_log,
            stop_reason: reason,
        }
    }
}

/// The pushes of a run, for its summary.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PushCounts {
    pub cycles: u64,
    pub saturated: u64,
    /// The largest |θ| commanded (rad).
    pub max_theta: f64,
    /// Transits between the ends.
    pub transits: u64,
}

impl PushCounts {
    pub fn note(&mut self, command: &crate::control::Command) {
        self.cycles += 1;
        self.saturated += u64::from(command.saturated);
        self.max_theta = self.max_theta.max(command.theta.abs());
    }
}

/// Publishes each new plan of the sequencer once.
#[derive(Debug, Clone, Default)]
pub struct PlanPublisher {
    published: Option<crate::plan::Plan>,
}

impl PlanPublisher {
    pub fn publish_if_new(
        &mut self,
        reorienter: &Reorienter,
        t: f64,
        telemetry: &mut TelemetryBus<Telemetry>,
    ) {
        let Some((plan, _)) = reorienter.current_plan() else {
            return;
        };
        if self.published.as_ref() != Some(plan) {
            self.published = Some(plan.clone());
            telemetry.publish(&Telemetry::Plan(PlanRecord::of_plan(t, plan)));
        }
    }
}

/// What an operator's command leaves the loop to do with its backends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CommandEffect {
    Nothing,
    /// Stop the arm (a pause or a stop).
    StopAxes,
    /// Send this comparator threshold to the scanner.
    Threshold(u8),
    /// Compensate the sensor's creep with this law, or stop (`None`).
    CreepCompensation(Option<CreepLaw>),
}

/// Apply `command` to the sequencer, the supervisor and the pause flag: the part of an
/// operator's command that is the same in every loop. Errors (a gain that is not finite,
/// a target that is not finite) change nothing.
pub fn obey_operator(
    command: LoopCommand,
    reorienter: &mut Reorienter,
    supervisor: &mut Supervisor,
    paused: &mut bool,
) -> Result<CommandEffect, String> {
    Ok(match command {
        LoopCommand::Pause => {
            *paused = true;
            CommandEffect::StopAxes
        }
        LoopCommand::Resume => {
            *paused = false;
            CommandEffect::Nothing
        }
        LoopCommand::SetTarget(target) => {
            if !(target.position.iter().all(|v| v.is_finite()) && target.angle.is_finite()) {
                return Err("the target must be finite".into());
            }
            reorienter.set_target(target);
            CommandEffect::Nothing
        }
        LoopCommand::SetStrategy(strategy) => {
            reorienter.set_strategy(strategy);
            CommandEffect::Nothing
        }
        LoopCommand::SetGains(gains) => {
            reorienter.set_gains(gains).map_err(|e| e.to_string())?;
            CommandEffect::Nothing
        }
        LoopCommand::SetThreshold(level) => CommandEffect::Threshold(level),
        LoopCommand::SetCreepCompensation(law) => CommandEffect::CreepCompensation(law),
        LoopCommand::EmergencyStop => {
            supervisor.emergency_stop();
            CommandEffect::StopAxes
        }
        LoopCommand::ResetEmergencyStop => {
            return Err(
                "this loop cannot clear an emergency stop: quit (q) and start again".into(),
            );
        }
        LoopCommand::Quit => {
            supervisor.stop(StopReason::OperatorQuit);
            CommandEffect::StopAxes
        }
    })
}

/// Target minus final pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FinalError {
    pub x_mm: f64,
    pub y_mm: f64,
    pub angle_deg: f64,
}
