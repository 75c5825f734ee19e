//! The top-down view's shading of the reachable peg centres (issue 16, item 3): for the
//! target angle being typed or moved, the multi-push planner's reachability map
//! ([`crate::plan::reach`]) about the loop's estimated pose, over the square of
//! [`SHADING_HALF_WIDTH_MM`] about it on a [`SHADING_STEP_MM`] grid, with the sequencer's own request (band, grasp margin, robust
//! margin, pushing speed). A target whose grid point is outside the map is refused at
//! once with the nearest reachable target at that angle offered; Enter then takes it.
//!
//! The map solves every multi-push candidate at 57 × 57 grid points, about twice the
//! points of one angle of `reach`'s ±10 mm square (0.33 s under load in
//! docs/planning.md's speed table): far more than a 33 ms render tick
//! (benches/dashboard.rs, `reach_shading_one_angle_0p5mm`, measures it). So a worker thread makes it: the
//! dashboard asks for the map of a [`MapKey`] (start, angle) and picks the answer up on its render tick. It asks
//! again only when the angle changes or the estimate moves by more than
//! [`START_MOVE_MM`] or [`START_TURN_RAD`] (the estimate's noise would otherwise ask on
//! every frame); the worker makes only the latest map asked for.

use std::time::Duration;

use crossbeam_channel::{Receiver, Sender, unbounded};

use crate::geometry::{Pose, wrap_angle};
use crate::plan::Strategy;
use crate::plan::multi_push::{MultiPushConfig, MultiPushRequest};
use crate::plan::nearest::pushes_at;
use crate::plan::reach::{NearestTarget, ReachMap, ReachRegion, reach};
use crate::plan::sequencer::ReorientConfig;
use crate::world::peg::InGraspPeg;

/// The shading's grid spacing (mm).
pub const SHADING_STEP_MM: f64 = 0.5;
/// How far the estimated centre may move before the map is made again (mm): half the grid.
pub const START_MOVE_MM: f64 = 0.25;
/// How far the estimated angle may turn before the map is made again (rad): 0.5°.
pub const START_TURN_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// What the loop's planner is asked with: the map is made with the same.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachSettings {
    pub peg: InGraspPeg,
    pub band: (f64, f64),
    pub grasp_margin: f64,
    pub multi_push: MultiPushConfig,
    /// The strategy the loop starts with (the shading is the multi-push planner's, so it
    /// is drawn only while that strategy is in force).
    pub strategy: Strategy,
}

impl ReachSettings {
    /// The settings of the sequencer configured by `config` for `peg`.
    pub fn of(config: &ReorientConfig, peg: &InGraspPeg) -> Self {
        Self {
            peg: *peg,
            band: config.band,
            grasp_margin: config.grasp_margin,
            multi_push: MultiPushConfig {
                push_speed_mm_s: config.v0,
                ..config.multi_push
            },
            strategy: config.strategy,
        }
    }

    /// The lever of the angle in the nearest target's distance (mm/rad): the half-length.
    fn lever(&self) -> f64 {
        0.5 * self.peg.length_mm
    }
}

/// Which map: from `start` (the estimated pose) at the target angle `angle` (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapKey {
    pub start: Pose,
    pub angle: f64,
}

impl MapKey {
    /// Whether a map made for `self` still serves `other`: the same angle, and a start
    /// within [`START_MOVE_MM`] and [`START_TURN_RAD`].
    pub fn serves(&self, other: &MapKey) -> bool {
        (wrap_angle(self.angle - other.angle)).abs() <= 1e-9
            && (self.start.position - other.start.position).norm() <= START_MOVE_MM
            && wrap_angle(self.start.angle - other.start.angle).abs() <= START_TURN_RAD
    }
}

/// Half-side of the shading's square about the estimated centre (mm). Nothing farther is
/// reachable: the axial bound of docs/planning.md caps the shift along the axis at
/// 7.2 mm, and across it `reorient reach --nominal --half-width 14 --step 1` reaches at
/// most 12 mm (at 20°; 8 mm at 0°, 10 mm at 10° and 30°); the robust set is smaller
/// still. A quarter of the pad's points, so the map comes about four times sooner.
pub const SHADING_HALF_WIDTH_MM: f64 = 14.0;

/// The grid of the shading: the square of [`SHADING_HALF_WIDTH_MM`] about `start`'s centre.
pub fn shading_region(start: &Pose) -> ReachRegion {
    ReachRegion::around(start.position, SHADING_HALF_WIDTH_MM, SHADING_STEP_MM)
}

/// The map of `key` (what the worker computes).
pub fn shading_map(settings: &ReachSettings, key: &MapKey) -> Result<ReachMap, String> {
    let request = MultiPushRequest::for_peg(
        &settings.peg,
        &key.start,
        settings.band,
        settings.grasp_margin,
        settings.multi_push,
    )
    .map_err(|e| e.to_string())?;
    reach(
        &key.start,
        &[key.angle],
        &shading_region(&key.start),
        &request,
    )
    .map_err(|e| e.to_string())
}

/// What the shading says of a target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// Its grid point is in the map.
    Reachable,
    /// The map for its angle from the current estimate is not made yet (or failed): the
    /// loop's planner decides.
    Unknown,
    /// Out of the map; the nearest reachable target at its angle, if any.
    Unreachable(Option<NearestTarget>),
}

/// A map made, with the key it was made for.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadedMap {
    pub key: MapKey,
    pub map: Result<ReachMap, String>,
}

/// The worker's ends: keys in, maps out.
#[derive(Debug, Clone)]
struct Worker {
    keys: Sender<MapKey>,
    maps: Receiver<ShadedMap>,
}

/// The shading's state.
#[derive(Debug, Clone)]
pub struct ReachShading {
    pub settings: ReachSettings,
    /// The latest map made (shown while it serves the key wanted).
    pub shown: Option<ShadedMap>,
    /// The map wanted now, if any (`None`: nothing being typed or moved).
    pub wanted: Option<MapKey>,
    /// The key last sent to the worker.
    asked: Option<MapKey>,
    /// The target offered after a refusal: Enter takes it.
    pub offer: Option<Pose>,
    worker: Option<Worker>,
}

impl ReachShading {
    pub fn new(settings: ReachSettings) -> Self {
        Self {
            settings,
            shown: None,
            wanted: None,
            asked: None,
            offer: None,
            worker: None,
        }
    }

    /// Want the map of `key` (`None`: no shading). Asks the worker only when no map made
    /// or asked for serves it.
    pub fn want(&mut self, key: Option<MapKey>) {
        self.wanted = key;
        let Some(key) = key else { return };
        let served = |k: &Option<MapKey>| k.is_some_and(|k| k.serves(&key));
        if served(&self.asked) || served(&self.shown.as_ref().map(|s| s.key)) {
            return;
        }
        let sent = self.worker().is_some_and(|w| w.keys.send(key).is_ok());
        if sent {
            self.asked = Some(key);
        } else {
            // No worker thread could be started: make it here (rare; it still works).
            self.worker = None;
            self.shown = Some(ShadedMap {
                key,
                map: shading_map(&self.settings, &key),
            });
        }
    }

    /// The worker, started on first use; `None` if no thread could be started.
    fn worker(&mut self) -> Option<&Worker> {
        if self.worker.is_none() {
            let (keys, key_rx) = unbounded::<MapKey>();
            let (map_tx, maps) = unbounded();
            let settings = self.settings;
            let body = move || {
                while let Ok(mut key) = key_rx.recv() {
                    // Only the latest key matters.
                    while let Ok(next) = key_rx.try_recv() {
                        key = next;
                    }
                    let map = shading_map(&settings, &key);
                    if map_tx.send(ShadedMap { key, map }).is_err() {
                        return;
                    }
                }
            };
            std::thread::Builder::new()
                .name("dashboard-reach".into())
                .spawn(body)
                .ok()?;
            self.worker = Some(Worker { keys, maps });
        }
        self.worker.as_ref()
    }

    /// Pick up the maps the worker has made; whether the shown one changed.
    pub fn poll(&mut self) -> bool {
        let Some(worker) = &self.worker else {
            return false;
        };
        let mut changed = false;
        for made in worker.maps.try_iter() {
            self.shown = Some(made);
            changed = true;
        }
        changed
    }

    /// Wait up to `timeout` for the map wanted to be made; whether it is (for tests and
    /// benchmarks: the dashboard polls on its tick).
    pub fn wait(&mut self, timeout: Duration) -> bool {
        let deadline = std::time::Instant::now() + timeout;
        while !self.ready() {
            let Some(worker) = &self.worker else {
                return false;
            };
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            match worker.maps.recv_timeout(left) {
                Ok(made) => self.shown = Some(made),
                Err(_) => return false,
            }
        }
        true
    }

    /// Whether the map shown serves the one wanted.
    fn ready(&self) -> bool {
        self.current().is_some()
    }

    /// The map to draw and judge by: the one made, when it serves the one wanted.
    pub fn current(&self) -> Option<&ReachMap> {
        let wanted = self.wanted?;
        let shown = self.shown.as_ref()?;
        if shown.key.serves(&wanted) {
            shown.map.as_ref().ok()
        } else {
            None
        }
    }

    /// What the current map says of `target` (its angle must be the map's).
    pub fn verdict(&self, target: &Pose) -> Verdict {
        let Some(map) = self.current() else {
            return Verdict::Unknown;
        };
        let same_angle = map
            .angles
            .first()
            .is_some_and(|a| wrap_angle(a.angle - target.angle).abs() <= 1e-9);
        if !same_angle {
            return Verdict::Unknown;
        }
        match pushes_at(map, target.position, target.angle) {
            Some(_) => Verdict::Reachable,
            None => Verdict::Unreachable(map.nearest(target, self.settings.lever())),
        }
    }
}

/// The refusal of an unreachable target in words, with the offer.
pub fn refusal_words(target: &Pose, nearest: Option<&NearestTarget>) -> String {
    match nearest {
        Some(n) => format!(
            "not reachable from here: nearest reachable {:.1}, {:.1} mm, {:.0}° — Enter takes it",
            n.pose.position.x,
            n.pose.position.y,
            wrap_angle(n.pose.angle).to_degrees()
        ),
        None => format!(
            "not reachable from here: no centre on the pad is at {:.0}° — turn the target \
             (, .) or type another",
            wrap_angle(target.angle).to_degrees()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runtime::scenario::Scenario;

    fn shading() -> (ReachShading, Pose) {
        let scenario = Scenario::default();
        let settings = ReachSettings::of(&scenario.reorient, &scenario.peg);
        (ReachShading::new(settings), scenario.start)
    }

    #[test]
    fn the_offered_target_is_in_the_map_and_the_nearest_of_it() {
        let (mut s, start) = shading();
        let angle = 25f64.to_radians();
        s.want(Some(MapKey { start, angle }));
        assert!(s.wait(Duration::from_secs(120)), "the worker made the map");
        // 5 mm along +x at 25°: out of reach (found with `reorient reach --angle 25`).
        let target = Pose::new(start.position.x + 5.0, start.position.y, angle);
        let Verdict::Unreachable(Some(offer)) = s.verdict(&target) else {
            panic!("{:?}", s.verdict(&target));
        };
        let map = s.current().expect("the map is current");
        assert_eq!(
            pushes_at(map, offer.pose.position, offer.pose.angle),
            Some(offer.pushes)
        );
        assert_eq!(s.verdict(&offer.pose), Verdict::Reachable);
        // No reachable grid point is nearer (brute force over the map's cells).
        let r = &map.region;
        let cols = r.columns();
        let nearest = map.angles[0]
            .pushes
            .iter()
            .enumerate()
            .filter(|(_, p)| p.is_some())
            .map(|(k, _)| (r.point(k % cols, k / cols) - target.position).norm())
            .fold(f64::INFINITY, f64::min);
        assert!((offer.distance - nearest).abs() <= 1e-12);
        assert!(refusal_words(&target, Some(&offer)).ends_with("Enter takes it"));
    }

    #[test]
    fn a_map_is_asked_for_again_only_when_the_angle_or_the_start_changes() {
        let start = Pose::new(27.94, 27.94, 0.0);
        let key = MapKey { start, angle: 0.1 };
        let nudged = |dx: f64, da: f64, angle: f64| MapKey {
            start: Pose::new(start.position.x + dx, start.position.y, da),
            angle,
        };
        assert!(key.serves(&nudged(0.2, 0.0, 0.1)));
        assert!(key.serves(&nudged(0.0, 0.4f64.to_radians(), 0.1)));
        assert!(!key.serves(&nudged(0.3, 0.0, 0.1)));
        assert!(!key.serves(&nudged(0.0, 0.6f64.to_radians(), 0.1)));
        assert!(!key.serves(&nudged(0.0, 0.0, 0.1 + 1f64.to_radians())));
    }

    #[test]
    fn without_a_map_the_verdict_is_unknown() {
        let (s, start) = shading();
        assert_eq!(s.verdict(&start), Verdict::Unknown);
    }
}
