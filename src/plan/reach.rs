//! The reachability map of the multi-push planner from a start pose: for each target
//! angle, the grid of peg centres it reaches, with the fewest pushes each needs.
//!
//! "Reachable" is the planner's own test under its limits — tightened by the robust
//! margin when the request has one — on the coarser sweep grids of
//! [`SweepGrid::coarsened`], every sweep of which is on the planner's grids: a centre the
//! map calls reachable the planner reaches (the map may miss a few the planner finds on
//! its finer grids). Each sequence's affine map is made once per angle and solved for
//! every grid point.

use super::PlanError;
use super::multi_push::MultiPushRequest;
use super::multi_push::search::{Linear, MAX_PUSHES, ReachScreen, sequences};
use crate::geometry::Vec2;
use crate::geometry::{Pose, wrap_angle};
use crate::world::peg::PegEnd;

/// The grid of peg centres a map covers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachRegion {
    pub min: Vec2,
    pub max: Vec2,
    /// Grid spacing (mm).
    pub step: f64,
}

impl ReachRegion {
    /// The square of half-side `half_width` about `centre` on a `step` grid anchored at
    /// `centre` (so the start's own centre is a grid point).
    pub fn around(centre: Vec2, half_width: f64, step: f64) -> Self {
        Self {
            min: centre - Vec2::new(half_width, half_width),
            max: centre + Vec2::new(half_width, half_width),
            step,
        }
    }

    fn validate(&self) -> Result<(), PlanError> {
        let finite = self
            .min
            .iter()
            .chain(self.max.iter())
            .all(|v| v.is_finite());
        let ordered = finite && self.min.x <= self.max.x && self.min.y <= self.max.y;
        let stepped = self.step.is_finite() && self.step > 0.0;
        if !(ordered && stepped) || self.columns() * self.rows() > 4_000_000 {
            return Err(PlanError::BadConfig(format!(
                "reach region {self:?}: a finite box, a positive step, at most 4 million points"
            )));
        }
        Ok(())
    }

    pub fn columns(&self) -> usize {
        ((self.max.x - self.min.x) / self.step + 1e-9).floor() as usize + 1
    }

    pub fn rows(&self) -> usize {
        ((self.max.y - self.min.y) / self.step + 1e-9).floor() as usize + 1
    }

    /// The grid point of column `i`, row `j`.
    pub fn point(&self, i: usize, j: usize) -> Vec2 {
        self.min + Vec2::new(i as f64, j as f64) * self.step
    }
}

/// The map at one target angle.
#[derive(Debug, Clone, PartialEq)]
pub struct AngleReach {
    /// The target orientation (rad, pad frame).
    pub angle: f64,
    /// The fewest pushes to each grid point (row-major: index j·columns + i), `None`
    /// where none reaches it.
    pub pushes: Vec<Option<u8>>,
}

impl AngleReach {
    pub fn reachable(&self) -> usize {
        self.pushes.iter().filter(|p| p.is_some()).count()
    }

    pub fn fraction(&self) -> f64 {
        self.reachable() as f64 / self.pushes.len().max(1) as f64
    }
}

/// The reachability map.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachMap {
    pub start: Pose,
    pub region: ReachRegion,
    pub angles: Vec<AngleReach>,
}

/// A reachable grid target and how far it is from what was asked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearestTarget {
    pub pose: Pose,
    pub pushes: u8,
    /// The distance of [`ReachMap::nearest`]'s metric (mm).
    pub distance: f64,
}

impl ReachMap {
    /// The reachable grid target nearest `target` in the metric
    /// √(|Δp|² + (ℓ·Δφ)²), ℓ = `lever` (mm/rad; the peg's half-length: how far its ends
    /// move when it turns), over every angle of the map.
    pub fn nearest(&self, target: &Pose, lever: f64) -> Option<NearestTarget> {
        let cols = self.region.columns();
        let mut best: Option<NearestTarget> = None;
        for a in &self.angles {
            let da = lever * wrap_angle(a.angle - target.angle);
            for (idx, p) in a.pushes.iter().enumerate() {
                let Some(n) = p else { continue };
                let q = self.region.point(idx % cols, idx / cols);
                let d = ((q - target.position).norm_squared() + da * da).sqrt();
                if best.is_none_or(|b| d < b.distance) {
                    best = Some(NearestTarget {
                        pose: Pose {
                            position: q,
                            angle: a.angle,
                        },
                        pushes: *n,
                        distance: d,
                    });
                }
            }
        }
        best
    }
}

/// The map from `start` over the target orientations `angles` (rad, pad frame) and the
/// grid `region`, for the planner's `request`.
pub fn reach(
    start: &Pose,
    angles: &[f64],
    region: &ReachRegion,
    request: &MultiPushRequest,
) -> Result<ReachMap, PlanError> {
    if !(start.position.iter().all(|v| v.is_finite()) && start.angle.is_finite()) {
        return Err(PlanError::NonFinitePose("start"));
    }
    if let Some(a) = angles.iter().find(|a| !a.is_finite()) {
        return Err(PlanError::BadConfig(format!(
            "target angle {a} is not finite"
        )));
    }
    region.validate()?;
    request.validate()?;
    // The angles are independent: deal them over the machine's cores (scoped threads,
    // each with its own sequences and scratch; interleaved, since the cost grows with the
    // turn), then put them back in order.
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, angles.len().max(1));
    let mut out: Vec<(usize, AngleReach)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                scope.spawn(move || {
                    (w..angles.len())
                        .step_by(workers)
                        .map(|k| (k, reach_at_angle(start, angles[k], region, request)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    });
    out.sort_by_key(|(k, _)| *k);
    let out: Vec<AngleReach> = out.into_iter().map(|(_, a)| a).collect();
    Ok(ReachMap {
        start: *start,
        region: *region,
        angles: out,
    })
}

/// The map at one target `angle` (rad): every sequence's affine map made once, then each
/// grid point tried against them, fewest pushes first. A sequence whose first contact
/// starts in the jaw is dropped at once, and at each point only the sequences whose
/// [`ReachScreen`] passes are solved: both are the path checks' own first tests, so the
/// map is the one the full checks give. The sequence that reached the previous point is
/// tried first among those of its push count (neighbours are mostly reached alike), which
/// changes the time, not the map.
fn reach_at_angle(
    start: &Pose,
    angle: f64,
    region: &ReachRegion,
    request: &MultiPushRequest,
) -> AngleReach {
    let models = request.end_models();
    let ends: Vec<PegEnd> = models.iter().map(|m| m.end).collect();
    let limits = request.search_limits_boxes();
    let grid = request.config.grid.coarsened();
    let (cols, rows) = (region.columns(), region.rows());
    let turn = wrap_angle(angle - start.angle);
    let keep_out = limits.keep_out.as_ref();
    let mut linears: Vec<Linear> = Vec::new();
    sequences(&ends, turn, &grid, |specs| {
        if let Some(l) = Linear::new(start, specs, &models, &limits)
            && l.starts_clear(start.position, keep_out)
        {
            linears.push(l);
        }
    });
    // Fewest pushes first (the enumeration's order, kept stable).
    linears.sort_by_key(|l| l.pushes_count());
    let screens: Vec<ReachScreen> = linears.iter().map(Linear::screen).collect();
    let mut solutions = Vec::with_capacity(8);
    let mut pushes = vec![None; cols * rows];
    let mut last_hit: Option<usize> = None;
    for j in 0..rows {
        for i in 0..cols {
            let p = region.point(i, j);
            if limits.workspace.is_some_and(|w| !w.contains(p)) {
                continue;
            }
            let mut reaches = |k: usize| {
                let l = &linears[k];
                screens[k].may_reach(p, keep_out) && {
                    l.solutions(p, false, &mut solutions);
                    solutions.iter().any(|u| l.path_ok(start, u, &limits))
                }
            };
            // The previous point's sequence first; it counts only if no sequence of
            // fewer pushes reaches this one.
            let hint = last_hit.filter(|&k| reaches(k));
            let fewer = hint.map_or(linears.len(), |k| {
                linears.partition_point(|l| l.pushes_count() < linears[k].pushes_count())
            });
            let found = (0..fewer).find(|&k| reaches(k)).or(hint);
            if let Some(k) = found {
                pushes[j * cols + i] = Some(linears[k].pushes_count().min(MAX_PUSHES) as u8);
            }
            last_hit = found.or(last_hit);
        }
    }
    AngleReach { angle, pushes }
}
