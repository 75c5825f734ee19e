//! The reorientation sequencer: plans the pushes to the target (thesis ch. 5, and
//! [`crate::plan::multi_push`] at either end), tracks each with the curvilinear push law
//! (eqs. 6.5–6.7 plus the integral term), and replans from where the peg is seen to be
//! (§7.2). It turns an observation of the peg into a push — which end, which direction,
//! how fast; it knows nothing of threads or devices, and leaves the move between the ends
//! (the transit) to the rig.
//!
//! **Multi-push** (the default): a plan from the estimated pose, robust to the estimator's
//! error bound ([`crate::plan::multi_push::RobustMargin`]); after each push, and whenever
//! the tracking error |d| leaves [`ReorientConfig::replan_bound_mm`], a new plan from the
//! estimate. A replan that finds nothing robust tries the nominal limits, and failing that
//! the rest of the plan in force is kept: a target the planner called reachable at the
//! start is never dropped with "no plan" while the plan made for it still has pushes. The
//! run is finished when the estimate is within the tolerances at the end of a plan.
//!
//! **The thesis's strategies** (tangent arcs, bisection, one step, the peg's 3 steps) push
//! the −x end only, replan after the plan's last arc, and finish as soon as the estimate
//! is within the tolerances.

use nalgebra::Complex;

use crate::control::placement::place_plant_poles;
use crate::control::{Command, ControlError, Gains, PushLaw};
use crate::estimate::{PathReference, PathState, PegObservation, path_state};
use crate::geometry::Pose;
use crate::geometry::pad::pad_side;
use crate::geometry::{Vec2, unit};
use crate::mechanics::PushGeometry;
use crate::plan::multi_push::{self, MultiPushConfig, MultiPushRequest, pushed_end};
use crate::plan::{
    Plan, PlanError, PlanLimits, PlanRequest, RadiusRule, Strategy, Workspace, plan,
};
use crate::plant::{Plant, PlantError, PlantState};
use crate::world::WorldError;
use crate::world::peg::{InGraspPeg, PegEnd};

/// How the sequencer picks its gains for each segment.
#[derive(Debug, Clone, PartialEq)]
pub enum GainDesign {
    /// Fixed gains (k_φ, k_d, k_i) for every segment.
    Fixed(Gains),
    /// Closed-loop poles (1/s), placed for each segment's V0, δ and ρ (Ackermann).
    Poles(Vec<Complex<f64>>),
}

/// Settings of the sequencer.
#[derive(Debug, Clone, PartialEq)]
pub struct ReorientConfig {
    pub strategy: Strategy,
    /// Pushing speed V0 (mm/s).
    pub v0: f64,
    /// Input saturation (rad) and the band of pushing angles the planner may use.
    ///
    /// The peg's defaults differ from the table testbed's ±30° (§§4.5, 6.5, whose flange
    /// contact set the limit, §3.2.1): the peg protrudes only 10.2 mm from the pad and the
    /// pusher cannot enter the grasp, so a turn by α about a locus centre at R = δ/sin θ
    /// advances the end by about R α cos θ (eq. 2.20) and within ±30° the pad allows ~7°
    /// (docs/runtime.md). The saturation is contact-aware instead: at θ = 85° the V-notch
    /// still moves into the end at V0 cos 85° ≈ 0.09 V0 and the force it must exert lies
    /// 41–49° off the peg's axis (exact mechanics, docs/runtime.md), inside a 90° notch's
    /// flanks plus friction; at 88° it is 64–69° off and at 90° straight across. The
    /// band's top, 80°, keeps 5° of the input for the feedback on every planned arc, and
    /// stays where the straight-line locus still holds the exact centres within ~1 mm.
    pub saturation: f64,
    pub band: (f64, f64),
    pub radius: RadiusRule,
    pub gains: GainDesign,
    /// Replans allowed after the plan's last arc before giving up.
    pub max_replans: usize,
    /// How far (mm) a planned centre may lie off the locus line and still be tracked: the
    /// plan starts from an observed pose, and the feedback absorbs the difference.
    pub locus_tolerance: f64,
    /// Stop when within these of the target (mm, rad).
    pub position_tolerance: f64,
    pub angle_tolerance: f64,
    /// How far (mm) outside the jaw a planned contact path must stay. The tracked path
    /// deviates from the plan (sensing, the servo's counts, the straight-line locus), and
    /// each replan can only push the peg further in (a push never pulls, §5.2.2), so a
    /// plan grazing the pad's edge ends with the pusher in the grasp. Measured on the
    /// seeded campaign with the stop at 1 mm/1° (docs/runtime.md): margin 0 → 10/20
    /// reached, 0.5 → 13/20, 1 → 13/20, 2 → 18/20, 3 → 20/20.
    pub grasp_margin: f64,
    /// Multi-push: replan when the contact is further than this (mm) off the tracked path.
    /// 1 mm: twice the robust margin's 0.5 mm, so a plan made from a pose within the
    /// margin is not dropped for the feedback's own transient.
    pub replan_bound_mm: f64,
    /// Multi-push: after a push, the rest of the plan is kept when, re-anchored at the
    /// estimated pose, it ends this close to the target (mm, rad); else a new plan. A new
    /// plan after every push would never end: from a pose a few µm off a plan's, the
    /// two-push sequences that finish it rarely solve on the sweep grid, so the cheapest
    /// new plan has three pushes again, and the loop takes one push of each new plan
    /// without ever finishing. Half the stopping tolerances: the error left for the
    /// feedback.
    pub keep_plan_within: (f64, f64),
    /// The multi-push planner's settings (its pushing speed is [`Self::v0`]; its first
    /// end, the end the pusher is at).
    pub multi_push: MultiPushConfig,
}

impl Default for ReorientConfig {
    fn default() -> Self {
        Self {
            strategy: Strategy::MultiPush,
            v0: 5.0,
            saturation: 85f64.to_radians(),
            band: (2f64.to_radians(), 80f64.to_radians()),
            // Equal radii rarely keep both arcs in the band and the end off the pad.
            radius: RadiusRule::ShortestFeasible,
            // The thesis's curvilinear simulations 1 and 4 (§6.4).
            gains: GainDesign::Fixed(Gains {
                k_phi: -10.0,
                k_d: -0.1,
                k_i: Some(-0.001),
            }),
            max_replans: 12,
            locus_tolerance: 1.0,
            // 0.1 below issue 8's 1 mm and 1°: the smooth stop after the check carries the
            // peg on by the stopping distance (V0²/2a ≈ 0.06 mm at 200 mm/s²).
            position_tolerance: 0.9,
            angle_tolerance: 0.9f64.to_radians(),
            grasp_margin: 3.0,
            replan_bound_mm: 1.0,
            keep_plan_within: (0.45, 0.45f64.to_radians()),
            multi_push: MultiPushConfig::default(),
        }
    }
}

/// Why the sequencer cannot plan or track a push. The loop stops with its text
/// ([`Decision::NoPlan`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SequencerError {
    /// The peg's push geometry at the pose (off the pad, the pusher in the grasp, …).
    #[error("push geometry: {0}")]
    Geometry(WorldError),
    /// The multi-push planner refused or found nothing.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The thesis's strategies found plans, none feasible.
    #[error("no {strategy} plan stays within |θ| ≤ {band_deg:.0}° and on the pad")]
    NoFeasiblePlan {
        strategy: &'static str,
        band_deg: f64,
    },
    #[error("grasp margin must be finite and ≥ 0 mm, got {0}")]
    BadGraspMargin(f64),
    /// The plant of a segment (V0, δ or ρ out of range).
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// The gains, the pole placement or the saturation of the push law.
    #[error(transparent)]
    Control(#[from] ControlError),
}

/// The plan request the sequencer makes for the peg at `pose`: its push geometry, the band,
/// the pad as the workspace of the peg's centre, and the pad grown by
/// [`ReorientConfig::grasp_margin`] as where the pushed end must never be.
pub fn plan_request(
    config: &ReorientConfig,
    peg: &InGraspPeg,
    pose: &Pose,
) -> Result<PlanRequest, SequencerError> {
    let geometry: PushGeometry = peg
        .push_geometry(pose, config.band, None)
        .map_err(SequencerError::Geometry)?;
    Ok(PlanRequest {
        geometry,
        far_contact: None,
        far_geometry: None,
        limits: peg_limits(config)?,
        radius: config.radius,
    })
}

/// The limits every step of the sequencer's plans keeps: the band, the pad as the
/// workspace of the peg's centre, and the pad grown by [`ReorientConfig::grasp_margin`]
/// as where the pushed end must never be.
pub fn peg_limits(config: &ReorientConfig) -> Result<PlanLimits, SequencerError> {
    let side = pad_side();
    let pad = Workspace {
        min: Vec2::new(0.0, 0.0),
        max: Vec2::new(side, side),
    };
    let m = config.grasp_margin;
    if !(m.is_finite() && m >= 0.0) {
        return Err(SequencerError::BadGraspMargin(m));
    }
    let jaw = Workspace {
        min: pad.min - Vec2::new(m, m),
        max: pad.max + Vec2::new(m, m),
    };
    Ok(PlanLimits {
        band: config.band,
        workspace: Some(pad),
        contact_keep_out: Some(jaw),
    })
}

/// The steps of `plan` from `first` on, re-anchored at `pose`: the same motions (each
/// arc's centre and sweep, each translation, fixed in the pad frame) from where the peg
/// is, each step checked again against `limits`; `None` with no step left.
pub fn rest_of_plan(plan: &Plan, first: usize, pose: &Pose, limits: &PlanLimits) -> Option<Plan> {
    let mut at = *pose;
    let steps: Vec<_> = plan
        .steps
        .get(first..)?
        .iter()
        .map(|step| {
            let request = PlanRequest {
                geometry: step.geometry,
                far_contact: None,
                far_geometry: None,
                limits: *limits,
                radius: RadiusRule::Ratio(1.0),
            };
            let next = request.step(at, step.segment, step.geometry);
            at = next.end;
            next
        })
        .collect();
    (!steps.is_empty()).then(|| Plan {
        start: *pose,
        steps,
        ..plan.clone()
    })
}

/// The plan the sequencer tracks from `pose` to `target`: the first feasible plan of the
/// configured strategy (every step pushable, in the band, on the locus within
/// [`ReorientConfig::locus_tolerance`], the peg on the pad and the end off the jaw), or
/// why there is none.
pub fn feasible_plan(
    config: &ReorientConfig,
    peg: &InGraspPeg,
    pose: &Pose,
    target: &Pose,
) -> Result<Plan, SequencerError> {
    if config.strategy == Strategy::MultiPush {
        return multi_push_plan(config, peg, pose, target, PegEnd::Minus, true);
    }
    let request = plan_request(config, peg, pose)?;
    feasible_plan_for(config, &request, pose, target)
}

/// The multi-push plan from `pose` to `target` with the pusher at `end`: with the robust
/// margin of the settings when `robust`, else with the nominal limits.
pub fn multi_push_plan(
    config: &ReorientConfig,
    peg: &InGraspPeg,
    pose: &Pose,
    target: &Pose,
    end: PegEnd,
    robust: bool,
) -> Result<Plan, SequencerError> {
    let mut settings = MultiPushConfig {
        push_speed_mm_s: config.v0,
        initial_end: Some(end),
        ..config.multi_push
    };
    if !robust {
        settings.margin = None;
    }
    let request = MultiPushRequest::for_peg(peg, pose, config.band, config.grasp_margin, settings)?;
    Ok(multi_push::plan(pose, target, &request)?.to_plan())
}

/// As [`feasible_plan`] with the request already made (it depends on `pose` only: the
/// push geometry's locus fit is the costly part).
pub fn feasible_plan_for(
    config: &ReorientConfig,
    request: &PlanRequest,
    pose: &Pose,
    target: &Pose,
) -> Result<Plan, SequencerError> {
    let plans = plan(config.strategy, pose, target, request)?;
    plans
        .into_iter()
        .find(|p| p.is_feasible(config.locus_tolerance))
        .ok_or(SequencerError::NoFeasiblePlan {
            strategy: config.strategy.name(),
            band_deg: config.band.1.to_degrees(),
        })
}

/// The sequencer's output for one control cycle.
#[derive(Debug, Clone, PartialEq)]
pub enum Decision {
    /// Push `end` along `direction` (unit, pad frame) at `speed`.
    Push {
        end: PegEnd,
        direction: Vec2,
        speed: f64,
        state: PathState,
        command: Command,
        /// The integral state h (mm·s).
        h: f64,
        segment: usize,
        segments: usize,
    },
    /// At the target within the tolerances.
    Finished {
        position_error: f64,
        angle_error: f64,
    },
    /// No plan reaches the target within the limits.
    NoPlan(String),
}

/// A push that ended: where its plan put the peg and where the loop saw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushOutcome {
    pub end: PegEnd,
    /// Whether it was a turn (an arc) or a push along the pure translation line.
    pub arc: bool,
    /// The plan's end pose of the push.
    pub predicted: Pose,
    /// The estimated pose when it ended.
    pub estimated: Pose,
    /// Ended before its end: the contact left the replan bound.
    pub cut_short: bool,
}

struct Tracking {
    plan: Plan,
    index: usize,
    path: PathReference,
    law: PushLaw,
    h: f64,
    /// Whether a replan was tried for leaving the bound on this segment (once per segment).
    replanned_off_path: bool,
}

/// The sequencer.
pub struct Reorienter {
    config: ReorientConfig,
    peg: InGraspPeg,
    target: Pose,
    tracking: Option<Tracking>,
    replans: usize,
    /// The end the pusher is at: the end of the last push decided (the −x end at first).
    end: PegEnd,
    /// The pushes that ended since the target was set.
    outcomes: Vec<PushOutcome>,
}

impl Reorienter {
    pub fn new(config: ReorientConfig, peg: InGraspPeg, target: Pose) -> Self {
        Self {
            config,
            peg,
            target,
            tracking: None,
            replans: 0,
            end: PegEnd::Minus,
            outcomes: Vec::new(),
        }
    }

    /// The pushes that ended since the target was set, in order.
    pub fn outcomes(&self) -> &[PushOutcome] {
        &self.outcomes
    }

    /// Note that the segment being tracked ended with the peg seen at `seen`.
    fn note_outcome(&mut self, seen: &Pose, cut_short: bool) {
        if let Some(t) = &self.tracking {
            let step = &t.plan.steps[t.index];
            self.outcomes.push(PushOutcome {
                end: pushed_end(step),
                arc: matches!(step.segment, crate::plan::Segment::Arc { .. }),
                predicted: step.end,
                estimated: *seen,
                cut_short,
            });
        }
    }

    /// The end the pusher is at (the end of the last push decided).
    pub fn end(&self) -> PegEnd {
        self.end
    }

    /// Plans made since the target was set, beyond the first.
    pub fn replans(&self) -> usize {
        self.replans
    }

    /// The target pose.
    pub fn target(&self) -> Pose {
        self.target
    }

    /// The current plan and the index of the segment being tracked.
    pub fn current_plan(&self) -> Option<(&Plan, usize)> {
        self.tracking.as_ref().map(|t| (&t.plan, t.index))
    }

    /// Set a new target (the next plan starts from wherever the peg is).
    pub fn set_target(&mut self, target: Pose) {
        self.target = target;
        self.forget_plan();
    }

    /// Plan by `strategy` from now on (the next plan starts from wherever the peg is).
    pub fn set_strategy(&mut self, strategy: Strategy) {
        self.config.strategy = strategy;
        self.forget_plan();
    }

    /// Track with fixed `gains` from now on: the segment being tracked keeps its place
    /// and its integral state.
    pub fn set_gains(&mut self, gains: Gains) -> Result<(), SequencerError> {
        // The same checks as gains given on the command line: each finite.
        let values: Vec<f64> = gains.row().iter().copied().collect();
        Gains::from_slice(&values)?;
        self.config.gains = GainDesign::Fixed(gains);
        if let Some(t) = self.tracking.take() {
            let h = t.h;
            let mut tracking = self.track(t.plan, t.index)?;
            tracking.h = h;
            self.tracking = Some(tracking);
        }
        Ok(())
    }

    /// The settings in force.
    pub fn config(&self) -> &ReorientConfig {
        &self.config
    }

    /// The gains of the segment being tracked.
    pub fn gains(&self) -> Option<Gains> {
        self.tracking.as_ref().map(|t| t.law.gains())
    }

    fn forget_plan(&mut self) {
        self.tracking = None;
        self.replans = 0;
        self.outcomes.clear();
    }

    /// Plan from `pose` and set up the first segment's tracking.
    fn replan(&mut self, pose: &Pose) -> Result<(), SequencerError> {
        let best = if self.config.strategy == Strategy::MultiPush {
            self.fresh_multi_push_plan(pose)?
        } else {
            feasible_plan(&self.config, &self.peg, pose, &self.target)?
        };
        self.tracking = Some(self.track(best, 0)?);
        Ok(())
    }

    /// A multi-push plan from `pose` with the pusher where it is: robust, else with the
    /// nominal limits.
    fn fresh_multi_push_plan(&self, pose: &Pose) -> Result<Plan, SequencerError> {
        let (c, peg, target, end) = (&self.config, &self.peg, &self.target, self.end);
        multi_push_plan(c, peg, pose, target, end, true)
            .or_else(|why| multi_push_plan(c, peg, pose, target, end, false).map_err(|_| why))
    }

    fn track(&self, plan: Plan, index: usize) -> Result<Tracking, SequencerError> {
        let step = plan.steps[index];
        let path = PathReference::of_step(&step);
        let delta = step.geometry.delta;
        let plant = match path {
            PathReference::Arc { centre, rho, .. } => {
                Plant::curvilinear(self.config.v0, delta, rho, [centre.x, centre.y])
            }
            PathReference::Line { .. } => Plant::straight_line(self.config.v0, delta),
        }?;
        let gains = match &self.config.gains {
            GainDesign::Fixed(g) => *g,
            GainDesign::Poles(poles) => {
                let placed = place_plant_poles(&plant, poles)?;
                Gains::from_slice(placed.ackermann.as_slice())?
            }
        };
        // The world is the nonlinear plant: track the arc's exact steady state.
        let law = PushLaw::for_plant(&plant, gains)
            .with_exact_feed_forward()
            .with_saturation(self.config.saturation)?;
        Ok(Tracking {
            plan,
            index,
            path,
            law,
            h: 0.0,
            replanned_off_path: false,
        })
    }

    /// One control cycle of length `dt` (s).
    pub fn update(&mut self, seen: &PegObservation, dt: f64) -> Decision {
        let (dp, da) = seen.pose.error_to(&self.target);
        let within =
            dp <= self.config.position_tolerance && da.abs() <= self.config.angle_tolerance;
        if self.config.strategy == Strategy::MultiPush {
            return self.update_multi_push(seen, dt, within);
        }
        if within {
            return Decision::Finished {
                position_error: dp,
                angle_error: da,
            };
        }
        if self.tracking.is_none()
            && let Err(why) = self.replan(&seen.pose)
        {
            return Decision::NoPlan(why.to_string());
        }
        // Move on when the tracked segment is done: the next step of the plan, or a new
        // plan from where the peg is (§7.2).
        loop {
            let Some(t) = &self.tracking else {
                return Decision::NoPlan("no plan".into());
            };
            let state = path_state(&t.path, &seen.estimator);
            if state.progress < 1.0 {
                break;
            }
            let next = t.index + 1;
            self.note_outcome(&seen.pose, false);
            let Some(t) = &self.tracking else {
                return Decision::NoPlan("no plan".into());
            };
            if next < t.plan.steps.len() {
                let plan = t.plan.clone();
                match self.track(plan, next) {
                    Ok(tracking) => self.tracking = Some(tracking),
                    Err(why) => return Decision::NoPlan(why.to_string()),
                }
            } else {
                if let Some(out_of_replans) =
                    Self::count_replan(&mut self.replans, self.config.max_replans, dp, da)
                {
                    return out_of_replans;
                }
                if let Err(why) = self.replan(&seen.pose) {
                    return Decision::NoPlan(why.to_string());
                }
            }
        }
        self.push_decision(seen, dt)
    }

    /// The multi-push cycle: plan once, then after each push and whenever the contact
    /// leaves the bound, a new plan from the estimate; finished where a plan ends within
    /// the tolerances.
    fn update_multi_push(&mut self, seen: &PegObservation, dt: f64, within: bool) -> Decision {
        let (dp, da) = seen.pose.error_to(&self.target);
        let finished = Decision::Finished {
            position_error: dp,
            angle_error: da,
        };
        let Some(t) = &self.tracking else {
            if within {
                return finished;
            }
            return match self.fresh_multi_push_plan(&seen.pose) {
                Ok(plan) => match self.track(plan, 0) {
                    Ok(tracking) => {
                        self.tracking = Some(tracking);
                        self.push_decision(seen, dt)
                    }
                    Err(why) => Decision::NoPlan(why.to_string()),
                },
                Err(why) => Decision::NoPlan(why.to_string()),
            };
        };
        let state = path_state(&t.path, &seen.estimator);
        let done = state.progress >= 1.0;
        let off_path = state.d.abs() > self.config.replan_bound_mm && !t.replanned_off_path;
        if !(done || off_path) {
            return self.push_decision(seen, dt);
        }
        let last = t.index + 1 >= t.plan.steps.len();
        self.note_outcome(&seen.pose, !done);
        let Some(t) = &self.tracking else {
            return Decision::NoPlan("no plan".into());
        };
        if done && last && within {
            self.tracking = None;
            return finished;
        }
        if done && !last && !off_path {
            // The rest of the plan from where the peg is, if it still ends at the target.
            let rest = peg_limits(&self.config)
                .ok()
                .and_then(|limits| rest_of_plan(&t.plan, t.index + 1, &seen.pose, &limits));
            if let Some(rest) = rest.filter(|r| self.keeps_to_target(r)) {
                return match self.track(rest, 0) {
                    Ok(tracking) => {
                        self.tracking = Some(tracking);
                        self.push_decision(seen, dt)
                    }
                    Err(why) => Decision::NoPlan(why.to_string()),
                };
            }
        }
        if let Some(out_of_replans) =
            Self::count_replan(&mut self.replans, self.config.max_replans, dp, da)
        {
            return out_of_replans;
        }
        let next = match self.fresh_multi_push_plan(&seen.pose) {
            Ok(plan) => self.track(plan, 0),
            // The rest of the plan in force: it was planned with the margin.
            Err(_) if done && !last => {
                let plan = t.plan.clone();
                self.track(plan, t.index + 1)
            }
            Err(why) if done => return Decision::NoPlan(why.to_string()),
            // Off the path with no new plan: keep tracking; the feedback may bring it back.
            Err(_) => {
                // The push goes on: it has not ended after all.
                self.outcomes.pop();
                if let Some(t) = self.tracking.as_mut() {
                    t.replanned_off_path = true;
                }
                return self.push_decision(seen, dt);
            }
        };
        match next {
            Ok(tracking) => {
                self.tracking = Some(tracking);
                self.push_decision(seen, dt)
            }
            Err(why) => Decision::NoPlan(why.to_string()),
        }
    }

    /// Count one more replan in `replans`; the stop when that is more than `max`, with the
    /// peg `dp` (mm) and `da` (rad) from the target. (Over the counter alone, so that it
    /// can be called while the plan in force is borrowed.)
    fn count_replan(replans: &mut usize, max: usize, dp: f64, da: f64) -> Option<Decision> {
        *replans += 1;
        (*replans > max).then(|| {
            Decision::NoPlan(format!(
                "still {dp:.2} mm and {:.2}° from the target after {max} replans",
                da.to_degrees()
            ))
        })
    }

    /// Whether `plan` is feasible and ends within [`ReorientConfig::keep_plan_within`] of
    /// the target.
    fn keeps_to_target(&self, plan: &Plan) -> bool {
        let (dp, da) = plan.end().error_to(&self.target);
        let (p, a) = self.config.keep_plan_within;
        plan.is_feasible(self.config.locus_tolerance) && dp <= p && da.abs() <= a
    }

    /// The push law's command on the segment being tracked.
    fn push_decision(&mut self, seen: &PegObservation, dt: f64) -> Decision {
        let Some(t) = self.tracking.as_mut() else {
            return Decision::NoPlan("no plan".into());
        };
        let state = path_state(&t.path, &seen.estimator);
        let command = t.law.command(&PlantState {
            phi: state.phi,
            d: state.d,
            h: t.h,
            s: 0.0,
        });
        if command.integrate {
            t.h += state.d * dt;
        }
        let theta = state.world_pushing_angle(command.theta);
        let heading =
            seen.estimator.heading + seen.estimator.heading_rate * seen.estimator.heading_age;
        let end = pushed_end(&t.plan.steps[t.index]);
        self.end = end;
        Decision::Push {
            end,
            direction: unit(heading + theta),
            speed: self.config.v0,
            state,
            command,
            h: t.h,
            segment: t.index,
            segments: t.plan.steps.len(),
        }
    }
}
