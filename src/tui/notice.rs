//! The message area: one notice at a time — an acknowledgement, a refusal with its
//! reason, an input error — stamped with the loop's time and cleared when stale; and the
//! commands sent but not yet confirmed by the loop's records.
//!
//! A command is acknowledged when a record shows it in force (a plan with the new target
//! or strategy, a cycle with the new gains, a frame with the new threshold, a status that
//! is paused or running, a stop that is an emergency stop), refused when the loop says so
//! (with its reason), and reported as unconfirmed when neither happens within
//! [`CONFIRM_WITHIN_S`]. Commands no record confirms (creep compensation) are acknowledged
//! as sent, and a refusal replaces that.

use super::words::{command_kind, command_words, pose_words, split_refusal};
use crate::telemetry::records::pose_array;
use crate::telemetry::{LoopCommand, StopReason, Telemetry};

/// How long a notice stays (s of wall time): acknowledgements briefly, refusals and
/// warnings long enough to be read.
pub const INFO_LIFETIME_S: f64 = 8.0;
pub const WARNING_LIFETIME_S: f64 = 20.0;
/// How long a command may wait for its confirming record before the dashboard says so.
pub const CONFIRM_WITHIN_S: f64 = 5.0;

/// What kind of notice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tone {
    /// Sent, waiting, or a plain fact.
    Info,
    /// The loop confirmed it.
    Done,
    /// The loop (or the dashboard) refused it; the text says why.
    Refused,
    /// Something to look at (no confirmation, the loop ended).
    Warning,
}

/// One notice.
#[derive(Debug, Clone, PartialEq)]
pub struct Notice {
    pub text: String,
    pub tone: Tone,
    /// The loop's time when it was posted (s), as the charts show it.
    pub loop_t: f64,
    /// The dashboard's wall clock when it was posted (s).
    pub posted_s: f64,
}

impl Notice {
    fn lifetime_s(&self) -> f64 {
        match self.tone {
            Tone::Info | Tone::Done => INFO_LIFETIME_S,
            Tone::Refused | Tone::Warning => WARNING_LIFETIME_S,
        }
    }

    /// The notice as shown: "12.3 s ✓ text (4 s ago)".
    pub fn line(&self, now_s: f64) -> String {
        let mark = match self.tone {
            Tone::Info => "·",
            Tone::Done => "✓",
            Tone::Refused => "✗",
            Tone::Warning => "!",
        };
        let age = now_s - self.posted_s;
        let ago = if age >= 2.0 {
            format!(" ({age:.0} s ago)")
        } else {
            String::new()
        };
        format!("{:.1} s {mark} {}{ago}", self.loop_t, self.text)
    }
}

/// A command sent and not yet confirmed.
#[derive(Debug, Clone, PartialEq)]
pub struct Asked {
    pub command: LoopCommand,
    /// The wall clock when it was sent (s).
    pub sent_s: f64,
}

/// The message area's state.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Notices {
    pub current: Option<Notice>,
    pub pending: Vec<Asked>,
    /// The dashboard's wall clock (s since it started), set on every tick.
    pub clock_s: f64,
    /// The loop's latest time (s).
    pub loop_t: f64,
}

impl Notices {
    /// Post a notice (it replaces the one shown).
    pub fn say(&mut self, tone: Tone, text: impl Into<String>) {
        self.current = Some(Notice {
            text: text.into(),
            tone,
            loop_t: self.loop_t,
            posted_s: self.clock_s,
        });
    }

    /// The text shown, if any.
    pub fn text(&self) -> Option<&str> {
        self.current.as_ref().map(|n| n.text.as_str())
    }

    /// A command is being sent: acknowledge it, and wait for its confirmation when a
    /// record will show it.
    pub fn sent(&mut self, command: &LoopCommand) {
        let what = command_words(command);
        if confirmable(command) {
            self.pending
                .retain(|a| command_kind(&a.command) != command_kind(command));
            self.pending.push(Asked {
                command: command.clone(),
                sent_s: self.clock_s,
            });
            let when = match command {
                LoopCommand::SetStrategy(_) => "the loop uses it from its next plan",
                _ => "waiting for the loop",
            };
            self.say(Tone::Info, format!("sent {what}; {when}"));
        } else {
            self.say(
                Tone::Info,
                format!("sent {what}; the loop says so if it refuses"),
            );
        }
    }

    /// `command` was not sent after all: stop waiting for its confirmation.
    pub fn withdraw(&mut self, command: &LoopCommand) {
        let kind = command_kind(command);
        self.pending.retain(|a| command_kind(&a.command) != kind);
    }

    /// The asked command of this kind, if one is waiting.
    pub fn asked(&self, kind: &str) -> Option<&LoopCommand> {
        self.pending
            .iter()
            .find(|a| command_kind(&a.command) == kind)
            .map(|a| &a.command)
    }

    /// A refusal from the loop: tie it to the command it answers and say why in words.
    pub fn refused(&mut self, text: &str) {
        let (kind, why) = split_refusal(text);
        let asked = kind.and_then(|k| {
            let i = self
                .pending
                .iter()
                .position(|a| command_kind(&a.command) == k)?;
            Some(self.pending.remove(i).command)
        });
        let text = match (asked, kind) {
            (Some(c), _) => format!("{} refused: {why}", command_words(&c)),
            (None, Some(k)) => format!("{} refused: {why}", kind_words(k)),
            (None, None) => why.to_owned(),
        };
        self.say(Tone::Refused, text);
    }

    /// A record from the loop: confirm what it shows in force.
    pub fn note(&mut self, record: &Telemetry) {
        self.loop_t = self.loop_t.max(record.time());
        let mut confirmed = None;
        self.pending
            .retain(|a| match confirmation(&a.command, record) {
                Some(answer) => {
                    confirmed = Some(answer);
                    false
                }
                None => true,
            });
        if let Some((tone, text)) = confirmed {
            self.say(tone, text);
        }
    }

    /// The wall clock moved on: clear a stale notice, report commands never confirmed.
    /// Whether anything shown changed.
    pub fn tick(&mut self, clock_s: f64) -> bool {
        self.clock_s = clock_s;
        let mut changed = false;
        let overdue: Vec<Asked> = self
            .pending
            .iter()
            .filter(|a| {
                clock_s - a.sent_s > CONFIRM_WITHIN_S
                    && !matches!(a.command, LoopCommand::SetStrategy(_))
            })
            .cloned()
            .collect();
        if let Some(a) = overdue.last() {
            self.pending.retain(|p| !overdue.contains(p));
            self.say(
                Tone::Warning,
                format!(
                    "no confirmation of {} from the loop after {CONFIRM_WITHIN_S:.0} s",
                    command_words(&a.command)
                ),
            );
            changed = true;
        }
        if self
            .current
            .as_ref()
            .is_some_and(|n| clock_s - n.posted_s > n.lifetime_s())
        {
            self.current = None;
            changed = true;
        }
        changed
    }
}

/// Whether a record will show the command in force.
fn confirmable(command: &LoopCommand) -> bool {
    !matches!(
        command,
        LoopCommand::SetCreepCompensation(_) | LoopCommand::Quit
    )
}

fn kind_words(kind: &str) -> &'static str {
    match kind {
        "SetTarget" => "the target",
        "SetStrategy" => "the strategy",
        "SetGains" => "the gains",
        "SetThreshold" => "the threshold",
        "SetCreepCompensation" => "creep compensation",
        "ResetEmergencyStop" => "the emergency stop reset",
        "EmergencyStop" => "the emergency stop",
        "Pause" => "pause",
        "Resume" => "resume",
        _ => "a command",
    }
}

/// How `record` answers `command`, if it does.
fn confirmation(command: &LoopCommand, record: &Telemetry) -> Option<(Tone, String)> {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
    let done = |text: String| Some((Tone::Done, text));
    match (command, record) {
        (LoopCommand::SetTarget(p), Telemetry::Plan(plan)) => {
            let asked = pose_array(p);
            asked
                .iter()
                .zip(plan.target)
                .all(|(a, b)| close(*a, b))
                .then(|| {
                    format!(
                        "target {} in force: {} plan of {} step{}",
                        pose_words(plan.target),
                        plan.strategy,
                        plan.steps.len(),
                        if plan.steps.len() == 1 { "" } else { "s" }
                    )
                })
                .and_then(done)
        }
        (LoopCommand::SetTarget(p), Telemetry::Stopped(s)) => match &s.reason {
            StopReason::NoPlan { message } => Some((
                Tone::Refused,
                format!(
                    "target {} refused: no plan reaches it ({message}); t: another target",
                    pose_words(pose_array(p))
                ),
            )),
            _ => None,
        },
        (LoopCommand::SetStrategy(s), Telemetry::Plan(plan)) if plan.strategy == s.name() => done(
            format!("strategy {} in force ({})", plan.strategy, plan.branch),
        ),
        (LoopCommand::SetGains(g), Telemetry::Cycle(c)) => {
            let asked = [g.k_phi, g.k_d, g.k_i.unwrap_or(0.0)];
            asked
                .iter()
                .zip(c.gains)
                .all(|(a, b)| close(*a, b))
                .then(|| format!("{} in force", command_words(command)))
                .and_then(done)
        }
        (LoopCommand::SetThreshold(level), Telemetry::Frame(f)) if f.threshold == *level => {
            done(format!("threshold {level} in force in the frames"))
        }
        (LoopCommand::Pause, Telemetry::Status(s)) if s.paused => {
            done("paused: the arm is held; scanning goes on (space resumes)".into())
        }
        (LoopCommand::Resume, Telemetry::Status(s)) if !s.paused => {
            done("resumed: the arm may move".into())
        }
        (LoopCommand::EmergencyStop, Telemetry::Stopped(s))
            if s.reason == StopReason::EmergencyStop =>
        {
            done("emergency stop in force: the arm is held (R resets)".into())
        }
        (
            LoopCommand::ResetEmergencyStop,
            Telemetry::Cycle(_) | Telemetry::Plan(_) | Telemetry::Transit(_),
        ) => done("emergency stop cleared: the arm moves again toward the target".into()),
        _ => None,
    }
}
