//! The reorientation sequencer: plans the arcs to the target (thesis ch. 5), tracks each
//! with the curvilinear push law (eqs. 6.5–6.7 plus the integral term), and replans from
//! where the peg actually is after every arc (§7.2). It turns an observation of the peg
//! into a push direction and speed; it knows nothing of threads or devices.

use nalgebra::Complex;

use crate::control::placement::place_plant_poles;
use crate::control::{Command, Gains, PushLaw};
use crate::estimate::{PathReference, PathState, PegObservation, path_state};
use crate::geometry::Pose;
use crate::geometry::pad::pad_side;
use crate::geometry::{Vec2, unit};
use crate::mechanics::PushGeometry;
use crate::plan::{Plan, PlanLimits, PlanRequest, RadiusRule, Strategy, Workspace, plan};
use crate::plant::{Plant, PlantState};
use crate::world::peg::InGraspPeg;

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
}

impl Default for ReorientConfig {
    fn default() -> Self {
        Self {
            strategy: Strategy::Tangent,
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
        }
    }
}

/// The plan request the sequencer makes for the peg at `pose`: its push geometry, the band,
/// the pad as the workspace of the peg's centre, and the pad grown by
/// [`ReorientConfig::grasp_margin`] as where the pushed end must never be.
pub fn plan_request(
    config: &ReorientConfig,
    peg: &InGraspPeg,
    pose: &Pose,
) -> Result<PlanRequest, String> {
    let geometry: PushGeometry = peg
        .push_geometry(pose, config.band, None)
        .map_err(|e| format!("push geometry: {e}"))?;
    let side = pad_side();
    let pad = Workspace {
        min: Vec2::new(0.0, 0.0),
        max: Vec2::new(side, side),
    };
    let m = config.grasp_margin;
    if !(m.is_finite() && m >= 0.0) {
        return Err(format!("grasp margin must be finite and ≥ 0 mm, got {m}"));
    }
    let jaw = Workspace {
        min: pad.min - Vec2::new(m, m),
        max: pad.max + Vec2::new(m, m),
    };
    Ok(PlanRequest {
        geometry,
        far_contact: None,
        far_geometry: None,
        limits: PlanLimits {
            band: config.band,
            workspace: Some(pad),
            contact_keep_out: Some(jaw),
        },
        radius: config.radius,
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
) -> Result<Plan, String> {
    let request = plan_request(config, peg, pose)?;
    feasible_plan_for(config, &request, pose, target)
}

/// As [`feasible_plan`] with the request already made (it depends on `pose` only: the
/// push geometry's locus fit is the costly part).
pub fn feasible_plan_for(
    config: &ReorientConfig,
    request: &PlanRequest,
    pose: &Pose,
    target: &Pose,
) -> Result<Plan, String> {
    let plans = plan(config.strategy, pose, target, request).map_err(|e| e.to_string())?;
    plans
        .into_iter()
        .find(|p| p.is_feasible(config.locus_tolerance))
        .ok_or_else(|| {
            format!(
                "no {} plan stays within |θ| ≤ {:.0}° and on the pad",
                config.strategy.name(),
                config.band.1.to_degrees()
            )
        })
}

/// The sequencer's output for one control cycle.
#[derive(Debug, Clone, PartialEq)]
pub enum Decision {
    /// Push along `direction` (unit, pad frame) at `speed`.
    Push {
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

struct Tracking {
    plan: Plan,
    index: usize,
    path: PathReference,
    law: PushLaw,
    h: f64,
}

/// The sequencer.
pub struct Reorienter {
    config: ReorientConfig,
    peg: InGraspPeg,
    target: Pose,
    tracking: Option<Tracking>,
    replans: usize,
}

impl Reorienter {
    pub fn new(config: ReorientConfig, peg: InGraspPeg, target: Pose) -> Self {
        Self {
            config,
            peg,
            target,
            tracking: None,
            replans: 0,
        }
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
    pub fn set_gains(&mut self, gains: Gains) -> Result<(), String> {
        // The same checks as gains given on the command line: each finite.
        let values: Vec<f64> = gains.row().iter().copied().collect();
        Gains::from_slice(&values).map_err(|e| e.to_string())?;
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
    }

    /// Plan from `pose` and set up the first segment's tracking.
    fn replan(&mut self, pose: &Pose) -> Result<(), String> {
        let best = feasible_plan(&self.config, &self.peg, pose, &self.target)?;
        self.tracking = Some(self.track(best, 0)?);
        Ok(())
    }

    fn track(&self, plan: Plan, index: usize) -> Result<Tracking, String> {
        let step = plan.steps[index];
        let path = PathReference::of_step(&step);
        let delta = step.geometry.delta;
        let plant = match path {
            PathReference::Arc { centre, rho, .. } => {
                Plant::curvilinear(self.config.v0, delta, rho, [centre.x, centre.y])
            }
            PathReference::Line { .. } => Plant::straight_line(self.config.v0, delta),
        }
        .map_err(|e| e.to_string())?;
        let gains = match &self.config.gains {
            GainDesign::Fixed(g) => *g,
            GainDesign::Poles(poles) => {
                let placed = place_plant_poles(&plant, poles).map_err(|e| e.to_string())?;
                Gains::from_slice(placed.ackermann.as_slice()).map_err(|e| e.to_string())?
            }
        };
        // The world is the nonlinear plant: track the arc's exact steady state.
        let law = PushLaw::for_plant(&plant, gains)
            .with_exact_feed_forward()
            .with_saturation(self.config.saturation)
            .map_err(|e| e.to_string())?;
        Ok(Tracking {
            plan,
            index,
            path,
            law,
            h: 0.0,
        })
    }

    /// One control cycle of length `dt` (s).
    pub fn update(&mut self, seen: &PegObservation, dt: f64) -> Decision {
        let (dp, da) = seen.pose.error_to(&self.target);
        if dp <= self.config.position_tolerance && da.abs() <= self.config.angle_tolerance {
            return Decision::Finished {
                position_error: dp,
                angle_error: da,
            };
        }
        if self.tracking.is_none()
            && let Err(why) = self.replan(&seen.pose)
        {
            return Decision::NoPlan(why);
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
            if next < t.plan.steps.len() {
                let plan = t.plan.clone();
                match self.track(plan, next) {
                    Ok(tracking) => self.tracking = Some(tracking),
                    Err(why) => return Decision::NoPlan(why),
                }
            } else {
                self.replans += 1;
                if self.replans > self.config.max_replans {
                    return Decision::NoPlan(format!(
                        "still {dp:.2} mm and {:.2}° from the target after {} replans",
                        da.to_degrees(),
                        self.config.max_replans
                    ));
                }
                if let Err(why) = self.replan(&seen.pose) {
                    return Decision::NoPlan(why);
                }
            }
        }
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
        Decision::Push {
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
