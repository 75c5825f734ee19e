//! The thesis's testbed in closed loop (§4.5, §6.5): the 50 mm block on the table, pushed
//! at a corner by the arm, its orientation read by the flange encoder at the link's end,
//! the contact placed by the arm's joint encoders through its kinematics (Fig. 4.15). The
//! push law tracks a straight line or an arc; the block moves by the exact mechanics,
//! with the thesis's sources of error — a non-uniform pressure, the pusher above the
//! plane, the flange offset — as options of the block.

use serde::Serialize;

use crate::arm::cartesian::CartesianConfig;
use crate::arm::kinematics::JointPositions;
use crate::control::{AntiWindup, Gains, PushLaw};
use crate::estimate::{Observation, PathReference, path_state};
use crate::geometry::Pose;
use crate::geometry::{Vec2, rotation, unit};
use crate::plant::{Plant, PlantState};
use crate::runtime::arm_rig::ArmRig;
use crate::telemetry::StopReason;
use crate::telemetry::records::{
    CycleRecord, PlanRecord, StepRecord, StoppedRecord, Telemetry, TruthRecord, pose_of_array,
};
use crate::world::block::TableBlock;
use crate::world::{SlidingBody, SlidingWorld, WorldError};

/// The desired path of an experiment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TablePath {
    /// The x axis, travelled toward +x (Fig. 2.7).
    Line,
    /// A clockwise arc of radius ρ whose top is the origin (Fig. 2.10).
    Arc { rho: f64 },
}

/// The δ the push law assumes (eqs. 4.6, 6.5–6.7): on the arc it sets the law's
/// feed-forward θ_ss = δ/ρ and reference φ = −δ/ρ; on the line it does not enter the law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LawDelta {
    /// The block's own locus distance by the exact mechanics ([`locus_distance`]).
    Mechanics,
    /// A given δ (mm); the thesis's is [`THESIS_DELTA`].
    Mm(f64),
}

/// The thesis's δ for its block: 35 mm (§4.4, "δ is 35 units"; the listings' `#define DELTA 35`).
pub const THESIS_DELTA: f64 = 35.0;

/// Where the arm's rails lie for a run along an arc (along the line they run along the
/// path, the link homed along the block's diagonal, in either case).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArcRails {
    /// Along the chord of the arc the run covers (V0 · duration of it), their line midway
    /// between the chord and the arc's apex, so that the tip's excursion from the rails
    /// is the least the arc allows: ±ρ(1 − cos(α/2))/2 for a sweep α.
    Chord,
    /// Along the arc's tangent at its top, where the run starts, the link along the
    /// block's diagonal: the arc then leaves the rails by ρ(1 − cos α).
    Tangent,
}

/// Settings of a table experiment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableSimConfig {
    pub block: TableBlock,
    pub path: TablePath,
    pub gains: Gains,
    /// The δ the law assumes.
    pub law_delta: LawDelta,
    /// Where the rails lie for an arc.
    pub arc_rails: ArcRails,
    pub v0: f64,
    pub saturation: f64,
    /// Initial φ (rad) and d (mm).
    pub phi0: f64,
    pub d0: f64,
    pub duration: f64,
    pub control_dt: f64,
    pub physics_substeps: usize,
    pub cartesian: CartesianConfig,
    /// Eq. 4.6's t₀, when the integrator is cleared and starts: h stays zero until the
    /// first control step at which the law is unsaturated and |d| ≤ this (mm); from then
    /// on it integrates d with conditional anti-windup. Integrating from t = 0, as the
    /// listings do, winds h up over the saturated approach (≈ 600 mm·s by 30 s, k_i·h ≈
    /// 24° of pushing angle with experiment 1's gains), and the integral's slow pole
    /// (−0.012 /s) then drags d past the path for minutes. `f64::INFINITY` integrates from
    /// the start (with the anti-windup).
    pub integrator_zone: f64,
    /// The law's anti-windup once the integrator runs (`Off`, with an infinite zone, is
    /// the listings' integrator).
    pub anti_windup: AntiWindup,
}

impl Default for TableSimConfig {
    /// Experiment 1 of §4.5: gains (−10, −0.07, −0.0007), φ = 20°, d = 20 mm, ±30°, V0 =
    /// 10 mm/s.
    fn default() -> Self {
        Self {
            block: TableBlock::default(),
            path: TablePath::Line,
            gains: Gains {
                k_phi: -10.0,
                k_d: -0.07,
                k_i: Some(-0.0007),
            },
            law_delta: LawDelta::Mechanics,
            arc_rails: ArcRails::Chord,
            v0: 10.0,
            saturation: 30f64.to_radians(),
            phi0: 20f64.to_radians(),
            d0: 20.0,
            duration: 30.0,
            control_dt: 0.05,
            physics_substeps: 10,
            cartesian: table_rails(),
            integrator_zone: DEFAULT_INTEGRATOR_ZONE,
            anti_windup: AntiWindup::Conditional,
        }
    }
}

impl TableSimConfig {
    /// The defaults for `path`: on the line a run of 120 s, long enough for experiment
    /// 3's overdamped response (its slowest pole −0.02 /s) to settle within 1 mm and hold
    /// it for 10 s; on an arc 100 s, long enough for curve experiment 3's (within 1 mm
    /// and 1° of the 240 mm arc from 79 s), which the rails along the arc's chord and the
    /// 250 mm link keep within the arm's reach ([`table_rails`], [`ArcRails::Chord`]).
    pub fn for_path(path: TablePath) -> Self {
        let duration = match path {
            TablePath::Line => LINE_DURATION,
            TablePath::Arc { .. } => ARC_DURATION,
        };
        Self {
            path,
            duration,
            ..Self::default()
        }
    }
}

impl TableSimConfig {
    /// The δ the law assumes (mm): [`LawDelta`] resolved for this block.
    pub fn law_delta_mm(&self) -> Result<f64, String> {
        match self.law_delta {
            LawDelta::Mechanics => locus_distance(&self.block),
            LawDelta::Mm(delta) if delta.is_finite() && delta > 0.0 => Ok(delta),
            LawDelta::Mm(delta) => Err(format!("the law's δ {delta} mm: must be > 0")),
        }
    }
}

/// The default length of a run along the line (s): see [`TableSimConfig::for_path`].
pub const LINE_DURATION: f64 = 120.0;

/// The default length of a run along an arc (s): see [`TableSimConfig::for_path`].
pub const ARC_DURATION: f64 = 100.0;

/// The testbed's link (mm; the thesis does not give it): a 100 s run on the 240 mm arc
/// sweeps 239°, 189 mm to either side of the rails along its chord, which 250 mm reaches
/// at |θ| ≤ 49°, clear of the ±90° singularity.
pub const TABLE_LINK_MM: f64 = 250.0;

/// The default of [`TableSimConfig::integrator_zone`] (mm): the integral starts once the
/// contact is this close to the path and the input is out of saturation.
pub const DEFAULT_INTEGRATOR_ZONE: f64 = 3.0;

/// The testbed's arm: the default geometry with rails long enough for a 120 s run at
/// 10 mm/s along the line and a link of [`TABLE_LINK_MM`] (the thesis gives neither).
pub fn table_rails() -> CartesianConfig {
    let mut config = CartesianConfig::default();
    config.geometry.prismatic.max = 1300.0;
    config.geometry.link_length = TABLE_LINK_MM;
    config
}

/// One sample of an experiment's time history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TableSample {
    pub t: f64,
    pub phi: f64,
    pub d: f64,
    pub theta: f64,
    /// The block's corner (true contact), workspace frame.
    pub contact: [f64; 2],
    pub pose: [f64; 3],
    /// The contact as the loop measured it (the arm's tip from its joint encoders).
    pub tip: [f64; 2],
    /// The heading of the pure translation line as the loop measured it (flange encoder
    /// plus link angle), rad.
    pub heading: f64,
    /// The integral state h (mm·s) and the fraction of the path covered.
    pub h: f64,
    pub progress: f64,
    /// The block's true φ (rad) and d (mm): its corner and diagonal against the path
    /// (equal to `phi`, `d` without a flange offset).
    pub true_phi: f64,
    pub true_d: f64,
}

/// The outcome of an experiment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableRun {
    pub samples: Vec<TableSample>,
    /// Why it ended early, if it did.
    pub stopped: Option<String>,
    /// The block's steady heading φ on the path (rad), by the exact mechanics
    /// ([`steady_heading`]): 0 on the line.
    pub steady_phi: f64,
    /// The δ the law assumed (mm).
    pub law_delta: f64,
}

/// When a table run counts as converged onto the path: the block's corner within `d_mm`
/// of the path and its heading within `phi_rad` of the steady heading, held to the end
/// of the run for at least `hold_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Convergence {
    pub d_mm: f64,
    pub phi_rad: f64,
    pub hold_s: f64,
}

/// 1 mm and 1° of the path (issue 16), held for the last 10 s of the run.
pub const CONVERGENCE: Convergence = Convergence {
    d_mm: 1.0,
    phi_rad: std::f64::consts::PI / 180.0,
    hold_s: 10.0,
};

impl TableRun {
    /// The heading error of a sample from the steady heading (rad).
    pub fn heading_error(&self, s: &TableSample) -> f64 {
        crate::geometry::wrap_angle(s.true_phi - self.steady_phi)
    }

    /// The time from which every sample to the end is within `criterion`'s bounds
    /// (`None` when the last sample is outside them or the run stopped early).
    pub fn within_since(&self, criterion: &Convergence) -> Option<f64> {
        if self.stopped.is_some() {
            return None;
        }
        let inside = |s: &TableSample| {
            s.true_d.abs() <= criterion.d_mm && self.heading_error(s).abs() <= criterion.phi_rad
        };
        let last_outside = self.samples.iter().rposition(|s| !inside(s));
        match last_outside {
            None => self.samples.first().map(|s| s.t),
            Some(k) => self.samples.get(k + 1).map(|s| s.t),
        }
    }

    /// Whether the run converged: within the bounds for at least `hold_s` at its end.
    pub fn converged(&self, criterion: &Convergence) -> bool {
        match (self.within_since(criterion), self.samples.last()) {
            (Some(since), Some(last)) => last.t - since >= criterion.hold_s,
            _ => false,
        }
    }
}

impl TableRun {
    /// The largest overshoot of d past zero (mm, ≥ 0): how far d goes to the other side
    /// of the path from where it started.
    pub fn d_overshoot(&self) -> f64 {
        let Some(first) = self.samples.first() else {
            return 0.0;
        };
        let sign = first.d.signum();
        self.samples.iter().map(|s| -sign * s.d).fold(0.0, f64::max)
    }

    /// The fraction of samples with the input saturated.
    pub fn saturated_fraction(&self, limit: f64) -> f64 {
        if self.samples.is_empty() {
            return 0.0;
        }
        let n = self
            .samples
            .iter()
            .filter(|s| s.theta.abs() >= limit - 1e-12)
            .count();
        n as f64 / self.samples.len() as f64
    }
}

impl TableRun {
    /// The run as the telemetry stream of a loop would carry it: the desired path as a
    /// one-step plan at t = 0 (its start and end are points of the contact's path, angle
    /// the path's tangent), one cycle record per sample (its `pose` is the measured contact
    /// and pure-translation-line heading: the table loop sees no more of the block), the
    /// block's truth at every sample, and the stop at the end.
    pub fn telemetry(&self, config: &TableSimConfig) -> Vec<Telemetry> {
        let gains = [
            config.gains.k_phi,
            config.gains.k_d,
            config.gains.k_i.unwrap_or(0.0),
        ];
        let mut out = vec![Telemetry::Plan(table_plan(config))];
        for s in &self.samples {
            let direction = unit(s.heading + s.theta);
            out.push(Telemetry::Cycle(CycleRecord {
                t: s.t,
                pose: [s.tip[0], s.tip[1], s.heading],
                tip: s.tip,
                end: crate::world::peg::PegEnd::Minus,
                phi: s.phi,
                d: s.d,
                h: s.h,
                theta: s.theta,
                saturated: s.theta.abs() >= config.saturation - 1e-12,
                segment: 0,
                segments: 1,
                progress: s.progress,
                v0: config.v0,
                gains,
                direction: [direction.x, direction.y],
                confidence: 1.0,
                latency_s: None,
            }));
            out.push(Telemetry::Truth(TruthRecord {
                idle_tip: None,
                t: s.t,
                pose: s.pose,
                tip: s.contact,
                outline: config
                    .block
                    .outline(&pose_of_array(s.pose))
                    .iter()
                    .map(|p| [p.x, p.y])
                    .collect(),
            }));
        }
        let end = self.samples.last().map_or(0.0, |s| s.t + config.control_dt);
        let reason = match &self.stopped {
            Some(message) => StopReason::WorkspaceLimit {
                message: message.clone(),
            },
            None => StopReason::Timeout {
                after_s: config.duration,
            },
        };
        out.push(Telemetry::Stopped(StoppedRecord { t: end, reason }));
        out
    }
}

/// The point (x, y, tangent angle) a fraction of the way along a path.
type PathPoint = dyn Fn(f64) -> [f64; 3];

/// The desired path of a table experiment as a plan of one step.
fn table_plan(config: &TableSimConfig) -> PlanRecord {
    let length = config.v0 * config.duration;
    const SAMPLES: usize = 32;
    let (kind, centre, sweep, point): (&str, _, f64, Box<PathPoint>) = match config.path {
        TablePath::Line => (
            "translation",
            None,
            0.0,
            Box::new(move |f| [f * length, 0.0, 0.0]),
        ),
        TablePath::Arc { rho } => {
            let sweep = -length / rho;
            (
                "arc",
                Some([0.0, -rho]),
                sweep,
                Box::new(move |f: f64| {
                    let a = std::f64::consts::FRAC_PI_2 + f * sweep;
                    [rho * a.cos(), -rho + rho * a.sin(), f * sweep]
                }),
            )
        }
    };
    PlanRecord {
        t: 0.0,
        strategy: "table".into(),
        branch: kind.into(),
        target: point(1.0),
        steps: vec![StepRecord {
            kind: kind.into(),
            start: point(0.0),
            end: point(1.0),
            centre,
            sweep_rad: sweep,
            pushing_angle_rad: 0.0,
            path: (0..=SAMPLES)
                .map(|k| {
                    let p = point(k as f64 / SAMPLES as f64);
                    [p[0], p[1]]
                })
                .collect(),
        }],
    }
}

/// The path the contact should follow, as the state estimator takes it.
fn path_reference(path: TablePath) -> PathReference {
    match path {
        TablePath::Line => PathReference::Line {
            origin: Vec2::zeros(),
            direction: Vec2::new(1.0, 0.0),
            length: f64::INFINITY,
        },
        TablePath::Arc { rho } => PathReference::Arc {
            centre: Vec2::new(0.0, -rho),
            rho,
            start_angle: std::f64::consts::FRAC_PI_2,
            sweep: -std::f64::consts::TAU,
        },
    }
}

/// The block's turn rate per unit push speed (rad/mm) by the exact mechanics, its corner
/// pushed along +x with its diagonal (the pure translation line) at `phi` from +x.
fn turn_rate_per_speed(block: &TableBlock, phi: f64) -> Result<f64, String> {
    // The corner is the contact: no flange offset between the pushed point and the push.
    let block = TableBlock {
        flange_offset_mm: 0.0,
        ..*block
    };
    let angle = phi - std::f64::consts::FRAC_PI_4;
    let position = -(rotation(angle) * block.contact_local());
    let world = SlidingWorld::new(block, Pose { position, angle }).map_err(|e| e.to_string())?;
    let twist = world
        .twist_at(&world.pose, Vec2::new(1.0, 0.0))
        .map_err(|e| e.to_string())?;
    Ok(twist.omega)
}

/// The block's locus distance δ by the exact mechanics (mm): the δ of the plant's
/// φ̇ = −(V/δ) θ (eq. 2.23), the small-angle limit of θ/(ω/V) for a push at θ from the
/// diagonal (here the diagonal at φ = −θ from the push). φ/ω(φ) is even in φ for a
/// region symmetric about the diagonal, as the uniform block's (δ + c φ² + …), so the two
/// quotients at φ = 1° and 0.5° extrapolate to φ → 0 by Richardson's rule,
/// (4 δ(h/2) − δ(h))/3, leaving O(h⁴) (O(h) for a lopsided pressure).
pub fn locus_distance(block: &TableBlock) -> Result<f64, String> {
    let quotient = |phi: f64| -> Result<f64, String> {
        let omega = turn_rate_per_speed(block, phi)?;
        if !(omega.is_finite() && omega.abs() > 0.0) {
            return Err(format!(
                "the block does not turn under a push at {:.2}° from its diagonal",
                phi.to_degrees()
            ));
        }
        Ok(phi / omega)
    };
    let h = 1f64.to_radians();
    let delta = (4.0 * quotient(0.5 * h)? - quotient(h)?) / 3.0;
    if delta.is_finite() && delta > 0.0 {
        Ok(delta)
    } else {
        Err(format!("the block's locus distance came out {delta} mm"))
    }
}

/// The block's steady heading φ on `path` by the exact mechanics (rad): 0 on the line;
/// on the clockwise arc of radius ρ, the φ at which a push along the arc's tangent at the
/// corner turns the block about the arc's centre (ω = −V/ρ), so that corner and block
/// keep to the arc. Eq. 6.6's −δ/ρ is its straight-line-locus approximation. Found by
/// bisection between φ = 0 (a push along the diagonal translates: ω = 0) and φ = −44.5°.
pub fn steady_heading(block: &TableBlock, path: TablePath) -> Result<f64, String> {
    let TablePath::Arc { rho } = path else {
        return Ok(0.0);
    };
    let target = -1.0 / rho;
    let (mut lo, mut hi) = (-0.989 * std::f64::consts::FRAC_PI_4, 0.0);
    if turn_rate_per_speed(block, lo)? > target {
        return Err(format!(
            "arc radius {rho} mm: tighter than the block can be pushed around"
        ));
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if turn_rate_per_speed(block, mid)? < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// The largest |θ| the rails' placement lets an arc need (rad): 30° inside the ±90°
/// singularity, so that the tip can still move across the rails at the push speed
/// (ẏ = R cos θ θ̇).
const ARC_THETA_LIMIT: f64 = 60.0 * std::f64::consts::PI / 180.0;

/// How far off the path the saturated approach carries the block's corner (mm): from the
/// default start (φ₀ = 20°, d₀ = 20 mm) d rises to 58.6 mm at 10 s before the law turns
/// the block back (`table_trace path=arc:240`), with 1.4 mm to spare.
const APPROACH_EXCURSION: f64 = 60.0;

/// Where the rails lie for a run, and the joints the arm is homed at, its `tip` on the
/// block's pushed corner (the encoder shaft, behind the corner by any flange offset) with
/// the block's diagonal at `heading`: the rails' direction in the workspace (rad) and the
/// home joints.
fn rail_placement(
    config: &TableSimConfig,
    tip: Vec2,
    heading: f64,
) -> Result<(f64, JointPositions), String> {
    let geometry = config.cartesian.geometry;
    let start = geometry.prismatic.min + 10.0;
    let rho = match (config.path, config.arc_rails) {
        (TablePath::Arc { rho }, ArcRails::Chord) => rho,
        // Along x, the link along the diagonal (Figs. 3.1, 3.2).
        _ => {
            return Ok((
                0.0,
                JointPositions {
                    d: start,
                    theta: heading,
                },
            ));
        }
    };
    // The run covers a sweep α of the clockwise arc from its top (at most the circle);
    // its chord, from the start to the end, points at −α/2 from +x. With e along the
    // chord and n across it, a point of the arc at angle a about the centre C lies at
    // n·C + ρ sin(a − β) across, a − β from π/2 + α/2 to π/2 − α/2: between
    // n·C + ρ cos(α/2) (the ends) and n·C + ρ (the apex).
    let alpha = (config.v0 * config.duration / rho).clamp(0.0, std::f64::consts::TAU);
    let beta = -0.5 * alpha;
    let along = unit(beta);
    let across = crate::geometry::perp(along);
    let centre = Vec2::new(0.0, -rho);
    let midline = across.dot(&centre) + 0.5 * rho * (1.0 + (0.5 * alpha).cos());
    let offset = across.dot(&tip) - midline;
    // The farthest the tip strays from the rails: the start or the apex, at ρ(1 − cos(α/2))/2.
    let extent = offset.abs().max(0.5 * rho * (1.0 - (0.5 * alpha).cos()));
    let reach = geometry.link_length * ARC_THETA_LIMIT.sin();
    if extent > reach {
        return Err(format!(
            "the {:.0} s run sweeps {:.0}° of the {rho} mm arc: {:.0} mm across the rails, \
             more than the {} mm link reaches within ±{:.0}° (a shorter run or a longer link)",
            config.duration,
            (config.v0 * config.duration / rho).to_degrees(),
            extent,
            geometry.link_length,
            ARC_THETA_LIMIT.to_degrees()
        ));
    }
    let theta = (offset / geometry.link_length).asin();
    // Room behind the start along the rails: the arc runs back behind its start by
    // ρ(1 − sin(α/2)) when α > π; the saturated approach carries the corner up to
    // APPROACH_EXCURSION off the path (outward at the start, back along the rails by
    // sin(α/2) of it; kept whole, since on a tight arc the corner may be off the path
    // anywhere); and the base must back off by R(1 − cos θ) to bring the tip to where it
    // started with the link across the rails.
    let behind = if alpha > std::f64::consts::PI {
        rho * (1.0 - (0.5 * alpha).sin())
    } else {
        0.0
    };
    let d = start + behind + APPROACH_EXCURSION + geometry.link_length * (1.0 - theta.cos());
    Ok((beta, JointPositions { d, theta }))
}

/// Run an experiment.
pub fn run_table_experiment(config: &TableSimConfig) -> Result<TableRun, String> {
    let path = path_reference(config.path);
    let law_delta = config.law_delta_mm()?;
    let plant = match config.path {
        TablePath::Line => Plant::straight_line(config.v0, law_delta),
        TablePath::Arc { rho } => Plant::curvilinear(config.v0, law_delta, rho, [0.0, -rho]),
    };
    let steady_phi = steady_heading(&config.block, config.path)?;
    let plant = plant.map_err(|e| e.to_string())?;
    if config.integrator_zone.is_nan() || config.integrator_zone < 0.0 {
        return Err(format!(
            "integrator zone {} mm: must be ≥ 0",
            config.integrator_zone
        ));
    }
    let law = PushLaw::for_plant(&plant, config.gains)
        .with_saturation(config.saturation)
        .map_err(|e| e.to_string())?
        .with_anti_windup(config.anti_windup);
    // Eq. 4.6's t₀: the integrator is cleared until the loop first enters the region the
    // linear design is made for (see `TableSimConfig::integrator_zone`).
    let mut integrating = false;
    // The block with its corner at (0, d0) and its diagonal at φ0 from the path's tangent
    // (+x at the arc's top and along the line).
    let block = config.block;
    let heading = config.phi0;
    let angle = heading - std::f64::consts::FRAC_PI_4;
    let corner = Vec2::new(0.0, config.d0);
    let position = corner - rotation(angle) * block.contact_local();
    let start = Pose { position, angle };
    let mut world = SlidingWorld::new(block, start).map_err(|e| e.to_string())?;
    let tip = world.pusher_point(&start);
    let (rails, home) = rail_placement(config, tip, heading)?;
    let mut arm = ArmRig::placed(config.cartesian, tip, rails, home).map_err(|e| e.to_string())?;
    let mut h = 0.0;
    let mut samples = Vec::new();
    let steps = (config.duration / config.control_dt).round() as usize;
    let dt = config.control_dt;
    let sub = dt / config.physics_substeps.max(1) as f64;
    let mut stopped = None;
    for k in 0..steps {
        // The flange encoder gives the diagonal's angle from the link; the joints give
        // the link and the shaft (taken as the contact).
        let q = arm.measured_joints();
        let link = arm.frame.link_angle(q);
        let heading = block.flange_reading(&world.pose, link) + link;
        let observation = Observation {
            contact: arm.tip(q),
            heading,
            heading_age: 0.0,
            heading_rate: 0.0,
        };
        let state = path_state(&path, &observation);
        let command = law.command(&PlantState {
            phi: state.phi,
            d: state.d,
            h,
            s: 0.0,
        });
        integrating |= config.integrator_zone == f64::INFINITY
            || (!command.saturated && state.d.abs() <= config.integrator_zone);
        if integrating && command.integrate {
            h += state.d * dt;
        }
        let p = world.pose;
        let c = world.contact_point();
        let truth = path_state(
            &path,
            &Observation {
                contact: c,
                heading: p.angle + std::f64::consts::FRAC_PI_4,
                heading_age: 0.0,
                heading_rate: 0.0,
            },
        );
        samples.push(TableSample {
            t: k as f64 * dt,
            phi: state.phi,
            d: state.d,
            theta: command.theta,
            contact: [c.x, c.y],
            pose: [p.position.x, p.position.y, p.angle],
            tip: [observation.contact.x, observation.contact.y],
            heading,
            h,
            progress: state.progress,
            true_phi: truth.phi,
            true_d: truth.d,
        });
        let direction = unit(heading + state.world_pushing_angle(command.theta));
        if let Err(e) = arm.drive(direction, config.v0, dt) {
            stopped = Some(e.to_string());
            break;
        }
        let mut failure: Option<WorldError> = None;
        for _ in 0..config.physics_substeps.max(1) {
            let v = arm.advance(sub) / sub;
            match world.step(v, sub) {
                Ok(_) | Err(WorldError::ContactLost(_)) if v.norm() < 1.0 => {}
                Ok(_) => {}
                Err(e) => {
                    failure = Some(e);
                    break;
                }
            }
        }
        if let Some(e) = failure {
            stopped = Some(e.to_string());
            arm.stop();
            break;
        }
    }
    Ok(TableRun {
        samples,
        stopped,
        steady_phi,
        law_delta,
    })
}
