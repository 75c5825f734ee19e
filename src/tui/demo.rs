//! The continuous demonstration (issue 17): with no `--target`, each stop that ends a
//! reorientation (the target reached or missed, no plan for it, a time limit...) starts
//! a visible countdown, and when it runs out the dashboard sends the next seeded target,
//! so that someone watching sees reorientation after reorientation. `n` takes the next
//! one at once; with `--target` or `--once` no countdown starts and the dashboard waits
//! for the user (who can still press `n`).
//!
//! The targets are drawn with no filter by [`seeded_target_in`] about the scenario's
//! start, with issue 16's range: the k-th demonstration target after the first run is
//! the one `--seed` + k gives. Whether the planner reaches it is the loop's business; a
//! target it has no plan for is a "no plan" stop, said in words, and the countdown to the
//! next one starts as after any other.
//!
//! The countdown runs on the dashboard's wall clock; it holds while a target is being
//! typed or moved (the user is taking over), and an emergency stop cancels it.

use super::app::{App, Effect};
use super::notice::Tone;
use super::words::{next_step, stop_sentence_then, what_happened};
use crate::geometry::Pose;
use crate::plan::targets::{TargetError, TargetSpec, seeded_target_in};
use crate::runtime::scenario::{Scenario, Sensing, seeded_target};
use crate::scan::sim::SimConfig;
use crate::telemetry::{LoopCommand, StopReason};
use reorient_sensor::protocol::FrameMode;

/// The countdown between a stop and the next demonstration target (s of wall time).
pub const COUNTDOWN_S: f64 = 3.0;

/// The scenario `reorient dashboard --seed SEED` opens (with no `--target`): the peg at the
/// pad's centre, the simulated array seeded with `seed` (creep and noise on) sending raw
/// levels, the first target `seed`'s. The demonstration's next target is `seed + 1`'s.
pub fn dashboard_scenario(seed: u64) -> Result<Scenario, TargetError> {
    let mut config = Scenario {
        sensing: Sensing::Tactile(SimConfig::seeded(seed)),
        frame_mode: FrameMode::Raw,
        ..Scenario::default()
    };
    config.target = seeded_target(seed, &config)?;
    Ok(config)
}

/// A countdown in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Countdown {
    /// The stop it follows (the loop's time of the stop record).
    pub stop_t: f64,
    /// When it runs out (the dashboard's wall clock, s).
    pub ends_s: f64,
}

/// How the reorientations of this session ended, each counted once: an emergency stop is
/// not an end (its reset resumes the run), and the stop a run gives again after that reset
/// is the same run's.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tally {
    pub reached: u32,
    /// Stopped where the estimate put the peg at the target, the truth outside it.
    pub missed: u32,
    pub no_plan: u32,
    /// Every other end (lost contact, a time limit, a device...).
    pub other: u32,
    /// Demonstration targets sent.
    pub sent: u32,
}

impl Tally {
    /// Runs that ended, whatever the way.
    pub fn ended(&self) -> u32 {
        self.reached + self.missed + self.no_plan + self.other
    }

    fn count(&mut self, reason: &StopReason) {
        match reason {
            StopReason::TargetReached { .. } => self.reached += 1,
            StopReason::TargetMissed { .. } => self.missed += 1,
            StopReason::NoPlan { .. } => self.no_plan += 1,
            _ => self.other += 1,
        }
    }
}

/// The demonstration's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Demo {
    /// Whether a countdown follows each stop that ends a reorientation.
    pub continuous: bool,
    /// The seed of the next demonstration target.
    pub next_seed: u64,
    /// Where the targets are drawn about: the scenario's start.
    pub about: Pose,
    pub spec: TargetSpec,
    pub countdown_s: f64,
    pub counting: Option<Countdown>,
    pub tally: Tally,
    /// Each run's end in words, e.g. "target reached in 3.2 s — 0.82 mm, 0.85° off".
    pub log: Vec<String>,
    /// The stop records seen ([`crate::tui::picture::LoopPicture::stops`]): each counts
    /// down once.
    counted_stops: u64,
    /// Targets the dashboard has sent (`t`, Enter, `n`, the countdown): with the plan's
    /// target, what tells one run from the next.
    pub targets_sent: u32,
    /// The run whose end the tally holds last: (the plan's target, `targets_sent`).
    counted_run: Option<(Option<[f64; 3]>, u32)>,
    /// The wall clock at the last tick (s), to hold the countdown while the user types.
    last_clock_s: f64,
}

impl Demo {
    /// A demonstration whose next target is `next_seed`'s about `about`; `continuous`:
    /// whether it goes on by itself.
    pub fn new(next_seed: u64, about: Pose, continuous: bool) -> Self {
        Self {
            continuous,
            next_seed,
            about,
            spec: TargetSpec::default(),
            countdown_s: COUNTDOWN_S,
            counting: None,
            tally: Tally::default(),
            log: Vec::new(),
            counted_stops: 0,
            targets_sent: 0,
            counted_run: None,
            last_clock_s: 0.0,
        }
    }

    /// The seconds left of the countdown at `clock_s`.
    pub fn remaining_s(&self, clock_s: f64) -> Option<f64> {
        self.counting.map(|c| (c.ends_s - clock_s).max(0.0))
    }
}

impl Default for Demo {
    /// Waiting for the user, the first target `n` takes is seed 1's about the pad's centre.
    fn default() -> Self {
        let half = 0.5 * crate::geometry::pad::pad_side();
        Self::new(1, Pose::new(half, half, 0.0), false)
    }
}

/// Whether the demonstration goes on after this stop: after a reorientation that ended
/// (not after a device's failure, the emergency stop or the operator's quit).
pub fn goes_on_after(reason: &StopReason) -> bool {
    matches!(
        reason,
        StopReason::TargetReached { .. }
            | StopReason::TargetMissed { .. }
            | StopReason::NoPlan { .. }
            | StopReason::Timeout { .. }
            | StopReason::LostContact { .. }
            | StopReason::LowConfidence { .. }
            | StopReason::WorkspaceLimit { .. }
    )
}

impl App {
    /// The demonstration's part of the tick at `clock_s` (the dashboard's wall clock, s):
    /// count a new stop and start its countdown; when a countdown runs out, send the next
    /// target. Whether anything shown changed, and the effects to carry out.
    pub fn demo_tick(&mut self, clock_s: f64) -> (bool, Vec<Effect>) {
        let dt = (clock_s - self.demo.last_clock_s).max(0.0);
        self.demo.last_clock_s = clock_s;
        let Some(stop) = self.picture.stopped.clone() else {
            // Running: a countdown left over from an earlier stop is over.
            let changed = self.demo.counting.take().is_some();
            return (changed, Vec::new());
        };
        let mut changed = false;
        if self.demo.counted_stops != self.picture.stops {
            self.demo.counted_stops = self.picture.stops;
            let run = (
                self.picture.plan.as_ref().map(|p| p.target),
                self.demo.targets_sent,
            );
            if stop.reason != StopReason::EmergencyStop && self.demo.counted_run != Some(run) {
                self.demo.counted_run = Some(run);
                self.demo.tally.count(&stop.reason);
                let took = self
                    .picture
                    .run_started
                    .map(|began| stop.t - began)
                    .filter(|d| *d >= 0.0);
                self.demo.log.push(what_happened(&stop.reason, took));
            }
            self.demo.counting =
                (self.demo.continuous && goes_on_after(&stop.reason)).then_some(Countdown {
                    stop_t: stop.t,
                    ends_s: clock_s + self.demo.countdown_s,
                });
            changed = true;
        }
        if !goes_on_after(&stop.reason) {
            // An emergency stop over a countdown cancels it.
            changed |= self.demo.counting.take().is_some();
            return (changed, Vec::new());
        }
        let Some(countdown) = &mut self.demo.counting else {
            return (changed, Vec::new());
        };
        if self.editor.is_some() || self.moving_target.is_some() {
            // The user is setting a target: hold.
            countdown.ends_s += dt;
            return (changed, Vec::new());
        }
        if clock_s < countdown.ends_s {
            // The seconds shown count down.
            return (true, Vec::new());
        }
        self.demo.counting = None;
        (true, self.next_demo_target())
    }

    /// `n`, or a countdown that ran out: send the next seeded target.
    pub fn next_demo_target(&mut self) -> Vec<Effect> {
        if self.picture.emergency_stop().is_some() {
            self.say(
                Tone::Refused,
                "no demonstration target while the emergency stop is in force: R resets it",
            );
            return Vec::new();
        }
        let seed = self.demo.next_seed;
        match seeded_target_in(seed, &self.demo.about, &self.demo.spec) {
            Ok(target) => {
                self.demo.next_seed = seed.wrapping_add(1);
                self.demo.tally.sent += 1;
                self.demo.counting = None;
                self.moving_target = None;
                self.ask(LoopCommand::SetTarget(target))
            }
            Err(why) => {
                self.say(Tone::Refused, format!("no demonstration target: {why}"));
                Vec::new()
            }
        }
    }

    /// The stop shown, in words, with what comes next: the demonstration's countdown when
    /// one runs, else what the user can do.
    pub fn stop_words(&self) -> Option<String> {
        let shown = self.shown();
        let stop = shown.stopped.as_ref()?;
        let took = shown
            .run_started
            .map(|began| stop.t - began)
            .filter(|d| *d >= 0.0);
        let counting = self
            .demo
            .counting
            .filter(|c| c.stop_t == stop.t)
            .map(|c| (c.ends_s - self.notices.clock_s).max(0.0));
        let next = match counting {
            Some(left) if self.editor.is_some() || self.moving_target.is_some() => format!(
                "the next demo target waits ({left:.1} s left) while you set yours; n takes it now"
            ),
            Some(left) => format!("next demo target in {left:.1} s — n: now, t: your own target"),
            None => next_step(&stop.reason).to_owned(),
        };
        Some(stop_sentence_then(&stop.reason, took, &next))
    }

    /// The demonstration's tally for the status line, e.g. "demo: 4 of 5 reached".
    pub fn demo_words(&self) -> Option<String> {
        let t = &self.demo.tally;
        if !self.demo.continuous && t.sent == 0 {
            return None;
        }
        let mut words = format!("demo: {} of {} reached", t.reached, t.ended());
        if t.no_plan > 0 {
            words.push_str(&format!(", {} without a plan", t.no_plan));
        }
        if t.missed > 0 {
            words.push_str(&format!(", {} missed", t.missed));
        }
        Some(words)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::telemetry::Telemetry;
    use crate::telemetry::records::StoppedRecord;

    fn reached() -> StopReason {
        StopReason::TargetReached {
            position_error_mm: 0.5,
            angle_error_deg: 0.4,
        }
    }

    fn stopped_app(continuous: bool, reason: StopReason) -> App {
        let mut app = App::live(false, "calibration.toml");
        app.demo = Demo::new(7, Pose::new(27.94, 27.94, 0.0), continuous);
        app.apply(Telemetry::Stopped(StoppedRecord { t: 3.0, reason }));
        app
    }

    #[test]
    fn a_reached_target_counts_down_then_sends_the_next_seeded_target() {
        let mut app = stopped_app(true, reached());
        let (changed, effects) = app.demo_tick(10.0);
        assert!(changed && effects.is_empty());
        assert_eq!(app.demo.tally.reached, 1);
        assert_eq!(app.demo.remaining_s(10.0), Some(COUNTDOWN_S));
        let said = app.stop_words().unwrap();
        assert!(said.contains("next demo target in"), "{said}");
        // Just before the end nothing is sent; at the end seed 7's target is.
        assert!(app.demo_tick(10.0 + COUNTDOWN_S - 0.01).1.is_empty());
        let effects = app.demo_tick(10.0 + COUNTDOWN_S);
        let expected = seeded_target_in(7, &app.demo.about, &TargetSpec::default()).unwrap();
        assert_eq!(
            effects.1,
            vec![Effect::Send(LoopCommand::SetTarget(expected))]
        );
        assert_eq!(app.demo.next_seed, 8);
        assert_eq!(app.demo.tally.sent, 1);
        // The same stop record counts once and starts no second countdown.
        assert!(app.demo_tick(20.0).1.is_empty());
        assert_eq!(app.demo.tally.ended(), 1);
    }

    #[test]
    fn without_the_continuous_demo_it_waits_for_n() {
        let mut app = stopped_app(false, reached());
        assert!(app.demo_tick(10.0).1.is_empty());
        assert!(app.demo_tick(100.0).1.is_empty());
        assert_eq!(
            app.stop_words().unwrap(),
            "target reached — 0.50 mm, 0.40° off; t: new target, n: next demo target"
        );
        let effects = app.next_demo_target();
        assert!(matches!(
            effects[..],
            [Effect::Send(LoopCommand::SetTarget(_))]
        ));
    }

    #[test]
    fn a_no_plan_stop_is_said_and_the_demo_moves_on() {
        let reason = StopReason::NoPlan {
            message: "out of reach".into(),
        };
        let mut app = stopped_app(true, reason);
        app.demo_tick(0.0);
        let said = app.stop_words().unwrap();
        assert!(
            said.starts_with("no plan reaches the target: out of reach; next demo target in"),
            "{said}"
        );
        assert_eq!(app.demo.tally.no_plan, 1);
        assert_eq!(app.demo_tick(COUNTDOWN_S).1.len(), 1);
    }

    #[test]
    fn an_emergency_stop_cancels_the_countdown_and_refuses_n() {
        let mut app = stopped_app(true, reached());
        app.demo_tick(0.0);
        app.apply(Telemetry::Stopped(StoppedRecord {
            t: 3.5,
            reason: StopReason::EmergencyStop,
        }));
        app.demo_tick(1.0);
        assert_eq!(app.demo.counting, None);
        assert!(app.demo_tick(10.0).1.is_empty());
        assert!(app.next_demo_target().is_empty());
        assert!(app.notices.text().unwrap().contains("R resets it"));
    }

    #[test]
    fn a_run_stopped_again_after_an_emergency_stop_reset_counts_once() {
        let mut app = stopped_app(true, reached());
        app.demo_tick(0.0);
        assert_eq!(app.demo.tally.reached, 1);
        // e over the reached target, then R: the loop gives the same run's stop again.
        for (t, reason) in [(3.5, StopReason::EmergencyStop), (4.0, reached())] {
            app.apply(Telemetry::Stopped(StoppedRecord { t, reason }));
            app.demo_tick(t);
        }
        assert_eq!(app.demo.tally.reached, 1, "{:?}", app.demo.tally);
        assert_eq!(app.demo.tally.ended(), 1, "the emergency stop is no end");
        assert_eq!(app.demo.log.len(), 1);
        // The countdown runs again after the re-stop, and the next target is a new run.
        assert!(app.demo.counting.is_some());
        assert_eq!(app.demo_tick(20.0).1.len(), 1);
        app.apply(Telemetry::Stopped(StoppedRecord {
            t: 9.0,
            reason: reached(),
        }));
        app.demo_tick(21.0);
        assert_eq!(app.demo.tally.reached, 2);
    }

    #[test]
    fn typing_a_target_holds_the_countdown() {
        let mut app = stopped_app(true, reached());
        app.demo_tick(0.0);
        app.editor = Some(super::super::app::Editor::Target(String::new()));
        assert!(app.demo_tick(2.0).1.is_empty());
        assert!(app.demo_tick(10.0).1.is_empty());
        app.editor = None;
        // The time between the tick that first saw the editor and the last one is held.
        assert_eq!(app.demo.remaining_s(10.0), Some(COUNTDOWN_S));
        assert_eq!(app.demo_tick(10.0 + COUNTDOWN_S).1.len(), 1);
    }
}
