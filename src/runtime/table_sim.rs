//! The thesis's testbed in closed loop (§4.5, §6.5): the 50 mm block on the table, pushed
//! at a corner by the arm, its orientation read by the flange encoder at the link's end,
//! the contact placed by the arm's joint encoders through its kinematics (Fig. 4.15). The
//! push law tracks a straight line or an arc; the block moves by the exact mechanics,
//! with the thesis's sources of error — a non-uniform pressure, the pusher above the
//! plane, the flange offset — as options of the block.

use serde::Serialize;

use crate::arm::cartesian::CartesianConfig;
use crate::control::{Gains, PushLaw};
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

/// Settings of a table experiment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableSimConfig {
    pub block: TableBlock,
    pub path: TablePath,
    pub gains: Gains,
    /// The δ the law assumes (the thesis's 35 mm).
    pub model_delta: f64,
    pub v0: f64,
    pub saturation: f64,
    /// Initial φ (rad) and d (mm).
    pub phi0: f64,
    pub d0: f64,
    pub duration: f64,
    pub control_dt: f64,
    pub physics_substeps: usize,
    pub cartesian: CartesianConfig,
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
            model_delta: 35.0,
            v0: 10.0,
            saturation: 30f64.to_radians(),
            phi0: 20f64.to_radians(),
            d0: 20.0,
            duration: 30.0,
            control_dt: 0.05,
            physics_substeps: 10,
            cartesian: table_rails(),
        }
    }
}

/// The testbed's arm: the default geometry with rails long enough for a 30 s run at
/// 10 mm/s (the thesis does not give their length).
pub fn table_rails() -> CartesianConfig {
    let mut config = CartesianConfig::default();
    config.geometry.prismatic.max = 600.0;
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
}

/// The outcome of an experiment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableRun {
    pub samples: Vec<TableSample>,
    /// Why it ended early, if it did.
    pub stopped: Option<String>,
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

/// Run an experiment.
pub fn run_table_experiment(config: &TableSimConfig) -> Result<TableRun, String> {
    let (path, plant) = match config.path {
        TablePath::Line => (
            PathReference::Line {
                origin: Vec2::zeros(),
                direction: Vec2::new(1.0, 0.0),
                length: f64::INFINITY,
            },
            Plant::straight_line(config.v0, config.model_delta),
        ),
        TablePath::Arc { rho } => (
            PathReference::Arc {
                centre: Vec2::new(0.0, -rho),
                rho,
                start_angle: std::f64::consts::FRAC_PI_2,
                sweep: -std::f64::consts::TAU,
            },
            Plant::curvilinear(config.v0, config.model_delta, rho, [0.0, -rho]),
        ),
    };
    let plant = plant.map_err(|e| e.to_string())?;
    let law = PushLaw::for_plant(&plant, config.gains)
        .with_saturation(config.saturation)
        .map_err(|e| e.to_string())?;
    // The block with its corner at (0, d0) and its diagonal at φ0 from the path's tangent
    // (+x at the arc's top and along the line).
    let block = config.block;
    let heading = config.phi0;
    let angle = heading - std::f64::consts::FRAC_PI_4;
    let corner = Vec2::new(0.0, config.d0);
    let position = corner - rotation(angle) * block.contact_local();
    let start = Pose { position, angle };
    let mut world = SlidingWorld::new(block, start).map_err(|e| e.to_string())?;
    // The testbed's rails run along the path (X̂₀ = +x), the link starts along the
    // block's diagonal near the start of travel (Figs. 3.1, 3.2).
    let home = crate::arm::kinematics::JointPositions {
        d: config.cartesian.geometry.prismatic.min + 10.0,
        theta: heading,
    };
    let mut arm = ArmRig::placed(config.cartesian, world.pusher_point(&start), 0.0, home)?;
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
        if command.integrate {
            h += state.d * dt;
        }
        let p = world.pose;
        let c = world.contact_point();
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
    Ok(TableRun { samples, stopped })
}
