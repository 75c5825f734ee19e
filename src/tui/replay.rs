//! The replay of a recorded session: the records (sorted by time) applied up to a cursor
//! that plays at a speed, pauses, and steps by [`STEP_S`]. Every plot shares the cursor:
//! the heat maps, states and top-down view show the session as it was at the cursor, and
//! the charts draw the whole session's histories with the cursor marked.

use super::picture::LoopPicture;
use crate::telemetry::Telemetry;

/// The fixed step of the step keys (s).
pub const STEP_S: f64 = 0.1;
/// Playback speeds, slowest first; the default is 1×.
pub const SPEEDS: [f64; 7] = [0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0];
const DEFAULT_SPEED: usize = 3;

/// A recorded session and the cursor over it.
#[derive(Debug, Clone)]
pub struct Replay {
    records: Vec<Telemetry>,
    /// Records applied to `at_cursor` so far.
    applied: usize,
    /// The session at the cursor.
    pub at_cursor: LoopPicture,
    /// The whole session's picture, for the charts' histories.
    pub whole: LoopPicture,
    pub cursor: f64,
    pub playing: bool,
    speed: usize,
    /// What the reader could not recover (a cut-off file, a chunk whose CRC does not
    /// match), shown on the replay's line for as long as the replay lasts.
    pub damage: Option<String>,
}

impl Replay {
    /// A replay of `records`, sorted by time (as the recording reader yields them), with
    /// the cursor at the first record and paused.
    pub fn new(mut records: Vec<Telemetry>) -> Self {
        records.sort_by(|a, b| a.time().total_cmp(&b.time()));
        let mut whole = LoopPicture::default();
        for r in &records {
            whole.apply(r.clone());
        }
        let mut replay = Self {
            cursor: records.first().map_or(0.0, Telemetry::time),
            records,
            applied: 0,
            at_cursor: LoopPicture::default(),
            whole,
            playing: false,
            speed: DEFAULT_SPEED,
            damage: None,
        };
        replay.seek(replay.cursor);
        replay
    }

    /// The session's first and last record times.
    pub fn span(&self) -> (f64, f64) {
        match (self.records.first(), self.records.last()) {
            (Some(a), Some(b)) => (a.time(), b.time()),
            _ => (0.0, 0.0),
        }
    }

    pub fn speed(&self) -> f64 {
        SPEEDS[self.speed]
    }

    pub fn faster(&mut self) {
        self.speed = (self.speed + 1).min(SPEEDS.len() - 1);
    }

    pub fn slower(&mut self) {
        self.speed = self.speed.saturating_sub(1);
    }

    /// Move the cursor to `t` (clamped to the session): forward by applying the records
    /// up to it, backward by applying again from the start.
    pub fn seek(&mut self, t: f64) {
        let (first, last) = self.span();
        let t = t.clamp(first, last);
        if t < self.cursor {
            self.at_cursor = LoopPicture::default();
            self.applied = 0;
        }
        while let Some(r) = self.records.get(self.applied) {
            if r.time() > t {
                break;
            }
            self.at_cursor.apply(r.clone());
            self.applied += 1;
        }
        self.cursor = t;
    }

    /// Step by `steps` of [`STEP_S`] (pauses).
    pub fn step(&mut self, steps: i32) {
        self.playing = false;
        self.seek(self.cursor + f64::from(steps) * STEP_S);
    }

    /// Advance a playing replay by `wall_s` of wall time; whether the cursor moved. It
    /// pauses at the end.
    pub fn advance(&mut self, wall_s: f64) -> bool {
        if !self.playing {
            return false;
        }
        let before = self.cursor;
        self.seek(self.cursor + wall_s * self.speed());
        if self.cursor >= self.span().1 {
            self.playing = false;
        }
        self.cursor != before
    }

    pub fn rewind(&mut self) {
        self.playing = false;
        self.seek(self.span().0);
    }
}
