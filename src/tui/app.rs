//! The dashboard's state and what the keys do. Keys become [`Effect`]s — commands for the
//! loop, the recording toggle, a file to write, quitting — which the event loop carries
//! out, so the whole app runs without a terminal or a loop in tests.

use crossterm::event::{KeyCode, KeyEvent};

use super::calibration::{CalibrationOut, CalibrationState};
use super::keys::{Action, Views, action_for};
use super::notice::{Notices, Tone};
use super::picture::LoopPicture;
use super::reach_shading::{MapKey, ReachShading, Verdict, refusal_words};
use super::replay::Replay;
use crate::control::Gains;
use crate::geometry::Pose;
use crate::plan::Strategy;
use crate::plan::reach::ReachMap;
use crate::tactile::calibration::load::load_calibration_from;
use crate::tactile::calibration::{Calibration, calibration_to_update};
use crate::telemetry::records::pose_of_array;
use crate::telemetry::{LoopCommand, Telemetry};

/// The views.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    Live,
    Calibration,
    Replay,
}

impl View {
    pub fn keys(self) -> Views {
        match self {
            View::Live => Views::LIVE,
            View::Calibration => Views::CALIBRATION,
            View::Replay => Views::REPLAY,
        }
    }
}

/// What the event loop is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    Send(LoopCommand),
    /// Start (`true`) or stop recording.
    Record(bool),
    /// Write the calibration to the dashboard's calibration file.
    SaveCalibration(Calibration),
    Quit,
}

/// A line being typed.
#[derive(Debug, Clone, PartialEq)]
pub enum Editor {
    Target(String),
    Gains(String),
}

/// The recording's state as the dashboard knows it.
#[derive(Debug, Clone, PartialEq)]
pub enum Recording {
    /// No recorder was given.
    Unavailable,
    Off,
    /// Recording, with what the recorder said (e.g. the file).
    On(String),
}

/// The strategies `s` cycles through: multi-push (the default, both ends) first.
pub const STRATEGIES: [Strategy; 5] = [
    Strategy::MultiPush,
    Strategy::Tangent,
    Strategy::Bisect,
    Strategy::Peg3,
    Strategy::OneStep,
];

/// The charts' window limits and default (s).
pub const WINDOW_RANGE_S: (f64, f64) = (2.0, 600.0);
pub const DEFAULT_WINDOW_S: f64 = 20.0;

/// The dashboard.
#[derive(Debug, Clone)]
pub struct App {
    pub view: View,
    pub help: bool,
    /// The loop as every record so far describes it.
    pub picture: LoopPicture,
    /// The picture shown while the display is frozen (records keep being applied).
    pub frozen: Option<LoopPicture>,
    pub window_s: f64,
    pub editor: Option<Editor>,
    /// The target being moved with the keys, `[x mm, y mm, angle rad]`.
    pub moving_target: Option<[f64; 3]>,
    /// The message area: the latest notice (acknowledgement, refusal, input error) and
    /// the commands waiting for the loop's confirmation.
    pub notices: Notices,
    pub recording: Recording,
    pub calibration: CalibrationState,
    pub replay: Option<Replay>,
    /// Telemetry records this dashboard lost by falling behind.
    pub telemetry_dropped: u64,
    /// Where and how `w` writes the calibration.
    pub calibration_out: CalibrationOut,
    /// Colours are off (NO_COLOR): the images and overlays are drawn as glyphs.
    pub plain: bool,
    /// The continuous demonstration ([`super::demo`]).
    pub demo: super::demo::Demo,
    /// The reachable centres for the target being typed or moved, and the refusal's
    /// offer (`None`: no shading, targets go to the loop unchecked).
    pub reach: Option<ReachShading>,
    /// The link to a loop of another process (`--attach`) in words, for the status line.
    pub link: Option<String>,
}

impl App {
    /// A dashboard on a live loop; `recorder`: whether a recording toggle was given.
    pub fn live(recorder: bool, calibration_path: impl Into<String>) -> Self {
        Self {
            view: View::Live,
            help: false,
            picture: LoopPicture::default(),
            frozen: None,
            window_s: DEFAULT_WINDOW_S,
            editor: None,
            moving_target: None,
            notices: Notices::default(),
            recording: if recorder {
                Recording::Off
            } else {
                Recording::Unavailable
            },
            calibration: CalibrationState::default(),
            replay: None,
            telemetry_dropped: 0,
            calibration_out: CalibrationOut {
                path: calibration_path.into(),
                ..CalibrationOut::default()
            },
            plain: super::heatmap::colours_off(),
            demo: super::demo::Demo::default(),
            reach: None,
            link: None,
        }
    }

    /// A dashboard replaying a recorded session.
    pub fn replay(records: Vec<Telemetry>) -> Self {
        Self {
            view: View::Replay,
            replay: Some(Replay::new(records)),
            ..Self::live(false, "")
        }
    }

    /// Apply a telemetry record.
    pub fn apply(&mut self, record: Telemetry) {
        if let Telemetry::Frame(frame) = &record {
            self.calibration.note_frame(frame);
        }
        self.notices.note(&record);
        self.picture.apply(record);
    }

    /// What is drawn: the replay's cursor, the frozen snapshot, or the live picture.
    pub fn shown(&self) -> &LoopPicture {
        if let Some(replay) = &self.replay {
            return &replay.at_cursor;
        }
        self.frozen.as_ref().unwrap_or(&self.picture)
    }

    /// The picture whose histories the charts draw (the whole session in a replay).
    pub fn charted(&self) -> &LoopPicture {
        match &self.replay {
            Some(replay) => &replay.whole,
            None => self.shown(),
        }
    }

    /// The target shown: the one being moved, else the plan's.
    pub fn target(&self) -> Option<[f64; 3]> {
        self.moving_target
            .or_else(|| self.shown().plan.as_ref().map(|p| p.target))
    }

    /// Handle a key press.
    pub fn handle_key(&mut self, key: KeyEvent) -> Vec<Effect> {
        if self.editor.is_some() {
            return self.edit(key);
        }
        let Some(action) = action_for(self.view.keys(), &key) else {
            return Vec::new();
        };
        if self.help && !matches!(action, Action::Help | Action::Close | Action::Quit) {
            self.help = false;
        }
        self.act(action)
    }

    /// What a recording begun now must start with to be complete: the plan in force
    /// (published once, when it was made).
    pub fn latched_records(&self) -> Vec<Telemetry> {
        self.picture
            .plan
            .iter()
            .cloned()
            .map(Telemetry::Plan)
            .collect()
    }

    /// Post a notice in the message area.
    pub fn say(&mut self, tone: Tone, text: impl Into<String>) {
        self.notices.say(tone, text);
    }

    /// Send `command` to the loop, acknowledged in the message area.
    pub(super) fn ask(&mut self, command: LoopCommand) -> Vec<Effect> {
        if matches!(command, LoopCommand::SetTarget(_)) {
            self.demo.targets_sent += 1;
        }
        self.notices.sent(&command);
        vec![Effect::Send(command)]
    }

    /// The dashboard's wall clock moved to `clock_s` (s since it started): stale notices
    /// clear. Whether anything shown changed.
    pub fn tick(&mut self, clock_s: f64) -> bool {
        let notices = self.notices.tick(clock_s);
        self.follow_reach() | notices
    }

    /// The reachable shading to draw, when a target is typed or moved and its map is made.
    pub fn reach_shown(&self) -> Option<&ReachMap> {
        self.reach.as_ref()?.current()
    }

    /// The map the shading wants: at the angle typed, moved or offered, from the loop's
    /// estimate, while the multi-push planner is in force in the live view.
    fn reach_key(&self) -> Option<MapKey> {
        let reach = self.reach.as_ref()?;
        if self.view != View::Live || self.replay.is_some() {
            return None;
        }
        let multi_push = match &self.picture.plan {
            Some(p) => p.strategy == Strategy::MultiPush.name(),
            None => reach.settings.strategy == Strategy::MultiPush,
        };
        if !multi_push {
            return None;
        }
        let typed = match &self.editor {
            Some(editor @ Editor::Target(_)) => match parse_editor(editor) {
                Ok(LoopCommand::SetTarget(p)) => Some(p.angle),
                _ => None,
            },
            _ => None,
        };
        let angle = typed
            .or(self.moving_target.map(|t| t[2]))
            .or(reach.offer.map(|p| p.angle))?;
        Some(MapKey {
            start: self.estimated_pose()?,
            angle,
        })
    }

    /// The loop's latest estimate of the peg's pose.
    fn estimated_pose(&self) -> Option<Pose> {
        let p = &self.picture;
        p.cycle.as_ref().map(|c| pose_of_array(c.pose)).or_else(|| {
            let s = p.pose.as_ref()?.pose.as_ref()?;
            Some(Pose::new(s.centre_mm[0], s.centre_mm[1], s.angle_rad))
        })
    }

    /// Keep the shading's map on the key wanted now; whether what is drawn changed.
    fn follow_reach(&mut self) -> bool {
        let key = self.reach_key();
        let Some(reach) = &mut self.reach else {
            return false;
        };
        let before = reach.current().is_some();
        reach.want(key);
        reach.poll() | (before != reach.current().is_some())
    }

    /// Send `target`, or refuse it at once when the shading's map of its angle from the
    /// estimate leaves it out, keeping the nearest reachable target for Enter. Without a
    /// map made yet the loop's planner decides.
    fn send_target(&mut self, target: Pose) -> Result<Vec<Effect>, ()> {
        self.follow_reach();
        let start = self.estimated_pose();
        if let Some(reach) = &mut self.reach
            && let Some(start) = start
        {
            reach.want(Some(MapKey {
                start,
                angle: target.angle,
            }));
            if let Verdict::Unreachable(nearest) = reach.verdict(&target) {
                reach.offer = nearest.map(|n| n.pose);
                let words = refusal_words(&target, nearest.as_ref());
                self.say(Tone::Refused, words);
                return Err(());
            }
        }
        Ok(self.ask(LoopCommand::SetTarget(target)))
    }

    /// Forget the refusal's offer (the target is being changed).
    fn drop_offer(&mut self) {
        if let Some(reach) = &mut self.reach {
            reach.offer = None;
        }
    }

    /// The strategy in force (the latest plan's), as an index into [`STRATEGIES`].
    fn strategy_in_force(&self) -> Option<usize> {
        let name = self.picture.plan.as_ref()?.strategy.as_str();
        STRATEGIES.iter().position(|s| s.name() == name)
    }

    fn act(&mut self, action: Action) -> Vec<Effect> {
        match action {
            Action::Quit => return vec![Effect::Send(LoopCommand::Quit), Effect::Quit],
            Action::Help => self.help = !self.help,
            Action::Close => {
                self.help = false;
                self.moving_target = None;
                self.drop_offer();
            }
            Action::PauseResume => {
                let paused = self.picture.status.as_ref().is_some_and(|s| s.paused);
                return self.ask(if paused {
                    LoopCommand::Resume
                } else {
                    LoopCommand::Pause
                });
            }
            Action::Freeze => {
                self.frozen = match self.frozen {
                    Some(_) => None,
                    None => Some(self.picture.clone()),
                }
            }
            Action::EmergencyStop => return self.ask(LoopCommand::EmergencyStop),
            Action::ResetEmergencyStop => return self.reset_emergency_stop(),
            Action::NextDemoTarget => return self.next_demo_target(),
            Action::Record => return self.toggle_recording(),
            Action::ToggleCalibration => {
                self.view = match self.view {
                    View::Calibration => View::Live,
                    _ => View::Calibration,
                }
            }
            Action::TypeTarget => {
                self.drop_offer();
                self.editor = Some(Editor::Target(String::new()));
            }
            Action::MoveTarget(dx, dy, da) => self.move_target(dx, dy, da),
            Action::SendTarget => match self.moving_target.take() {
                // After a refusal Enter takes the nearest reachable target offered.
                _ if self.reach.as_ref().is_some_and(|r| r.offer.is_some()) => {
                    let offer = self.reach.as_mut().and_then(|r| r.offer.take());
                    if let Some(offer) = offer {
                        return self.ask(LoopCommand::SetTarget(offer));
                    }
                }
                Some(t) => match self.send_target(pose_of_array(t)) {
                    Ok(effects) => return effects,
                    // Refused: the target stays to be moved on from.
                    Err(()) => self.moving_target = Some(t),
                },
                None => self.say(
                    Tone::Refused,
                    "no moved target to send: move it first with ←↑↓→ , .",
                ),
            },
            Action::NextStrategy => {
                // The one after the strategy asked for last, else after the one in force.
                let from = match self.notices.asked("SetStrategy") {
                    Some(LoopCommand::SetStrategy(s)) => STRATEGIES.iter().position(|x| x == s),
                    _ => self.strategy_in_force(),
                };
                let next = from.map_or(0, |i| (i + 1) % STRATEGIES.len());
                return self.ask(LoopCommand::SetStrategy(STRATEGIES[next]));
            }
            Action::EditGains => self.editor = Some(Editor::Gains(String::new())),
            Action::WiderWindow => self.window_s = (self.window_s * 2.0).min(WINDOW_RANGE_S.1),
            Action::NarrowerWindow => self.window_s = (self.window_s / 2.0).max(WINDOW_RANGE_S.0),
            Action::ThresholdBy(delta) => {
                let level = self.calibration.stepped_threshold(delta);
                return self.ask_threshold(level, false);
            }
            Action::ApplyOtsu => match &self.calibration.otsu {
                Some(Ok(level)) => return self.ask_threshold(*level, true),
                Some(Err(why)) => self.say(Tone::Refused, format!("no Otsu level: {why}")),
                None => self.say(Tone::Refused, "no Otsu level yet: no frames"),
            },
            Action::HoldTest => return self.hold_test(),
            Action::Compensation => return self.toggle_compensation(),
            Action::SaveCalibration => return self.save_calibration(),
            Action::PlayPause => {
                if let Some(r) = &mut self.replay {
                    r.playing = !r.playing;
                }
            }
            Action::Step(n) => self.replay.iter_mut().for_each(|r| r.step(n)),
            Action::Faster => self.replay.iter_mut().for_each(Replay::faster),
            Action::Slower => self.replay.iter_mut().for_each(Replay::slower),
            Action::Rewind => self.replay.iter_mut().for_each(Replay::rewind),
        }
        Vec::new()
    }

    /// `w`: the calibration to write, or a refusal with the reason, under the `--out`
    /// rules of `reorient calibrate`: a file already at the path is replaced only with
    /// `--force` (then merged when it is this kind of sensor's: its creep law is kept
    /// unless one was fitted now), and a file there that is not a readable calibration is
    /// left untouched.
    fn save_calibration(&mut self) -> Vec<Effect> {
        let unix_s = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let new = match self.calibration.calibration(unix_s) {
            Ok(c) => c,
            Err(why) => {
                self.say(Tone::Refused, format!("calibration not written: {why}"));
                return Vec::new();
            }
        };
        let path = std::path::Path::new(&self.calibration_out.path);
        if path.exists() && !self.calibration_out.force {
            let held = match load_calibration_from(Some(path), None) {
                Ok(Some((old, _))) => old.summary(),
                Ok(None) => "no calibration".to_string(),
                Err(why) => format!("not a readable calibration: {why}"),
            };
            self.say(
                Tone::Refused,
                format!(
                    "calibration not written: {} exists ({held}); start the dashboard with \
                     --force to replace it, or --out another file",
                    self.calibration_out.path
                ),
            );
            return Vec::new();
        }
        let (mut calibration, _merged) = match calibration_to_update(path, &new.sensor) {
            Ok(found) => found,
            Err(why) => {
                self.say(
                    Tone::Refused,
                    format!("calibration not written: {why}; the file is left untouched"),
                );
                return Vec::new();
            }
        };
        calibration.created = new.created;
        calibration.sensor = new.sensor;
        calibration.threshold = new.threshold;
        if new.creep.is_some() {
            calibration.creep = new.creep;
        }
        vec![Effect::SaveCalibration(calibration)]
    }

    /// `R`: clear an emergency stop — only when one is in force.
    fn reset_emergency_stop(&mut self) -> Vec<Effect> {
        if self.picture.emergency_stop().is_none() {
            self.say(Tone::Refused, "no emergency stop to reset");
            return Vec::new();
        }
        self.ask(LoopCommand::ResetEmergencyStop)
    }

    fn toggle_recording(&mut self) -> Vec<Effect> {
        match self.recording {
            Recording::Unavailable => {
                self.say(
                    Tone::Refused,
                    "recording is unavailable: no recorder was given",
                );
                Vec::new()
            }
            Recording::Off => vec![Effect::Record(true)],
            Recording::On(_) => vec![Effect::Record(false)],
        }
    }

    /// The recorder's answer to a [`Effect::Record`].
    pub fn recording_result(&mut self, on: bool, result: Result<String, String>) {
        match result {
            Ok(what) => {
                self.say(
                    Tone::Done,
                    format!(
                        "recording {}: {what}",
                        if on { "started" } else { "stopped" }
                    ),
                );
                self.recording = if on {
                    Recording::On(what)
                } else {
                    Recording::Off
                };
            }
            Err(why) => self.say(Tone::Refused, format!("recording refused: {why}")),
        }
    }

    fn move_target(&mut self, dx: f64, dy: f64, da_deg: f64) {
        self.drop_offer();
        let from = self
            .moving_target
            .or_else(|| self.picture.plan.as_ref().map(|p| p.target))
            .or_else(|| self.picture.truth.as_ref().map(|t| t.pose))
            .unwrap_or([0.0; 3]);
        self.moving_target = Some([from[0] + dx, from[1] + dy, from[2] + da_deg.to_radians()]);
    }

    fn ask_threshold(&mut self, level: u8, otsu: bool) -> Vec<Effect> {
        self.calibration.requested = Some(level);
        self.calibration.otsu_applied = otsu;
        self.ask(LoopCommand::SetThreshold(level))
    }

    fn hold_test(&mut self) -> Vec<Effect> {
        let now = self.picture.now;
        if self.calibration.hold.is_some() {
            self.calibration.end_hold(now);
            return Vec::new();
        }
        let taxels = self
            .picture
            .frame
            .as_ref()
            .map_or(44 * 44, |f| usize::from(f.rows) * usize::from(f.cols));
        self.calibration.start_hold(now, taxels);
        self.ask(LoopCommand::Pause)
    }

    fn toggle_compensation(&mut self) -> Vec<Effect> {
        if self.calibration.compensating {
            self.calibration.compensating = false;
            return self.ask(LoopCommand::SetCreepCompensation(None));
        }
        let Some(fit) = self.calibration.fitted() else {
            if self.calibration.fitting.is_some() {
                self.say(
                    Tone::Refused,
                    "the creep fit is still running: m once it is done",
                );
                return Vec::new();
            }
            self.say(
                Tone::Refused,
                "no creep fit yet: run a hold test first (h, wait, h)",
            );
            return Vec::new();
        };
        let law = fit.law;
        self.calibration.compensating = true;
        self.ask(LoopCommand::SetCreepCompensation(Some(law)))
    }

    /// A key while a line is being typed: characters, Backspace, Enter sends, Esc cancels.
    fn edit(&mut self, key: KeyEvent) -> Vec<Effect> {
        let Some(editor) = &mut self.editor else {
            return Vec::new();
        };
        let text = match editor {
            Editor::Target(s) | Editor::Gains(s) => s,
        };
        match key.code {
            KeyCode::Char(c) => text.push(c),
            KeyCode::Backspace => {
                text.pop();
            }
            KeyCode::Esc => self.editor = None,
            KeyCode::Enter => {
                let Some(editor) = self.editor.take() else {
                    return Vec::new();
                };
                return match parse_editor(&editor) {
                    Ok(LoopCommand::SetTarget(target)) => {
                        self.send_target(target).unwrap_or_default()
                    }
                    Ok(command) => self.ask(command),
                    Err(why) => {
                        self.say(Tone::Refused, why);
                        Vec::new()
                    }
                };
            }
            _ => {}
        }
        Vec::new()
    }
}

/// The command a typed line asks for.
fn parse_editor(editor: &Editor) -> Result<LoopCommand, String> {
    let (text, what) = match editor {
        Editor::Target(s) => (s, "target X,Y,DEG"),
        Editor::Gains(s) => (s, "gains KPHI,KD[,KI]"),
    };
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{what}: {text:?} is not numbers separated by commas ({e})"))?;
    match editor {
        Editor::Target(_) => match values[..] {
            [x, y, deg] => Ok(LoopCommand::SetTarget(Pose::new(x, y, deg.to_radians()))),
            _ => Err(format!(
                "{what}: three numbers are needed, got {}",
                values.len()
            )),
        },
        Editor::Gains(_) => Gains::from_slice(&values)
            .map(LoopCommand::SetGains)
            .map_err(|e| format!("{what}: {e}")),
    }
}
