//! What happened, in words an operator reads at a glance: why the loop stopped and what
//! to do next, and each operator command as a phrase for its acknowledgement or refusal.
//! Never a raw identifier (`target_reached`) or a Debug dump.

use crate::telemetry::{LoopCommand, StopReason};

/// The next step after most stops: a target of one's own, or the next seeded one.
pub const RETRY: &str = "t: new target, n: next demo target";

/// The stop as a sentence with the next step, e.g. "target reached in 3.2 s — 0.82 mm,
/// 0.85° off; t: new target, n: next demo target". `took_s`: how long the run took, if
/// known.
pub fn stop_sentence(reason: &StopReason, took_s: Option<f64>) -> String {
    stop_sentence_then(reason, took_s, next_step(reason))
}

/// The stop as a sentence: what happened, then `next` (what to do next, or what the
/// dashboard does next — the demonstration's countdown) when it is not empty.
pub fn stop_sentence_then(reason: &StopReason, took_s: Option<f64>, next: &str) -> String {
    let what = what_happened(reason, took_s);
    if next.is_empty() {
        what
    } else {
        format!("{what}; {next}")
    }
}

/// What happened, without the next step.
pub fn what_happened(reason: &StopReason, took_s: Option<f64>) -> String {
    let took = took_s.map_or(String::new(), |s| format!(" in {s:.1} s"));
    match reason {
        StopReason::TargetReached {
            position_error_mm,
            angle_error_deg,
        } => format!(
            "target reached{took} — {position_error_mm:.2} mm, {:.2}° off",
            angle_error_deg.abs()
        ),
        StopReason::TargetMissed {
            position_error_mm,
            angle_error_deg,
        } => format!(
            "stopped{took} where the estimate put the peg at the target, but it is truly \
             {position_error_mm:.2} mm, {:.2}° off (the estimate's error)",
            angle_error_deg.abs()
        ),
        StopReason::LostContact { frames } => format!(
            "stopped{took}: the sensor saw no contact for {frames} frames in a row (is the \
             peg still in the grasp?)"
        ),
        StopReason::LowConfidence { confidence, frames } => format!(
            "stopped{took}: the pose was doubtful (confidence {confidence:.2}, below the \
             floor) for {frames} frames"
        ),
        StopReason::SensorSilent { for_s } => {
            format!("stopped{took}: no frame from the sensor for {for_s:.2} s")
        }
        StopReason::SensorError { message } => {
            format!("stopped{took}: the sensor failed: {message}")
        }
        StopReason::BoardError { message } => {
            format!("stopped{took}: the motion-control board failed: {message}")
        }
        StopReason::WorkspaceLimit { message } => {
            format!("stopped{took} at a workspace limit: {message}")
        }
        StopReason::NoPlan { message } => format!("no plan reaches the target: {message}"),
        StopReason::Timeout { after_s } => {
            format!("stopped: the run's time limit, after {after_s:.1} s")
        }
        StopReason::EmergencyStop => "EMERGENCY STOP: the arm is held".into(),
        StopReason::OperatorQuit => "the operator ended the run".into(),
    }
}

/// What the operator can do next after the stop (empty when nothing is left to do).
pub fn next_step(reason: &StopReason) -> &'static str {
    match reason {
        StopReason::TargetReached { .. }
        | StopReason::TargetMissed { .. }
        | StopReason::LostContact { .. }
        | StopReason::Timeout { .. } => RETRY,
        StopReason::LowConfidence { .. } => {
            "c: check the threshold, then t: new target, n: next demo target"
        }
        StopReason::SensorSilent { .. } => {
            "check its link, then t: new target, n: next demo target"
        }
        StopReason::WorkspaceLimit { .. } => {
            "t: a target nearer the pad's centre, n: next demo target"
        }
        StopReason::NoPlan { .. } => "t: another target, s: another strategy, n: next demo target",
        StopReason::EmergencyStop => "R resets the emergency stop",
        StopReason::SensorError { .. }
        | StopReason::BoardError { .. }
        | StopReason::OperatorQuit => "",
    }
}

/// A short name of the stop for the status badge.
pub fn stop_badge(reason: &StopReason) -> &'static str {
    match reason {
        StopReason::TargetReached { .. } => "TARGET REACHED",
        StopReason::EmergencyStop => "EMERGENCY STOP",
        StopReason::NoPlan { .. } => "NO PLAN",
        _ => "STOPPED",
    }
}

/// A pose `[x mm, y mm, angle rad]` as "30.0, 28.0 mm, 5.0°".
pub fn pose_words(p: [f64; 3]) -> String {
    format!("{:.1}, {:.1} mm, {:.1}°", p[0], p[1], p[2].to_degrees())
}

/// The command as a phrase: "target 30.0, 28.0 mm, 5.0°", "gains kφ −10 …".
pub fn command_words(command: &LoopCommand) -> String {
    match command {
        LoopCommand::Pause => "pause".into(),
        LoopCommand::Resume => "resume".into(),
        LoopCommand::SetTarget(p) => format!(
            "target {}",
            pose_words([p.position.x, p.position.y, p.angle])
        ),
        LoopCommand::SetStrategy(s) => format!("strategy {}", s.name()),
        LoopCommand::SetGains(g) => format!(
            "gains kφ {} kd {} ki {}",
            g.k_phi,
            g.k_d,
            g.k_i.map_or("none".into(), |k| k.to_string())
        ),
        LoopCommand::SetThreshold(level) => format!("threshold {level}"),
        LoopCommand::SetCreepCompensation(Some(law)) => format!(
            "creep compensation on (c {:.2}, τ {:.2} s)",
            law.coefficient, law.time_constant_s
        ),
        LoopCommand::SetCreepCompensation(None) => "creep compensation off".into(),
        LoopCommand::EmergencyStop => "emergency stop".into(),
        LoopCommand::ResetEmergencyStop => "emergency stop reset".into(),
        LoopCommand::Quit => "quit".into(),
    }
}

/// The variant name the loop's refusals start with (`SetTarget(…) refused: why`), which
/// ties a refusal to the command it answers.
pub fn command_kind(command: &LoopCommand) -> &'static str {
    match command {
        LoopCommand::Pause => "Pause",
        LoopCommand::Resume => "Resume",
        LoopCommand::SetTarget(_) => "SetTarget",
        LoopCommand::SetStrategy(_) => "SetStrategy",
        LoopCommand::SetGains(_) => "SetGains",
        LoopCommand::SetThreshold(_) => "SetThreshold",
        LoopCommand::SetCreepCompensation(_) => "SetCreepCompensation",
        LoopCommand::EmergencyStop => "EmergencyStop",
        LoopCommand::ResetEmergencyStop => "ResetEmergencyStop",
        LoopCommand::Quit => "Quit",
    }
}

/// A refusal as the loop words it, split into the command's kind (when it names one)
/// and the reason: `SetGains(Gains { … }) refused: k_phi is NaN` → ("SetGains", "k_phi
/// is NaN"); the scanner's `threshold 300 refused: …` → ("SetThreshold", …).
pub fn split_refusal(text: &str) -> (Option<&'static str>, &str) {
    let Some((what, why)) = text.split_once(" refused: ") else {
        return (None, text);
    };
    const KINDS: [&str; 10] = [
        "SetCreepCompensation",
        "ResetEmergencyStop",
        "EmergencyStop",
        "SetTarget",
        "SetStrategy",
        "SetGains",
        "SetThreshold",
        "Pause",
        "Resume",
        "Quit",
    ];
    let kind = KINDS
        .into_iter()
        .find(|k| what.starts_with(k))
        .or_else(|| what.starts_with("threshold").then_some("SetThreshold"));
    (kind, why)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_reached_sentence_has_the_time_errors_and_next_keys() {
        let reason = StopReason::TargetReached {
            position_error_mm: 0.8213,
            angle_error_deg: -0.854,
        };
        assert_eq!(
            stop_sentence(&reason, Some(3.24)),
            "target reached in 3.2 s — 0.82 mm, 0.85° off; t: new target, n: next demo target"
        );
    }

    #[test]
    fn no_sentence_carries_a_raw_identifier() {
        let reasons = [
            StopReason::LostContact { frames: 3 },
            StopReason::LowConfidence {
                confidence: 0.2,
                frames: 10,
            },
            StopReason::SensorSilent { for_s: 0.3 },
            StopReason::NoPlan {
                message: "out of reach".into(),
            },
            StopReason::EmergencyStop,
        ];
        for r in reasons {
            let s = stop_sentence(&r, None);
            assert!(!s.contains('_') && !s.contains('{'), "{s}");
        }
    }

    #[test]
    fn refusals_split_into_the_command_and_the_reason() {
        assert_eq!(
            split_refusal("SetGains(Gains { k_phi: NaN }) refused: k_phi is not finite"),
            (Some("SetGains"), "k_phi is not finite")
        );
        assert_eq!(
            split_refusal("threshold 0 refused: out of range"),
            (Some("SetThreshold"), "out of range")
        );
        assert_eq!(split_refusal("sensor: gone"), (None, "sensor: gone"));
    }
}
