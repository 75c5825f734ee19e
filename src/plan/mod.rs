//! Reorientation planning (thesis ch. 5): which rotations about fixed centres take a
//! pushed object from a start pose to a target pose.
//!
//! Pushing at one point gives two degrees of motion for three degrees of freedom, so a
//! reorientation is a sequence of rotations (thesis §5.1–5.4):
//!
//! - [`one_step`]: a single rotation; possible only when the rigid motion from start to
//!   target turns about a point of the start pose's locus line (§5.1);
//! - [`bisect`]: arc bisection (§5.2.1): turn about the point where the perpendicular
//!   bisector of the locus centre's start and end positions meets the locus line, then
//!   turn about the locus centre;
//! - [`tangent`]: tangent arcs (§5.2.2): two rotations whose circles through the locus
//!   centre's start and end touch, the eight equations 5.1–5.8 closed by a radius rule
//!   r₁ = f(r₂) or a minimum-distance criterion, every solution branch returned;
//! - [`peg3`]: the peg-in-gripper three-step (§5.4): rotate about the centre of pressure,
//!   push axially, rotate back;
//! - [`plan_via`]: multi-step plans through waypoints (§5.3);
//! - [`multi_push`]: sequences of up to three pushes at either end of the in-grasp peg,
//!   the cheapest by push length plus transit time, robust to the estimator's error;
//!   [`reach`]: the targets it reaches from a start pose; [`nearest`]: the nearest of them
//!   to a target it does not reach.
//!
//! The object answers a push as the straight-line locus approximation says (the plant
//! models' δ): [`PushGeometry`]. Each step is checked against a band of usable pushing
//! angles — neither near pure translation, where the centre is hypersensitive to the
//! angle, nor near saturation (§5.2.2) — and against the workspace (the pad for the
//! in-grasp peg). Replanning after each arc from where the object actually is (§7.2) is
//! a new call from the current pose: plans carry no state.

pub mod bisect;
pub mod multi_push;
pub mod nearest;
pub mod one_step;
pub mod peg3;
pub mod reach;
pub mod segment;
pub mod sequencer;
pub mod tangent;
pub mod targets;

pub use segment::{PushRequirement, Segment, push_requirement};

use crate::geometry::{Pose, Vec2};
use crate::mechanics::PushGeometry;

/// Why planning refused or failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("{0} pose is not finite")]
    NonFinitePose(&'static str),
    #[error("push geometry: {0}")]
    BadGeometry(String),
    #[error("band of pushing angles {0:.3}..{1:.3} rad must satisfy 0 ≤ min < max ≤ π/2")]
    BadBand(f64, f64),
    #[error("radius ratio must be finite and positive, got {0}")]
    BadRadiusRatio(f64),
    #[error("workspace must be a finite box with min < max")]
    BadWorkspace,
    #[error("planner settings: {0}")]
    BadConfig(String),
    #[error("no {strategy} plan: {why}")]
    NoSolution { strategy: &'static str, why: String },
}

/// The strategies of chapter 5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    OneStep,
    Bisect,
    Tangent,
    Peg3,
    /// Pushes at either end of the peg ([`multi_push`]).
    MultiPush,
}

impl Strategy {
    pub fn name(&self) -> &'static str {
        match self {
            Strategy::OneStep => "one-step",
            Strategy::Bisect => "arc-bisection",
            Strategy::Tangent => "tangent-arcs",
            Strategy::Peg3 => "peg 3-step",
            Strategy::MultiPush => "multi-push",
        }
    }
}

/// The closing constraint of the tangent-arc equations (eq. 5.8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RadiusRule {
    /// r₁ = k · r₂ (k = 1: equal radii).
    Ratio(f64),
    /// The solution whose locus centre travels least (the thesis notes it tends to the
    /// degenerate r₂ = 0 of arc bisection).
    MinimumDistance,
    /// The shortest solution, over every ratio k = r₁/r₂, whose steps are all feasible
    /// (pushable, in the band, in the workspace): a band away from saturation needs large
    /// radii, which equal radii rarely give.
    ShortestFeasible,
}

/// An axis-aligned box the object's reference point must stay in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace {
    pub min: Vec2,
    pub max: Vec2,
}

impl Workspace {
    /// Inside or on the boundary.
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// Strictly inside.
    pub fn contains_strictly(&self, p: Vec2) -> bool {
        p.x > self.min.x && p.x < self.max.x && p.y > self.min.y && p.y < self.max.y
    }

    fn is_valid(&self) -> bool {
        self.min
            .iter()
            .chain(self.max.iter())
            .all(|v| v.is_finite())
            && self.min.x < self.max.x
            && self.min.y < self.max.y
    }
}

/// What a plan may ask for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanLimits {
    /// Usable |pushing angle| for arcs (rad): [min, max].
    pub band: (f64, f64),
    /// Where the object's reference point (the pose position) must stay.
    pub workspace: Option<Workspace>,
    /// Where the pushed contact must never be: the gripper's jaw for the in-grasp peg
    /// (the pusher pushes the protruding end and cannot enter the grasp). The open box.
    pub contact_keep_out: Option<Workspace>,
}

impl PlanLimits {
    pub(crate) fn validate(&self) -> Result<(), PlanError> {
        let (lo, hi) = self.band;
        if !(lo.is_finite()
            && hi.is_finite()
            && lo >= 0.0
            && lo < hi
            && hi <= std::f64::consts::FRAC_PI_2)
        {
            return Err(PlanError::BadBand(lo, hi));
        }
        if [self.workspace, self.contact_keep_out]
            .iter()
            .flatten()
            .any(|w| !w.is_valid())
        {
            return Err(PlanError::BadWorkspace);
        }
        Ok(())
    }
}

/// One step of a plan, with what it asks of the pusher and whether that is allowed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedStep {
    pub segment: Segment,
    pub start: Pose,
    pub end: Pose,
    /// The push geometry of this step (the peg 3-step pushes the far end for some).
    pub geometry: PushGeometry,
    pub push: PushRequirement,
    /// |θ| inside the band (always true for a translation, which the straight-line law
    /// tracks).
    pub in_band: bool,
    /// The reference point stays in the workspace, and the contact out of the keep-out
    /// box, along the whole step.
    pub in_workspace: bool,
}

/// A plan: steps from start to target.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub strategy: Strategy,
    pub start: Pose,
    pub target: Pose,
    pub steps: Vec<PlannedStep>,
    /// A label of the solution branch (tangent arcs: sign and tangency), for reports.
    pub branch: String,
}

impl Plan {
    /// Every step pushable, on the locus (within `locus_tolerance`), in band and in the
    /// workspace.
    pub fn is_feasible(&self, locus_tolerance: f64) -> bool {
        self.steps.iter().all(|s| {
            s.push.pushable && s.in_band && s.in_workspace && s.push.off_locus <= locus_tolerance
        })
    }

    /// Where the steps end.
    pub fn end(&self) -> Pose {
        self.steps.last().map_or(self.start, |s| s.end)
    }

    /// Distance travelled by the locus centre of each step's geometry.
    pub fn locus_centre_travel(&self) -> f64 {
        self.steps
            .iter()
            .map(|s| {
                s.segment
                    .path_length_of(&s.start, s.geometry.locus_centre())
            })
            .sum()
    }

    /// Total rotation, |Σ sweeps| summed per step.
    pub fn total_rotation(&self) -> f64 {
        self.steps
            .iter()
            .map(|s| match s.segment {
                Segment::Arc { sweep, .. } => sweep.abs(),
                Segment::Translation { .. } => 0.0,
            })
            .sum()
    }
}

/// What every strategy is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanRequest {
    pub geometry: PushGeometry,
    /// The far end of the object (object frame), for strategies that push there (the peg
    /// 3-step's axial push the other way); `None` if it cannot be pushed.
    pub far_contact: Option<Vec2>,
    /// The push geometry of the far end, for [`Strategy::MultiPush`]; `None` if it cannot
    /// be pushed.
    pub far_geometry: Option<PushGeometry>,
    pub limits: PlanLimits,
    pub radius: RadiusRule,
}

impl PlanRequest {
    fn validate(&self, start: &Pose, target: &Pose) -> Result<(), PlanError> {
        for (name, p) in [("start", start), ("target", target)] {
            if !(p.position.iter().all(|v| v.is_finite()) && p.angle.is_finite()) {
                return Err(PlanError::NonFinitePose(name));
            }
        }
        let g = &self.geometry;
        let finite = g.contact.iter().all(|v| v.is_finite())
            && g.ptl_angle.is_finite()
            && g.cop_distance.is_finite()
            && g.delta.is_finite();
        if !finite || g.delta <= 0.0 || g.cop_distance <= 0.0 {
            return Err(PlanError::BadGeometry(format!(
                "δ and b must be finite and positive, got δ = {}, b = {}",
                g.delta, g.cop_distance
            )));
        }
        if let RadiusRule::Ratio(k) = self.radius
            && !(k.is_finite() && k > 0.0)
        {
            return Err(PlanError::BadRadiusRatio(k));
        }
        self.limits.validate()
    }

    /// A step from `start` by `segment` with `geometry`, checked against the limits.
    pub(crate) fn step(
        &self,
        start: Pose,
        segment: Segment,
        geometry: PushGeometry,
    ) -> PlannedStep {
        let push = push_requirement(&segment, &start, &geometry);
        let theta = push.pushing_angle.abs();
        let in_band = match segment {
            Segment::Translation { .. } => true,
            Segment::Arc { sweep, .. } => {
                sweep == 0.0 || (theta >= self.limits.band.0 && theta <= self.limits.band.1)
            }
        };
        let poses = (0..=32).map(|k| segment.pose_at(&start, k as f64 / 32.0));
        let in_workspace = poses.clone().all(|pose| {
            self.limits
                .workspace
                .is_none_or(|w| w.contains(pose.position))
                && self
                    .limits
                    .contact_keep_out
                    .is_none_or(|k| !k.contains_strictly(pose.to_world(geometry.contact)))
        });
        PlannedStep {
            segment,
            start,
            end: segment.apply(&start),
            geometry,
            push,
            in_band,
            in_workspace,
        }
    }
}

/// Plans by `strategy` from `start` to `target`: every solution branch, feasible ones
/// first, then by the distance the locus centre travels.
pub fn plan(
    strategy: Strategy,
    start: &Pose,
    target: &Pose,
    request: &PlanRequest,
) -> Result<Vec<Plan>, PlanError> {
    request.validate(start, target)?;
    let mut plans = match strategy {
        Strategy::OneStep => one_step::plan(start, target, request)?,
        Strategy::Bisect => bisect::plan(start, target, request)?,
        Strategy::Tangent => tangent::plan(start, target, request)?,
        Strategy::Peg3 => peg3::plan(start, target, request)?,
        Strategy::MultiPush => multi_push::plan_for_request(start, target, request)?,
    };
    let tolerance = LOCUS_TOLERANCE * request.geometry.delta;
    plans.sort_by(|a, b| {
        (!a.is_feasible(tolerance))
            .cmp(&!b.is_feasible(tolerance))
            .then(a.locus_centre_travel().total_cmp(&b.locus_centre_travel()))
    });
    Ok(plans)
}

/// How far off the locus line (relative to δ) a centre may be and still count as on it.
pub const LOCUS_TOLERANCE: f64 = 1e-9;

/// A multi-step plan (§5.3) through `waypoints`: the best plan of each leg, joined.
pub fn plan_via(
    strategy: Strategy,
    start: &Pose,
    waypoints: &[Pose],
    target: &Pose,
    request: &PlanRequest,
) -> Result<Plan, PlanError> {
    let mut from = *start;
    let mut steps = Vec::new();
    let mut branches = Vec::new();
    for to in waypoints.iter().chain(std::iter::once(target)) {
        let best = plan(strategy, &from, to, request)?
            .into_iter()
            .next()
            .ok_or_else(|| PlanError::NoSolution {
                strategy: strategy.name(),
                why: "a leg has no solution".into(),
            })?;
        from = best.end();
        branches.push(best.branch.clone());
        steps.extend(best.steps);
    }
    Ok(Plan {
        strategy,
        start: *start,
        target: *target,
        steps,
        branch: branches.join(" + "),
    })
}
