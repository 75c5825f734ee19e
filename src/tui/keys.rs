//! The key table: what every key does in which view. The handler ([`action_for`]), the
//! footer, the help overlay and `reorient dashboard --help` all read this one table, so
//! every key is shown wherever keys are listed.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// What a key asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    Quit,
    Help,
    Close,
    PauseResume,
    Freeze,
    EmergencyStop,
    ResetEmergencyStop,
    Record,
    ToggleCalibration,
    TypeTarget,
    /// Move the target being set (mm, mm, degrees).
    MoveTarget(f64, f64, f64),
    SendTarget,
    /// Take the next seeded demonstration target now.
    NextDemoTarget,
    NextStrategy,
    EditGains,
    WiderWindow,
    NarrowerWindow,
    ThresholdBy(i16),
    ApplyOtsu,
    HoldTest,
    Compensation,
    SaveCalibration,
    PlayPause,
    /// Step the replay cursor by this many steps of [`super::replay::STEP_S`].
    Step(i32),
    Faster,
    Slower,
    Rewind,
}

/// The views a binding works in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Views(u8);

impl Views {
    pub const LIVE: Views = Views(1);
    pub const CALIBRATION: Views = Views(2);
    pub const REPLAY: Views = Views(4);
    /// The views with a running loop.
    pub const LOOP: Views = Views(3);
    pub const ALL: Views = Views(7);

    pub fn has(self, other: Views) -> bool {
        self.0 & other.0 != 0
    }
}

/// One line of the key table.
#[derive(Debug, Clone, Copy)]
pub struct Binding {
    /// The key(s) as shown.
    pub label: &'static str,
    /// What it does, briefly.
    pub what: &'static str,
    pub views: Views,
    pub keys: &'static [(KeyCode, Action)],
}

const fn one(
    label: &'static str,
    what: &'static str,
    views: Views,
    keys: &'static [(KeyCode, Action)],
) -> Binding {
    Binding {
        label,
        what,
        views,
        keys,
    }
}

use Action as A;
use KeyCode::Char;

/// Every key of the dashboard.
pub const BINDINGS: &[Binding] = &[
    one("q", "quit", Views::ALL, &[(Char('q'), A::Quit)]),
    one("?", "help", Views::ALL, &[(Char('?'), A::Help)]),
    one(
        "Esc",
        "close help / cancel",
        Views::ALL,
        &[(KeyCode::Esc, A::Close)],
    ),
    one(
        "space",
        "pause/resume the arm",
        Views::LOOP,
        &[(Char(' '), A::PauseResume)],
    ),
    one(
        "f",
        "freeze the display",
        Views::LOOP,
        &[(Char('f'), A::Freeze)],
    ),
    one(
        "e",
        "EMERGENCY STOP",
        Views::LOOP,
        &[(Char('e'), A::EmergencyStop)],
    ),
    one(
        "R",
        "reset the emergency stop",
        Views::LOOP,
        &[(Char('R'), A::ResetEmergencyStop)],
    ),
    one(
        "r",
        "start/stop recording",
        Views::LOOP,
        &[(Char('r'), A::Record)],
    ),
    one(
        "c",
        "calibration / live view",
        Views::LOOP,
        &[(Char('c'), A::ToggleCalibration)],
    ),
    one(
        "t",
        "type a target X,Y,DEG",
        Views::LIVE,
        &[(Char('t'), A::TypeTarget)],
    ),
    one(
        "←↑↓→ ,.",
        "move the target 0.5 mm / turn it 1°",
        Views::LIVE,
        &[
            (KeyCode::Left, A::MoveTarget(-0.5, 0.0, 0.0)),
            (KeyCode::Right, A::MoveTarget(0.5, 0.0, 0.0)),
            (KeyCode::Up, A::MoveTarget(0.0, -0.5, 0.0)),
            (KeyCode::Down, A::MoveTarget(0.0, 0.5, 0.0)),
            (Char(','), A::MoveTarget(0.0, 0.0, 1.0)),
            (Char('.'), A::MoveTarget(0.0, 0.0, -1.0)),
        ],
    ),
    one(
        "Enter",
        "send the moved target",
        Views::LIVE,
        &[(KeyCode::Enter, A::SendTarget)],
    ),
    one(
        "n",
        "next demo target now",
        Views::LIVE,
        &[(Char('n'), A::NextDemoTarget)],
    ),
    one(
        "s",
        "next strategy",
        Views::LIVE,
        &[(Char('s'), A::NextStrategy)],
    ),
    one(
        "g",
        "edit gains KPHI,KD,KI",
        Views::LIVE,
        &[(Char('g'), A::EditGains)],
    ),
    one(
        "+ -",
        "widen / narrow the charts' window",
        Views(5),
        &[
            (Char('+'), A::WiderWindow),
            (Char('='), A::WiderWindow),
            (Char('-'), A::NarrowerWindow),
        ],
    ),
    one(
        "↑↓ PgUp PgDn",
        "threshold ±1 / ±10",
        Views::CALIBRATION,
        &[
            (KeyCode::Up, A::ThresholdBy(1)),
            (KeyCode::Down, A::ThresholdBy(-1)),
            (KeyCode::PageUp, A::ThresholdBy(10)),
            (KeyCode::PageDown, A::ThresholdBy(-10)),
        ],
    ),
    one(
        "o",
        "use Otsu's threshold",
        Views::CALIBRATION,
        &[(Char('o'), A::ApplyOtsu)],
    ),
    one(
        "h",
        "creep hold test: start (pauses) / stop, fit",
        Views::CALIBRATION,
        &[(Char('h'), A::HoldTest)],
    ),
    one(
        "m",
        "creep compensation on/off",
        Views::CALIBRATION,
        &[(Char('m'), A::Compensation)],
    ),
    one(
        "w",
        "write the calibration file",
        Views::CALIBRATION,
        &[(Char('w'), A::SaveCalibration)],
    ),
    one(
        "space",
        "play/pause",
        Views::REPLAY,
        &[(Char(' '), A::PlayPause)],
    ),
    one(
        "← →",
        "step back / forward 0.1 s",
        Views::REPLAY,
        &[(KeyCode::Left, A::Step(-1)), (KeyCode::Right, A::Step(1))],
    ),
    one(
        "< >",
        "slower / faster",
        Views::REPLAY,
        &[(Char('<'), A::Slower), (Char('>'), A::Faster)],
    ),
    one(
        "Home",
        "back to the start",
        Views::REPLAY,
        &[(KeyCode::Home, A::Rewind)],
    ),
];

/// The action of `key` in `views`, if it has one.
pub fn action_for(views: Views, key: &KeyEvent) -> Option<Action> {
    if key.modifiers.contains(KeyModifiers::CONTROL) {
        // Ctrl-C quits wherever a terminal user expects it to.
        return (key.code == Char('c')).then_some(Action::Quit);
    }
    BINDINGS
        .iter()
        .filter(|b| b.views.has(views))
        .flat_map(|b| b.keys.iter())
        .find(|(code, _)| *code == key.code)
        .map(|(_, action)| *action)
}

/// The bindings of `views`, in table order.
pub fn bindings_of(views: Views) -> impl Iterator<Item = &'static Binding> {
    BINDINGS.iter().filter(move |b| b.views.has(views))
}

/// The sections of the key table: the keys that work everywhere, in both loop views,
/// then each view's own. The live view's `+ -` also works in the replay view.
pub fn sections() -> Vec<(&'static str, Vec<&'static Binding>)> {
    let only = |views: Views| BINDINGS.iter().filter(move |b| b.views == views).collect();
    let alone = |one: Views, not: Views| {
        BINDINGS
            .iter()
            .filter(move |b| b.views.has(one) && !b.views.has(not))
            .collect()
    };
    vec![
        ("Everywhere", only(Views::ALL)),
        ("Live and calibration views", only(Views::LOOP)),
        ("Live view", alone(Views::LIVE, Views::CALIBRATION)),
        ("Calibration view", alone(Views::CALIBRATION, Views::LIVE)),
        (
            "Replay view",
            bindings_of(Views::REPLAY)
                .filter(|b| b.views != Views::ALL)
                .collect(),
        ),
    ]
}

/// The key table as text, a section per view (for `--help`).
pub fn help_text() -> String {
    let mut text = String::new();
    for (name, bindings) in sections() {
        text.push_str(name);
        text.push_str(":\n");
        for b in bindings {
            text.push_str(&format!("  {:<14} {}\n", b.label, b.what));
        }
    }
    text
}
