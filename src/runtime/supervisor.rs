//! The safety supervisor: watches every cycle and stops the arm, with a stated reason,
//! when something is wrong or the job is done. The first reason latches.

use serde::Serialize;

use crate::telemetry::StopReason;

/// Thresholds of the supervisor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(default)]
pub struct SupervisorConfig {
    /// Position tolerance for "target reached" (mm).
    pub position_tolerance_mm: f64,
    /// Orientation tolerance for "target reached" (degrees).
    pub angle_tolerance_deg: f64,
    /// Pose confidence below which a frame counts as doubtful.
    pub min_confidence: f64,
    /// Doubtful frames in a row before stopping.
    pub low_confidence_frames: u32,
    /// Frames without contact in a row before stopping.
    pub lost_contact_frames: u32,
    /// Longest gap between frames (s).
    pub sensor_timeout_s: f64,
    /// Longest run (s).
    pub time_limit_s: f64,
}

impl Default for SupervisorConfig {
    fn default() -> Self {
        Self {
            position_tolerance_mm: 1.0,
            angle_tolerance_deg: 1.0,
            min_confidence: 0.3,
            low_confidence_frames: 10,
            lost_contact_frames: 3,
            sensor_timeout_s: 0.25,
            time_limit_s: 300.0,
        }
    }
}

impl SupervisorConfig {
    /// Check every threshold: the field that is out of range, its value and the range.
    /// A time limit of `inf` or NaN would let a run that never converges go on forever,
    /// and one ≤ 0 would stop every run before its first cycle.
    pub fn check(&self) -> Result<(), (&'static str, f64, &'static str)> {
        let positive = [
            ("position_tolerance_mm", self.position_tolerance_mm),
            ("angle_tolerance_deg", self.angle_tolerance_deg),
            ("sensor_timeout_s", self.sensor_timeout_s),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err((name, value, "must be a finite number > 0"));
            }
        }
        if !(self.time_limit_s.is_finite()
            && self.time_limit_s > 0.0
            && self.time_limit_s <= MAX_TIME_LIMIT_S)
        {
            return Err(("time_limit_s", self.time_limit_s, "must be in (0, 86400] s"));
        }
        if !(0.0..=1.0).contains(&self.min_confidence) {
            return Err(("min_confidence", self.min_confidence, "must be in [0, 1]"));
        }
        for (name, value) in [
            ("low_confidence_frames", self.low_confidence_frames),
            ("lost_contact_frames", self.lost_contact_frames),
        ] {
            if value == 0 {
                return Err((name, 0.0, "must be at least 1"));
            }
        }
        Ok(())
    }
}

/// The longest time limit accepted (s): a day.
pub const MAX_TIME_LIMIT_S: f64 = 86_400.0;

/// What the supervisor sees in one cycle.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Observations {
    pub now: f64,
    /// Time of the last frame received.
    pub last_frame_at: Option<f64>,
    /// A frame arrived this cycle and showed contact (`Some(true)`), none (`Some(false)`).
    pub contact_seen: Option<bool>,
    /// The pose confidence of this cycle's frame, if a pose was found.
    pub confidence: Option<f64>,
    /// Distance and angle (degrees) from the target, when known.
    pub target_error: Option<(f64, f64)>,
    pub sensor_error: Option<String>,
    pub board_error: Option<String>,
    pub workspace_violation: Option<String>,
    pub emergency_stop: bool,
    /// The sequencer says the peg is at the target (from its estimate): with the true
    /// `target_error` outside the tolerances the run stops as missed.
    pub finished: bool,
}

/// The supervisor's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Supervisor {
    config: SupervisorConfig,
    no_contact: u32,
    doubtful: u32,
    stopped: Option<StopReason>,
    /// When the current run began (s), for the time limit.
    started_at: f64,
}

impl Supervisor {
    pub fn new(config: SupervisorConfig) -> Self {
        Self {
            config,
            no_contact: 0,
            doubtful: 0,
            stopped: None,
            started_at: 0.0,
        }
    }

    /// Clear the latched stop for a new run beginning at `now` (s).
    pub fn rearm(&mut self, now: f64) {
        *self = Self::new(self.config);
        self.started_at = now;
    }

    /// The reason the loop stopped, if it has.
    pub fn stopped(&self) -> Option<&StopReason> {
        self.stopped.as_ref()
    }

    /// Stop for `reason` unless already stopped.
    pub fn stop(&mut self, reason: StopReason) -> &StopReason {
        self.stopped.get_or_insert(reason)
    }

    /// The operator's emergency stop: it replaces any stop already latched (a target
    /// reached, no plan...), so that only its reset lets the arm move again — except the
    /// operator's quit, which ends the run anyway. Whether the latched reason changed.
    pub fn emergency_stop(&mut self) -> bool {
        match self.stopped {
            Some(StopReason::EmergencyStop | StopReason::OperatorQuit) => false,
            _ => {
                self.stopped = Some(StopReason::EmergencyStop);
                true
            }
        }
    }

    /// Check one cycle; returns the (latched) reason to stop, if any. Faults come first,
    /// then the target.
    pub fn check(&mut self, seen: &Observations) -> Option<&StopReason> {
        if self.stopped.is_some() {
            return self.stopped.as_ref();
        }
        let c = self.config;
        match seen.contact_seen {
            Some(true) => self.no_contact = 0,
            Some(false) => self.no_contact += 1,
            None => {}
        }
        match seen.confidence {
            Some(conf) if conf < c.min_confidence => self.doubtful += 1,
            Some(_) => self.doubtful = 0,
            None => {}
        }
        let reason = if seen.emergency_stop {
            Some(StopReason::EmergencyStop)
        } else if let Some(message) = &seen.board_error {
            Some(StopReason::BoardError {
                message: message.clone(),
            })
        } else if let Some(message) = &seen.sensor_error {
            Some(StopReason::SensorError {
                message: message.clone(),
            })
        } else if let Some(message) = &seen.workspace_violation {
            Some(StopReason::WorkspaceLimit {
                message: message.clone(),
            })
        } else if self.no_contact >= c.lost_contact_frames {
            Some(StopReason::LostContact {
                frames: self.no_contact,
            })
        } else if self.doubtful >= c.low_confidence_frames {
            Some(StopReason::LowConfidence {
                confidence: seen.confidence.unwrap_or(0.0),
                frames: self.doubtful,
            })
        } else if seen
            .last_frame_at
            .is_none_or(|t| seen.now - t > c.sensor_timeout_s)
            && seen.now > c.sensor_timeout_s
        {
            Some(StopReason::SensorSilent {
                for_s: seen.now - seen.last_frame_at.unwrap_or(0.0),
            })
        } else if seen.now - self.started_at > c.time_limit_s {
            Some(StopReason::Timeout { after_s: seen.now })
        } else if let Some((dp, da)) = seen.target_error
            && dp <= c.position_tolerance_mm
            && da.abs() <= c.angle_tolerance_deg
        {
            Some(StopReason::TargetReached {
                position_error_mm: dp,
                angle_error_deg: da,
            })
        } else if seen.finished {
            let (dp, da) = seen.target_error.unwrap_or((f64::NAN, f64::NAN));
            Some(StopReason::TargetMissed {
                position_error_mm: dp,
                angle_error_deg: da,
            })
        } else {
            None
        };
        if let Some(reason) = reason {
            self.stopped = Some(reason);
        }
        self.stopped.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn healthy(now: f64) -> Observations {
        Observations {
            now,
            last_frame_at: Some(now),
            contact_seen: Some(true),
            confidence: Some(0.9),
            target_error: Some((5.0, 3.0)),
            ..Observations::default()
        }
    }

    #[test]
    fn each_fault_stops_with_its_reason_and_latches() {
        let mut s = Supervisor::new(SupervisorConfig::default());
        assert_eq!(s.check(&healthy(1.0)), None);
        let mut seen = healthy(1.01);
        seen.contact_seen = Some(false);
        for _ in 0..2 {
            assert_eq!(s.check(&seen), None);
        }
        assert_eq!(s.check(&seen), Some(&StopReason::LostContact { frames: 3 }));
        // Latched: a healthy cycle does not clear it.
        assert!(matches!(
            s.check(&healthy(2.0)),
            Some(StopReason::LostContact { .. })
        ));

        let mut s = Supervisor::new(SupervisorConfig::default());
        let mut silent = healthy(5.0);
        silent.last_frame_at = Some(4.5);
        assert!(
            matches!(s.check(&silent), Some(StopReason::SensorSilent { for_s }) if (*for_s - 0.5).abs() < 1e-12)
        );

        let mut s = Supervisor::new(SupervisorConfig::default());
        let mut board = healthy(1.0);
        board.board_error = Some("reboot".into());
        board.target_error = Some((0.0, 0.0));
        assert!(matches!(
            s.check(&board),
            Some(StopReason::BoardError { .. })
        ));
    }

    #[test]
    fn the_target_is_reached_within_both_tolerances() {
        let mut s = Supervisor::new(SupervisorConfig::default());
        let mut near = healthy(3.0);
        near.target_error = Some((0.5, 1.5));
        assert_eq!(s.check(&near), None);
        near.target_error = Some((0.5, -0.5));
        assert!(matches!(
            s.check(&near),
            Some(StopReason::TargetReached { .. })
        ));
        assert_eq!(
            s.stopped().map(|r| r.to_string()).unwrap(),
            "target reached (0.500 mm, -0.500° from it)"
        );
    }
}
