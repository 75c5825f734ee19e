//! The loop's latency, from a frame's arrival to the board command written for it, over a
//! sliding window (for the status record) and over the whole run; and where it goes: each
//! frame carries the instant it passed every stage ([`Stamps`]), so a run can report the
//! time spent in each ([`StageTimes`], `benches/pipeline.rs` prints their medians).

use std::collections::VecDeque;
use std::time::Instant;

/// The stages of a frame's path from its arrival at the scanner thread to the board
/// command written for it, in order. Each is timed from the end of the stage before it
/// that the path went through.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The pose estimate (on the scanner thread, which received the frame).
    Pose,
    /// Waiting for the controller's lock (held by the controller thread while it obeys a
    /// command or handles a silent period).
    WaitController,
    /// RDRP on both axes.
    ReadJoints,
    /// The peg's pose from the contact and the joints, the world's state, the sequencer.
    Decide,
    /// LTRJ on both axes and the STT that starts them.
    Command,
}

impl Stage {
    pub const ALL: [Stage; 5] = [
        Stage::Pose,
        Stage::WaitController,
        Stage::ReadJoints,
        Stage::Decide,
        Stage::Command,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Stage::Pose => "pose",
            Stage::WaitController => "wait for the controller",
            Stage::ReadJoints => "read joints (RDRP x2)",
            Stage::Decide => "estimate and decide",
            Stage::Command => "command (LTRJ x2, STT)",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// When one frame arrived and when it finished each stage it went through.
#[derive(Debug, Clone, Copy)]
pub struct Stamps {
    pub arrived: Instant,
    ends: [Option<Instant>; Stage::ALL.len()],
    /// The sequencer made a plan in this cycle (its first, or a replan): the decision
    /// then includes the planner's time.
    pub planned: bool,
}

impl Stamps {
    pub fn new(arrived: Instant) -> Self {
        Self {
            arrived,
            ends: [None; Stage::ALL.len()],
            planned: false,
        }
    }

    /// `stage` ends now.
    pub fn end(&mut self, stage: Stage) {
        self.ends[stage.index()] = Some(Instant::now());
    }

    /// The time spent in each stage passed.
    pub fn stage_times(&self) -> StageTimes {
        let mut seconds = [None; Stage::ALL.len()];
        let mut from = self.arrived;
        for (k, end) in self.ends.iter().enumerate() {
            if let Some(end) = *end {
                seconds[k] = Some(end.saturating_duration_since(from).as_secs_f64());
                from = end;
            }
        }
        StageTimes {
            seconds,
            planned: self.planned,
        }
    }
}

/// The seconds one cycle spent in each [`Stage`] (indexed as [`Stage::ALL`]; `None` for a
/// stage the path does not have). They add up to the cycle's latency when it commanded the
/// board.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageTimes {
    pub seconds: [Option<f64>; Stage::ALL.len()],
    /// The cycle made a plan ([`Stamps::planned`]).
    pub planned: bool,
}

impl StageTimes {
    pub fn of(&self, stage: Stage) -> Option<f64> {
        self.seconds[stage.index()]
    }

    /// The sum over the stages passed.
    pub fn total(&self) -> f64 {
        self.seconds.iter().flatten().sum()
    }
}

/// Latencies (s) of the last `window_s` seconds.
#[derive(Debug, Clone)]
pub struct LatencyWindow {
    window_s: f64,
    samples: VecDeque<(f64, f64)>,
}

impl LatencyWindow {
    pub fn new(window_s: f64) -> Self {
        Self {
            window_s,
            samples: VecDeque::new(),
        }
    }

    /// A latency measured at `t` (s).
    pub fn note(&mut self, t: f64, latency_s: f64) {
        self.samples.push_back((t, latency_s));
        while self
            .samples
            .front()
            .is_some_and(|(t0, _)| t - t0 > self.window_s)
        {
            self.samples.pop_front();
        }
    }

    /// Median and 99th percentile of the window; `None` when it is empty.
    pub fn median_p99(&self) -> Option<(f64, f64)> {
        median_p99(self.samples.iter().map(|(_, l)| *l).collect())
    }
}

/// Median and 99th percentile (nearest rank) of `values`; `None` when empty. NaNs sort
/// last, so they never hide a large latency.
pub fn median_p99(mut values: Vec<f64>) -> Option<(f64, f64)> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let rank = |p: f64| {
        let k = (p * values.len() as f64).ceil() as usize;
        values[k.clamp(1, values.len()) - 1]
    };
    Some((rank(0.5), rank(0.99)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles_of_one_to_a_hundred() {
        let values: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(median_p99(values), Some((50.0, 99.0)));
        assert_eq!(median_p99(vec![3.0]), Some((3.0, 3.0)));
        assert_eq!(median_p99(Vec::new()), None);
    }

    #[test]
    fn the_window_forgets_old_samples() {
        let mut w = LatencyWindow::new(1.0);
        w.note(0.0, 9.0);
        w.note(0.5, 1.0);
        w.note(1.2, 2.0);
        // 0.0 is more than 1 s before 1.2: only 1.0 and 2.0 remain.
        assert_eq!(w.median_p99(), Some((1.0, 2.0)));
    }

    #[test]
    fn stages_are_timed_from_the_last_stage_passed() {
        use std::time::Duration;
        let t0 = Instant::now();
        let mut stamps = Stamps::new(t0);
        let ms = |n| Some(t0 + Duration::from_millis(n));
        stamps.ends[Stage::Pose.index()] = ms(2);
        stamps.ends[Stage::ReadJoints.index()] = ms(5);
        stamps.ends[Stage::Command.index()] = ms(9);
        let times = stamps.stage_times();
        let near = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-12);
        assert!(near(times.of(Stage::Pose), 0.002));
        assert!(near(times.of(Stage::ReadJoints), 0.003));
        assert!(near(times.of(Stage::Command), 0.004));
        assert_eq!(times.of(Stage::WaitController), None);
        assert_eq!(times.of(Stage::Decide), None);
        assert!((times.total() - 0.009).abs() < 1e-12);
    }
}
