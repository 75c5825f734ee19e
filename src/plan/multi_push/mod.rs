//! Multi-push plans for the in-grasp peg: sequences of up to three pushes at either end —
//! turns about centres on the pushed end's locus line, and axial pushes along its pure
//! translation line — from a start pose to a target pose, exact under the straight-line
//! locus model (thesis §2.3) with each end's push geometry held fixed in the peg frame.
//!
//! One end alone only pushes the peg further into the grasp from its side (a push never
//! pulls, §5.2.2): every pushable turn about its locus line carries the contact inward.
//! The other end pushes it back, and the two together control all three degrees of
//! freedom — planar pushing is small-time locally controllable only when the pusher can
//! push from more than one side (Lynch & Mason, "Stable pushing", 1996). Turning +a at one
//! end and −a at the other shifts the peg across its axis by about 2a(δ − b) with no net
//! turn; axial pushes move it along the axis.
//!
//! **Cost** (seconds): the contact's path over all pushes at the pushing speed, plus the
//! transits — a transit (one pusher retracts, the other approaches) each time the pushed end
//! changes, and before the first push if the pusher waits at the other end
//! ([`TransitModel`]).
//!
//! **Search** ([`search`]): every sequence of one to three pushes over both ends (no two
//! axial pushes in a row), the sweeps on grids summing to the target's rotation, each
//! sequence solved exactly for its unknowns (an affine map), candidates ranked by cost and
//! the cheapest whose every step passes the exact path checks taken.
//!
//! **Margin** ([`RobustMargin`]): with the margin on, the search checks the band, the pad
//! and the jaw tightened by it, so that a target it reaches from the estimated pose is
//! also reachable, with the nominal limits, from every pose within the estimator's error
//! bound (tests/plan_multi_push.rs proves it by perturbing the start and replanning).

pub mod search;
pub mod swept;

use search::{EndModel, Linear, MAX_PUSHES, PushKind, SearchLimits, SweepGrid};

use super::{
    Plan, PlanError, PlanLimits, PlanRequest, PlannedStep, RadiusRule, Segment, Strategy, Workspace,
};
use crate::geometry::pad::pad_side;
use crate::geometry::{Pose, Vec2, wrap_angle};
use crate::mechanics::PushGeometry;
use crate::world::WorldError;
use crate::world::peg::{InGraspPeg, PegEnd};

/// How the rig changes the pushed end between pushes.
///
/// The rig has a pusher at each end (one prismatic–revolute arm cannot push both ends:
/// docs/arm.md). A transit: the pusher in contact backs off `retract_mm` along its push
/// and parks there; the other travels from where it parked to its approach point,
/// `retract_mm` behind its end's contact along that end's push, and approaches the end;
/// all at `speed_mm_s`, plus `overhead_s` to settle. The planner counts the retract and
/// the approach (the idle pusher's travel is the distance its end moved since it parked,
/// a few mm, and is left out), so every transit takes the same time:
/// 2 · `retract_mm` / `speed_mm_s` + `overhead_s` (2.2 s by default).
///
/// The park distance keeps the idle pusher clear of its end while the other end pushes
/// the peg toward it: the pad lets a push carry the peg at most ≈ 7.2 mm along its axis
/// (docs/planning.md's axial room), so 12 mm leaves it ≥ 4.8 mm clear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransitModel {
    pub retract_mm: f64,
    pub speed_mm_s: f64,
    pub overhead_s: f64,
}

impl Default for TransitModel {
    fn default() -> Self {
        Self {
            retract_mm: 12.0,
            speed_mm_s: 20.0,
            overhead_s: 1.0,
        }
    }
}

impl TransitModel {
    /// The time (s) of one transit.
    pub fn duration_s(&self) -> f64 {
        2.0 * self.retract_mm / self.speed_mm_s + self.overhead_s
    }
}

/// The estimator's error bound the plans are made robust to, and what it costs the limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustMargin {
    /// Error of the peg's centre (mm).
    pub position_mm: f64,
    /// Error of the peg's orientation (rad).
    pub angle_rad: f64,
    /// How much the band is narrowed at each side (rad).
    pub band_rad: f64,
}

impl Default for RobustMargin {
    /// 0.5 mm and 1°: above the tactile estimator's worst errors on the clean and noisy
    /// frames of docs/tactile.md; the band loses 2° at each side.
    fn default() -> Self {
        let deg = std::f64::consts::PI / 180.0;
        Self {
            position_mm: 0.5,
            angle_rad: 1.0 * deg,
            band_rad: 2.0 * deg,
        }
    }
}

impl RobustMargin {
    /// The limits tightened by the margin: the band narrowed by `band_rad` at each side,
    /// the workspace shrunk by the position error, and the keep-out box grown by the
    /// position error plus the angle error times `lever`, the contacts' largest distance
    /// from the peg's centre (how far a contact moves when the orientation is off).
    pub fn tighten(&self, limits: &PlanLimits, lever: f64) -> PlanLimits {
        let grow = |w: Workspace, by: f64| Workspace {
            min: w.min - Vec2::new(by, by),
            max: w.max + Vec2::new(by, by),
        };
        PlanLimits {
            band: (limits.band.0 + self.band_rad, limits.band.1 - self.band_rad),
            workspace: limits.workspace.map(|w| grow(w, -self.position_mm)),
            contact_keep_out: limits
                .contact_keep_out
                .map(|k| grow(k, self.position_mm + self.angle_rad * lever)),
        }
    }
}

/// Settings of the multi-push planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultiPushConfig {
    /// The pushing speed V0 (mm/s) that turns the contact's path into time.
    pub push_speed_mm_s: f64,
    pub transit: TransitModel,
    pub grid: SweepGrid,
    /// The end the pusher waits at before the first push (a transit if the plan starts at
    /// the other); `None`: no transit before the first push.
    pub initial_end: Option<PegEnd>,
    /// Plan against the limits tightened by this margin (`None`: the nominal limits).
    pub margin: Option<RobustMargin>,
}

impl Default for MultiPushConfig {
    fn default() -> Self {
        Self {
            push_speed_mm_s: 5.0,
            transit: TransitModel::default(),
            grid: SweepGrid::default(),
            initial_end: Some(PegEnd::Minus),
            margin: Some(RobustMargin::default()),
        }
    }
}

/// What the multi-push planner is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultiPushRequest {
    /// The push geometry of the −x end, or `None` if it cannot be pushed.
    pub minus: Option<PushGeometry>,
    /// The push geometry of the +x end, or `None`.
    pub plus: Option<PushGeometry>,
    /// The nominal limits: band, workspace of the peg's centre, keep-out box of the
    /// pushed contact.
    pub limits: PlanLimits,
    pub config: MultiPushConfig,
}

impl MultiPushRequest {
    /// The request for `peg` at `pose` as the sequencer makes it ([`plan_request`] of
    /// runtime/reorient.rs): each protruding end's push geometry over `band`, the pad as
    /// the workspace of the peg's centre, the pad grown by `grasp_margin` (mm) as the jaw
    /// where the pushed end must never be. An end on the pad at `pose` gets no geometry
    /// (it cannot be pushed from there).
    ///
    /// [`plan_request`]: crate::plan::sequencer::plan_request
    pub fn for_peg(
        peg: &InGraspPeg,
        pose: &Pose,
        band: (f64, f64),
        grasp_margin: f64,
        config: MultiPushConfig,
    ) -> Result<Self, PlanError> {
        check_pose("start", pose)?;
        if !(grasp_margin.is_finite() && grasp_margin >= 0.0) {
            return Err(PlanError::BadConfig(format!(
                "grasp margin must be finite and ≥ 0 mm, got {grasp_margin}"
            )));
        }
        let geometry = |end| match peg.push_geometry_of(end, pose, band, None) {
            Ok(g) => Ok(Some(g)),
            Err(WorldError::PusherInGrasp) => Ok(None),
            Err(WorldError::OffSupport) => Err(PlanError::BadGeometry(
                "the peg at the start pose is not on the pad".into(),
            )),
            Err(e) => Err(PlanError::BadGeometry(e.to_string())),
        };
        let (minus, plus) = (geometry(PegEnd::Minus)?, geometry(PegEnd::Plus)?);
        let side = pad_side();
        let pad = Workspace {
            min: Vec2::new(0.0, 0.0),
            max: Vec2::new(side, side),
        };
        let m = grasp_margin;
        let jaw = Workspace {
            min: pad.min - Vec2::new(m, m),
            max: pad.max + Vec2::new(m, m),
        };
        Ok(Self {
            minus,
            plus,
            limits: PlanLimits {
                band,
                workspace: Some(pad),
                contact_keep_out: Some(jaw),
            },
            config,
        })
    }

    /// The ends with a geometry.
    pub fn ends(&self) -> Vec<(PegEnd, PushGeometry)> {
        [(PegEnd::Minus, self.minus), (PegEnd::Plus, self.plus)]
            .into_iter()
            .filter_map(|(e, g)| g.map(|g| (e, g)))
            .collect()
    }

    pub(crate) fn validate(&self) -> Result<(), PlanError> {
        let ends = self.ends();
        if ends.is_empty() {
            return Err(PlanError::BadGeometry(
                "neither end protrudes beyond the pad: nothing to push".into(),
            ));
        }
        for (end, g) in &ends {
            let finite = g.contact.iter().all(|v| v.is_finite())
                && g.ptl_angle.is_finite()
                && g.cop_distance.is_finite()
                && g.delta.is_finite();
            if !finite || g.delta <= 0.0 || g.cop_distance <= 0.0 {
                return Err(PlanError::BadGeometry(format!(
                    "{}: δ and b must be finite and positive, got δ = {}, b = {}",
                    end.name(),
                    g.delta,
                    g.cop_distance
                )));
            }
        }
        self.limits.validate()?;
        let c = &self.config;
        let t = &c.transit;
        let positive = [c.push_speed_mm_s, t.speed_mm_s];
        let non_negative = [t.retract_mm, t.overhead_s];
        if !positive.iter().all(|v| v.is_finite() && *v > 0.0)
            || !non_negative.iter().all(|v| v.is_finite() && *v >= 0.0)
        {
            return Err(PlanError::BadConfig(format!(
                "speeds must be positive, retract and overhead ≥ 0: {c:?}"
            )));
        }
        let g = &c.grid;
        let steps = [g.pair_step, g.triple_step, g.mixed_step, g.max_sweep];
        let steps_ok = steps.iter().all(|v| v.is_finite() && *v > 0.0);
        let min_ok = g.min_sweep.is_finite() && g.min_sweep >= 0.0;
        if !(steps_ok && min_ok && (1..=MAX_PUSHES).contains(&g.max_pushes)) {
            return Err(PlanError::BadConfig(format!(
                "sweep grid steps must be positive and 1 ≤ max pushes ≤ {MAX_PUSHES}: {g:?}"
            )));
        }
        if let Some(m) = &c.margin {
            let ok = [m.position_mm, m.angle_rad, m.band_rad]
                .iter()
                .all(|v| v.is_finite() && *v >= 0.0);
            let tight = m.tighten(&self.limits, self.lever());
            if !ok || tight.validate().is_err() {
                return Err(PlanError::BadConfig(format!(
                    "the robust margin {m:?} must be ≥ 0 and leave a band and boxes"
                )));
            }
        }
        Ok(())
    }

    /// The contacts' largest distance from the peg's centre.
    fn lever(&self) -> f64 {
        self.ends()
            .iter()
            .map(|(_, g)| g.contact.norm())
            .fold(0.0, f64::max)
    }

    /// The limits the search checks: nominal, or tightened by the margin.
    pub fn search_limits(&self) -> PlanLimits {
        match &self.config.margin {
            Some(m) => m.tighten(&self.limits, self.lever()),
            None => self.limits,
        }
    }

    /// The end models under the search's band.
    pub fn end_models(&self) -> Vec<EndModel> {
        let band = self.search_limits().band;
        self.ends()
            .into_iter()
            .map(|(e, g)| EndModel::new(e, g, band))
            .collect()
    }

    /// The boxes the search checks (the search's limits without the band).
    pub fn search_limits_boxes(&self) -> SearchLimits {
        let l = self.search_limits();
        SearchLimits {
            workspace: l.workspace,
            keep_out: l.contact_keep_out,
            max_axial: 2.0 * pad_side(),
        }
    }

    /// The time (s) of one transit between the ends (the same for every transit, see
    /// [`TransitModel`]); `None` with fewer than two ends.
    pub fn transit_time(&self) -> Option<f64> {
        let (minus, plus) = (self.minus?, self.plus?);
        Some(self.transit_between(&minus, &plus).1)
    }

    /// Where the pusher leaving `from` parks and where the one arriving at `to` starts
    /// its approach (peg frame), and the time of the transit.
    fn transit_between(&self, from: &PushGeometry, to: &PushGeometry) -> ((Vec2, Vec2), f64) {
        let t = &self.config.transit;
        let approach = |g: &PushGeometry| g.contact - g.ptl() * t.retract_mm;
        ((approach(from), approach(to)), t.duration_s())
    }
}

/// A move of the pusher from one end to the other, between pushes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transit {
    pub from: PegEnd,
    pub to: PegEnd,
    /// The peg's pose during the transit.
    pub at: Pose,
    /// Where the leaving pusher parks and where the arriving one starts its approach (pad
    /// frame): `retract_mm` behind each end's contact along its push.
    pub from_point: Vec2,
    pub to_point: Vec2,
    pub duration_s: f64,
}

/// One push of a multi-push plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultiPushStep {
    /// The end this step pushes.
    pub end: PegEnd,
    /// The transit that brings the pusher to this end first, if it was elsewhere.
    pub transit_before: Option<Transit>,
    /// The motion, its push and its checks against the nominal limits.
    pub step: PlannedStep,
    /// The contact's path (mm).
    pub contact_path_mm: f64,
}

/// What a plan costs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PlanCost {
    pub push_length_mm: f64,
    pub push_time_s: f64,
    pub transit_time_s: f64,
    pub transits: usize,
    /// push_time_s + transit_time_s.
    pub total_s: f64,
}

/// A multi-push plan.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiPushPlan {
    pub start: Pose,
    pub target: Pose,
    pub steps: Vec<MultiPushStep>,
    pub cost: PlanCost,
    /// Whether the search used the limits tightened by the robust margin.
    pub robust: bool,
    /// The sequence, e.g. "arc −x, arc +x".
    pub label: String,
}

impl MultiPushPlan {
    /// As a [`Plan`] of [`Strategy::MultiPush`] (the steps without the transits; each
    /// step's `geometry.contact` is its end's contact).
    pub fn to_plan(&self) -> Plan {
        Plan {
            strategy: Strategy::MultiPush,
            start: self.start,
            target: self.target,
            steps: self.steps.iter().map(|s| s.step).collect(),
            branch: self.label.clone(),
        }
    }

    /// Where the steps end.
    pub fn end(&self) -> Pose {
        self.steps.last().map_or(self.start, |s| s.step.end)
    }

    pub fn transits(&self) -> impl Iterator<Item = &Transit> {
        self.steps.iter().filter_map(|s| s.transit_before.as_ref())
    }
}

/// The end a step of a peg plan pushes: the sign of its contact's x in the peg frame.
pub fn pushed_end(step: &PlannedStep) -> PegEnd {
    if step.geometry.contact.x > 0.0 {
        PegEnd::Plus
    } else {
        PegEnd::Minus
    }
}

fn check_pose(what: &'static str, p: &Pose) -> Result<(), PlanError> {
    if p.position.iter().all(|v| v.is_finite()) && p.angle.is_finite() {
        Ok(())
    } else {
        Err(PlanError::NonFinitePose(what))
    }
}

/// A candidate of the search: a sequence (its index in [`Candidates::linears`]) with its
/// unknowns, and its cost. Small, so that sorting thousands of them moves little.
pub(crate) struct Candidate {
    pub linear: usize,
    pub u: [f64; MAX_PUSHES],
    pub cost: f64,
}

/// The search's candidates and the sequences they index.
pub(crate) struct Candidates {
    pub linears: Vec<Linear>,
    pub found: Vec<Candidate>,
}

/// The transits a sequence makes and their total time.
fn transit_count(request: &MultiPushRequest, linear: &Linear) -> usize {
    let mut at = request.config.initial_end;
    let mut count = 0;
    for push in &linear.pushes[..linear.n] {
        if at.is_some_and(|e| e != push.end) {
            count += 1;
        }
        at = Some(push.end);
    }
    count
}

/// Every candidate from `start` to `target` that solves exactly with its unknowns in
/// their intervals (not yet path-checked), with its cost.
pub(crate) fn candidates(
    start: &Pose,
    target: &Pose,
    request: &MultiPushRequest,
    grid: &SweepGrid,
) -> Candidates {
    let models = request.end_models();
    let ends: Vec<PegEnd> = models.iter().map(|m| m.end).collect();
    let limits = request.search_limits_boxes();
    let transit = request.transit_time().unwrap_or(0.0);
    let v0 = request.config.push_speed_mm_s;
    let turn = wrap_angle(target.angle - start.angle);
    let (mut linears, mut found) = (Vec::new(), Vec::new());
    let mut solutions = Vec::new();
    search::sequences(&ends, turn, grid, |specs| {
        let Some(linear) = Linear::new(start, specs, &models, &limits) else {
            return;
        };
        linear.solutions(target.position, true, &mut solutions);
        if solutions.is_empty() {
            return;
        }
        let transits = transit_count(request, &linear) as f64 * transit;
        for u in &solutions {
            let length: f64 = (0..linear.n).map(|k| linear.push_length(k, u[k])).sum();
            found.push(Candidate {
                linear: linears.len(),
                u: *u,
                cost: length / v0 + transits,
            });
        }
        linears.push(linear);
    });
    Candidates { linears, found }
}

/// The cheapest multi-push plan from `start` to `target` (see the module's text for the
/// cost, the search and the margin).
pub fn plan(
    start: &Pose,
    target: &Pose,
    request: &MultiPushRequest,
) -> Result<MultiPushPlan, PlanError> {
    check_pose("start", start)?;
    check_pose("target", target)?;
    request.validate()?;
    let limits = request.search_limits_boxes();
    let Candidates { linears, mut found } =
        candidates(start, target, request, &request.config.grid);
    found.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    let n = found.len();
    let best = found
        .into_iter()
        .find(|c| linears[c.linear].path_ok(start, &c.u, &limits))
        .ok_or_else(|| PlanError::NoSolution {
            strategy: Strategy::MultiPush.name(),
            why: if n == 0 {
                "no sequence of up to three pushes reaches the target with every push in the \
                 band and pushing, never pulling"
                    .into()
            } else {
                format!(
                    "each of the {n} sequences of up to three pushes that reach the target in \
                     the band carries the peg's centre off the pad or a pushed end into the \
                     jaw{}",
                    if request.config.margin.is_some() {
                        " (limits tightened by the robust margin)"
                    } else {
                        ""
                    }
                )
            },
        })?;
    Ok(build(
        start,
        target,
        request,
        &linears[best.linear],
        &best.u,
    ))
}

/// The plan of a candidate: the segments and their poses by composition, each step checked
/// against the nominal limits.
fn build(
    start: &Pose,
    target: &Pose,
    request: &MultiPushRequest,
    lin: &Linear,
    u: &[f64; MAX_PUSHES],
) -> MultiPushPlan {
    let mut pose = *start;
    let mut at = request.config.initial_end;
    let mut steps = Vec::with_capacity(lin.n);
    let mut labels = Vec::new();
    let (mut length, mut transit_time, mut transits) = (0.0, 0.0, 0);
    for (k, &uk) in u.iter().enumerate().take(lin.n) {
        let push = lin.pushes[k];
        let g = lin.geometry[k];
        let segment = match push.kind {
            PushKind::Arc { sweep } => Segment::Arc {
                centre: lin.centre(k, &pose, uk),
                sweep,
            },
            PushKind::Axial => Segment::Translation {
                offset: pose.direction_to_world(g.ptl()) * uk,
            },
        };
        let transit_before = match at {
            Some(from) if from != push.end => {
                let from_g = request
                    .ends()
                    .into_iter()
                    .find(|(e, _)| *e == from)
                    .map_or(g, |(_, g)| g);
                let ((a, b), duration) = request.transit_between(&from_g, &g);
                transits += 1;
                transit_time += duration;
                Some(Transit {
                    from,
                    to: push.end,
                    at: pose,
                    from_point: pose.to_world(a),
                    to_point: pose.to_world(b),
                    duration_s: duration,
                })
            }
            _ => None,
        };
        at = Some(push.end);
        let nominal = PlanRequest {
            geometry: g,
            far_contact: None,
            far_geometry: None,
            limits: request.limits,
            radius: RadiusRule::Ratio(1.0),
        };
        let step = nominal.step(pose, segment, g);
        let path = lin.push_length(k, uk);
        length += path;
        labels.push(format!(
            "{} {}",
            match push.kind {
                PushKind::Arc { .. } => "arc",
                PushKind::Axial => "axial",
            },
            push.end.name()
        ));
        steps.push(MultiPushStep {
            end: push.end,
            transit_before,
            step,
            contact_path_mm: path,
        });
        pose = step.end;
    }
    let push_time = length / request.config.push_speed_mm_s;
    MultiPushPlan {
        start: *start,
        target: *target,
        steps,
        cost: PlanCost {
            push_length_mm: length,
            push_time_s: push_time,
            transit_time_s: transit_time,
            transits,
            total_s: push_time + transit_time,
        },
        robust: request.config.margin.is_some(),
        label: labels.join(", "),
    }
}

/// [`Strategy::MultiPush`] through [`super::plan`]: the request's geometry is the −x end's,
/// its `far_geometry` the +x end's; the default settings.
pub(crate) fn plan_for_request(
    start: &Pose,
    target: &Pose,
    request: &PlanRequest,
) -> Result<Vec<Plan>, PlanError> {
    let mp = MultiPushRequest {
        minus: Some(request.geometry),
        plus: request.far_geometry,
        limits: request.limits,
        config: MultiPushConfig::default(),
    };
    Ok(vec![plan(start, target, &mp)?.to_plan()])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn peg_request(margin: Option<RobustMargin>) -> (MultiPushRequest, Pose) {
        let side = pad_side();
        let start = Pose::new(0.5 * side, 0.5 * side, 0.0);
        let config = MultiPushConfig {
            margin,
            ..MultiPushConfig::default()
        };
        let band = (2f64.to_radians(), 80f64.to_radians());
        let req = MultiPushRequest::for_peg(&InGraspPeg::default(), &start, band, 3.0, config)
            .expect("the centred peg has both push geometries");
        (req, start)
    }

    #[test]
    fn both_ends_of_the_centred_peg_mirror_each_other() {
        let (req, _) = peg_request(None);
        let (m, p) = (req.minus.unwrap(), req.plus.unwrap());
        assert!((m.contact.x + p.contact.x).abs() < 1e-12);
        assert!(
            (m.delta - p.delta).abs() < 1e-6 * m.delta,
            "{} {}",
            m.delta,
            p.delta
        );
        assert!((m.cop_distance - p.cop_distance).abs() < 1e-9);
        assert!((wrap_angle(p.ptl_angle - m.ptl_angle).abs() - std::f64::consts::PI).abs() < 1e-9);
    }

    #[test]
    fn a_pure_sideways_shift_uses_both_ends() {
        let (req, start) = peg_request(Some(RobustMargin::default()));
        let target = start.translated(Vec2::new(0.0, 2.0));
        let plan = plan(&start, &target, &req).expect("a 2 mm sideways shift is reachable");
        let ends: Vec<PegEnd> = plan.steps.iter().map(|s| s.end).collect();
        assert!(
            ends.contains(&PegEnd::Minus) && ends.contains(&PegEnd::Plus),
            "{ends:?}"
        );
        let (dp, da) = plan.end().error_to(&target);
        assert!(dp < 1e-9 && da.abs() < 1e-12, "{dp} {da}");
        assert!(plan.to_plan().is_feasible(1e-9));
        assert_eq!(plan.transits().count(), plan.cost.transits);
    }

    #[test]
    fn pulling_the_peg_out_needs_the_other_end() {
        // 2 mm along −x: pushing the −x end only carries the peg along +x.
        let (req, start) = peg_request(None);
        let target = start.translated(Vec2::new(-2.0, 0.0));
        let plan = plan(&start, &target, &req).expect("reachable by an axial push at +x");
        assert!(plan.steps.iter().all(|s| s.end == PegEnd::Plus));
        let only_minus = MultiPushRequest { plus: None, ..req };
        assert!(super::plan(&start, &target, &only_minus).is_err());
    }
}
