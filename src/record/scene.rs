//! The rig as a 3-D scene for Foxglove: `foxglove.FrameTransform`s on `/tf` and
//! `foxglove.SceneUpdate`s on `/scene`, built from the telemetry records alone, in metres
//! and radians (REP 103: right-handed frames, x forward, z up).
//!
//! Frames:
//! - `world`: the rig's fixed frame; the gripper does not move in it (the arm pushes the
//!   peg inside a still grasp), so `world → gripper` is the identity.
//! - `gripper`: origin at the centre of the pad's face, axes as the pad's.
//! - `pad`: the pad frame S of ARCHITECTURE.md (origin at the outer corner of taxel
//!   (0, 0), x along columns, y along rows) made right-handed by z = x × y, the normal out
//!   of the pad's face toward the other jaw; `gripper → pad` is a translation by half
//!   the pad's side in −x and −y.
//! - `peg`, `pusher`: the simulated truth ([`TruthRecord`]): the peg's centre and axis
//!   angle, and the pusher's tip, at the peg's mid-thickness above the pad.
//! - `peg_estimate`, `pusher_estimate`: what the loop sees ([`CycleRecord`]): its pose
//!   estimate and the tip from the arm's encoders.
//!
//! The records carry no thickness, so the peg's section is taken as square (its width,
//! from the truth's outline: the default peg is ¼" square stock). Until a truth record
//! gives the outline, the peg's width is 6.35 mm.
//!
//! What comes from which record: a truth record moves `peg` and `pusher`; a cycle record
//! moves the estimates; a plan record draws the plan (each step's sampled peg-centre
//! path, arcs blue, translations orange) and the target (an arrow along its axis). A
//! status record (about 10 Hz) re-sends the fixed transforms and every entity, so a
//! viewer that joins late (the live server has no history) has the whole scene within a
//! tenth of a second. Entities are frame-locked to their frames and live until replaced.

use serde_json::{Value, json};

use super::channels::Channel;
use crate::tactile::{PAD_PITCH_MM, PAD_TAXELS};
use crate::telemetry::Telemetry;
use crate::telemetry::records::{CycleRecord, PlanRecord, TruthRecord};

/// Metres per millimetre: every length leaves this module in metres.
const M_PER_MM: f64 = 1e-3;
/// The peg's width until a truth record gives it (the default peg, ¼").
const DEFAULT_PEG_WIDTH_MM: f64 = 6.35;
/// The pusher's drawn diameter (a marker: the records carry no size for it).
const PUSHER_DIAMETER_MM: f64 = 3.0;
/// The pad's drawn thickness, below its face, and the jaws' behind it.
const PAD_THICKNESS_MM: f64 = 1.0;
const JAW_THICKNESS_MM: f64 = 8.0;
/// How far the jaws reach beyond the pad on each side.
const JAW_MARGIN_MM: f64 = 5.0;
/// The drawn target arrow's length when the peg's length is not known.
const TARGET_ARROW_MM: f64 = 20.0;

/// The frame names.
pub const WORLD: &str = "world";
pub const GRIPPER: &str = "gripper";
pub const PAD: &str = "pad";
pub const PEG: &str = "peg";
pub const PUSHER: &str = "pusher";
/// The rig's other pusher (a pusher at each end), waiting or in transit.
pub const IDLE_PUSHER: &str = "idle_pusher";
pub const PEG_ESTIMATE: &str = "peg_estimate";
pub const PUSHER_ESTIMATE: &str = "pusher_estimate";

fn pad_side_mm() -> f64 {
    PAD_TAXELS as f64 * PAD_PITCH_MM
}

/// The scene's state between records: what the last truth, cycle and plan said.
#[derive(Debug, Clone, Default)]
pub struct SceneBuilder {
    /// The peg's length and width (mm), from the last truth's outline.
    peg_size_mm: Option<[f64; 2]>,
    seen_truth: bool,
    seen_idle: bool,
    seen_cycle: bool,
    plan: Option<PlanRecord>,
}

/// A message of the scene: its channel and JSON.
pub type SceneMessage = (Channel, Value);

impl SceneBuilder {
    pub fn new() -> Self {
        Self::default()
    }

    /// The scene's messages for `record`, stamped `stamp` (a Foxglove `time`).
    pub fn messages(&mut self, record: &Telemetry, stamp: &Value) -> Vec<SceneMessage> {
        match record {
            Telemetry::Truth(r) => self.truth(r, stamp),
            Telemetry::Cycle(r) => self.cycle(r, stamp),
            Telemetry::Plan(r) => {
                self.plan = Some(r.clone());
                vec![(Channel::Scene, scene_update(self.plan_entities(stamp)))]
            }
            Telemetry::Status(_) => {
                let mut out: Vec<SceneMessage> = [
                    transform(stamp, WORLD, GRIPPER, [0.0; 3], 0.0),
                    transform(
                        stamp,
                        GRIPPER,
                        PAD,
                        [-0.5 * pad_side_mm(), -0.5 * pad_side_mm(), 0.0],
                        0.0,
                    ),
                ]
                .into_iter()
                .map(|t| (Channel::Transforms, t))
                .collect();
                let mut entities = self.rig_entities(stamp);
                entities.extend(self.plan_entities(stamp));
                out.push((Channel::Scene, scene_update(entities)));
                out
            }
            Telemetry::Frame(_)
            | Telemetry::Pose(_)
            | Telemetry::Stopped(_)
            | Telemetry::Transit(_) => Vec::new(),
        }
    }

    fn width_mm(&self) -> f64 {
        self.peg_size_mm.map_or(DEFAULT_PEG_WIDTH_MM, |[_, w]| w)
    }

    fn truth(&mut self, r: &TruthRecord, stamp: &Value) -> Vec<SceneMessage> {
        if let Some(size) = outline_size(r.outline.as_slice(), r.pose[2]) {
            self.peg_size_mm = Some(size);
        }
        self.seen_truth = true;
        let z = 0.5 * self.width_mm();
        let mut out = vec![
            (
                Channel::Transforms,
                transform(stamp, PAD, PEG, [r.pose[0], r.pose[1], z], r.pose[2]),
            ),
            (
                Channel::Transforms,
                transform(stamp, PAD, PUSHER, [r.tip[0], r.tip[1], z], 0.0),
            ),
        ];
        if let Some(tip) = r.idle_tip {
            self.seen_idle = true;
            out.push((
                Channel::Transforms,
                transform(stamp, PAD, IDLE_PUSHER, [tip[0], tip[1], z], 0.0),
            ));
        }
        out
    }

    fn cycle(&mut self, r: &CycleRecord, stamp: &Value) -> Vec<SceneMessage> {
        self.seen_cycle = true;
        let z = 0.5 * self.width_mm();
        vec![
            (
                Channel::Transforms,
                transform(
                    stamp,
                    PAD,
                    PEG_ESTIMATE,
                    [r.pose[0], r.pose[1], z],
                    r.pose[2],
                ),
            ),
            (
                Channel::Transforms,
                transform(stamp, PAD, PUSHER_ESTIMATE, [r.tip[0], r.tip[1], z], 0.0),
            ),
        ]
    }

    /// The pad, the jaws, and the peg and pusher once their frames exist.
    fn rig_entities(&self, stamp: &Value) -> Vec<Value> {
        let side = pad_side_mm();
        let width = self.width_mm();
        let jaw_side = side + 2.0 * JAW_MARGIN_MM;
        let grey = color(0.55, 0.55, 0.6, 1.0);
        let mut out = vec![
            Entity::new(stamp, PAD, "pad")
                .cube(
                    [0.5 * side, 0.5 * side, -0.5 * PAD_THICKNESS_MM],
                    [side, side, PAD_THICKNESS_MM],
                    color(0.15, 0.35, 0.2, 1.0),
                )
                .json(),
            // The pad's jaw behind it, and the other jaw across the peg (translucent so
            // the peg shows through).
            Entity::new(stamp, GRIPPER, "jaws")
                .cube(
                    [0.0, 0.0, -PAD_THICKNESS_MM - 0.5 * JAW_THICKNESS_MM],
                    [jaw_side, jaw_side, JAW_THICKNESS_MM],
                    grey.clone(),
                )
                .cube(
                    [0.0, 0.0, width + 0.5 * JAW_THICKNESS_MM],
                    [jaw_side, jaw_side, JAW_THICKNESS_MM],
                    color(0.55, 0.55, 0.6, 0.25),
                )
                .json(),
        ];
        if self.seen_truth {
            let [length, width] = self.peg_size_mm.unwrap_or([0.0, width]);
            out.push(
                Entity::new(stamp, PEG, "peg")
                    .cube([0.0; 3], [length, width, width], color(0.85, 0.6, 0.2, 1.0))
                    .json(),
            );
            out.push(
                Entity::new(stamp, PUSHER, "pusher")
                    .sphere(PUSHER_DIAMETER_MM, color(0.9, 0.1, 0.1, 1.0))
                    .json(),
            );
        }
        if self.seen_idle {
            out.push(
                Entity::new(stamp, IDLE_PUSHER, "idle_pusher")
                    .sphere(PUSHER_DIAMETER_MM, color(0.9, 0.5, 0.5, 0.6))
                    .json(),
            );
        }
        if self.seen_cycle {
            let length = self.peg_size_mm.map_or(TARGET_ARROW_MM, |[l, _]| l);
            out.push(
                Entity::new(stamp, PEG_ESTIMATE, "peg_estimate")
                    .arrow(
                        [-0.5 * length, 0.0, 0.0],
                        0.0,
                        length,
                        color(0.2, 0.8, 1.0, 1.0),
                    )
                    .json(),
            );
            out.push(
                Entity::new(stamp, PUSHER_ESTIMATE, "pusher_estimate")
                    .sphere(PUSHER_DIAMETER_MM, color(0.2, 0.8, 1.0, 0.6))
                    .json(),
            );
        }
        out
    }

    /// The last plan's paths and its target.
    fn plan_entities(&self, stamp: &Value) -> Vec<Value> {
        let Some(plan) = &self.plan else {
            return Vec::new();
        };
        let z = 0.5 * self.width_mm();
        let mut paths = Entity::new(stamp, PAD, "plan");
        for step in &plan.steps {
            let rgb = if step.kind == "arc" {
                color(0.3, 0.5, 1.0, 1.0)
            } else {
                color(1.0, 0.55, 0.1, 1.0)
            };
            let points: Vec<[f64; 3]> = step.path.iter().map(|p| [p[0], p[1], z]).collect();
            paths = paths.line_strip(&points, rgb);
        }
        let length = self.peg_size_mm.map_or(TARGET_ARROW_MM, |[l, _]| l);
        let [x, y, angle] = plan.target;
        // The arrow runs along the target's axis, centred on its centre.
        let (c, s) = (angle.cos(), angle.sin());
        let target = Entity::new(stamp, PAD, "target").arrow(
            [x - 0.5 * length * c, y - 0.5 * length * s, z],
            angle,
            length,
            color(0.2, 1.0, 0.3, 1.0),
        );
        vec![paths.json(), target.json()]
    }
}

/// The peg's length and width (mm) from its outline: the extents of its corners along
/// its axis (at `angle`) and across it.
fn outline_size(outline: &[[f64; 2]], angle: f64) -> Option<[f64; 2]> {
    if outline.len() < 3 {
        return None;
    }
    let (c, s) = (angle.cos(), angle.sin());
    let extent = |f: &dyn Fn(&[f64; 2]) -> f64| {
        let (lo, hi) = outline
            .iter()
            .map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        hi - lo
    };
    let length = extent(&|p| p[0] * c + p[1] * s);
    let width = extent(&|p| -p[0] * s + p[1] * c);
    (length.is_finite() && width.is_finite() && width > 0.0).then_some([length, width])
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

/// A rotation by `yaw` about z as a unit quaternion.
fn yaw_quaternion(yaw: f64) -> Value {
    let half = 0.5 * yaw;
    json!({"x": 0.0, "y": 0.0, "z": half.sin(), "w": half.cos()})
}

fn vector_m(mm: [f64; 3]) -> Value {
    json!({"x": mm[0] * M_PER_MM, "y": mm[1] * M_PER_MM, "z": mm[2] * M_PER_MM})
}

/// A pose at `mm` turned by `yaw` about z.
fn pose_m(mm: [f64; 3], yaw: f64) -> Value {
    json!({"position": vector_m(mm), "orientation": yaw_quaternion(yaw)})
}

/// A `foxglove.FrameTransform`: `child`'s origin at `mm` in `parent`, turned by `yaw`.
fn transform(stamp: &Value, parent: &str, child: &str, mm: [f64; 3], yaw: f64) -> Value {
    json!({
        "timestamp": stamp,
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": vector_m(mm),
        "rotation": yaw_quaternion(yaw),
    })
}

fn scene_update(entities: Vec<Value>) -> Value {
    json!({"deletions": [], "entities": entities})
}

/// A `foxglove.SceneEntity` being assembled (every field the schema requires).
struct Entity {
    value: Value,
}

impl Entity {
    fn new(stamp: &Value, frame_id: &str, id: &str) -> Self {
        Self {
            value: json!({
                "timestamp": stamp,
                "frame_id": frame_id,
                "id": id,
                "lifetime": {"sec": 0, "nsec": 0},
                "frame_locked": true,
                "metadata": [],
                "arrows": [], "cubes": [], "spheres": [], "cylinders": [],
                "lines": [], "triangles": [], "texts": [], "models": [],
            }),
        }
    }

    fn push(mut self, kind: &str, primitive: Value) -> Self {
        if let Some(list) = self.value[kind].as_array_mut() {
            list.push(primitive);
        }
        self
    }

    fn cube(self, centre_mm: [f64; 3], size_mm: [f64; 3], rgba: Value) -> Self {
        self.push(
            "cubes",
            json!({"pose": pose_m(centre_mm, 0.0), "size": vector_m(size_mm), "color": rgba}),
        )
    }

    fn sphere(self, diameter_mm: f64, rgba: Value) -> Self {
        self.push(
            "spheres",
            json!({
                "pose": pose_m([0.0; 3], 0.0),
                "size": vector_m([diameter_mm; 3]),
                "color": rgba,
            }),
        )
    }

    /// An arrow from `tail_mm` along `yaw`, `length_mm` long overall.
    fn arrow(self, tail_mm: [f64; 3], yaw: f64, length_mm: f64, rgba: Value) -> Self {
        let head = 0.2 * length_mm;
        self.push(
            "arrows",
            json!({
                "pose": pose_m(tail_mm, yaw),
                "shaft_length": (length_mm - head) * M_PER_MM,
                "shaft_diameter": 1.0 * M_PER_MM,
                "head_length": head * M_PER_MM,
                "head_diameter": 2.5 * M_PER_MM,
                "color": rgba,
            }),
        )
    }

    fn line_strip(self, points_mm: &[[f64; 3]], rgba: Value) -> Self {
        let points: Vec<Value> = points_mm.iter().map(|&p| vector_m(p)).collect();
        self.push(
            "lines",
            json!({
                "type": 0,
                "pose": pose_m([0.0; 3], 0.0),
                "thickness": 2.0,
                "scale_invariant": true,
                "points": points,
                "color": rgba,
                "colors": [],
                "indices": [],
            }),
        )
    }

    fn json(self) -> Value {
        self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::channels::conforms;
    use crate::telemetry::records::{StatusRecord, StepRecord};

    fn stamp() -> Value {
        json!({"sec": 1_700_000_000u64, "nsec": 5})
    }

    fn status() -> Telemetry {
        Telemetry::Status(StatusRecord {
            t: 0.1,
            scanner: "sim: active".into(),
            board: "sim: active".into(),
            frames: 1,
            scan_rate_hz: 100.0,
            latency_median_s: None,
            latency_p99_s: None,
            dropped_frames: 0,
            lost_frames: 0,
            paused: false,
            telemetry_dropped: 0,
        })
    }

    /// A peg 76.2 × 6.35 mm at (30, 25) mm turned 30°, its corners written out here.
    fn truth() -> TruthRecord {
        let (a, hl, hw) = (30f64.to_radians(), 38.1, 3.175);
        let (c, s) = (a.cos(), a.sin());
        let corner = |u: f64, v: f64| [30.0 + u * c - v * s, 25.0 + u * s + v * c];
        TruthRecord {
            t: 0.2,
            pose: [30.0, 25.0, a],
            tip: [1.0, 2.0],
            idle_tip: None,
            outline: vec![
                corner(-hl, -hw),
                corner(hl, -hw),
                corner(hl, hw),
                corner(-hl, hw),
            ],
        }
    }

    #[test]
    fn transforms_are_in_metres_and_quaternions_of_the_yaw() {
        let mut scene = SceneBuilder::new();
        let out = scene.messages(&Telemetry::Truth(truth()), &stamp());
        assert_eq!(out.len(), 2);
        let (channel, peg) = &out[0];
        assert_eq!(*channel, Channel::Transforms);
        assert_eq!(conforms(peg, &Channel::Transforms.schema()), Ok(()));
        assert_eq!(peg["parent_frame_id"], PAD);
        assert_eq!(peg["child_frame_id"], PEG);
        let t = &peg["translation"];
        // 30 mm, 25 mm, half of 6.35 mm: to 1e-12 m (float rounding of the mm → m product)
        for (key, want) in [("x", 0.030), ("y", 0.025), ("z", 0.003_175)] {
            assert!(
                (t[key].as_f64().unwrap() - want).abs() < 1e-12,
                "{key}: {t}"
            );
        }
        // q = (0, 0, sin 15°, cos 15°), written out: 0.258819045…, 0.965925826…
        let q = &peg["rotation"];
        assert!((q["z"].as_f64().unwrap() - 0.258_819_045_102_520_7).abs() < 1e-12);
        assert!((q["w"].as_f64().unwrap() - 0.965_925_826_289_068_3).abs() < 1e-12);
    }

    #[test]
    fn the_peg_is_sized_from_its_outline_and_every_update_conforms() {
        let mut scene = SceneBuilder::new();
        let before = scene.messages(&status(), &stamp());
        // Before any truth: the fixed transforms and the pad and jaws only.
        let ids = |msgs: &[SceneMessage]| -> Vec<String> {
            msgs.iter()
                .filter(|(c, _)| *c == Channel::Scene)
                .flat_map(|(_, v)| v["entities"].as_array().unwrap().clone())
                .map(|e| e["id"].as_str().unwrap().to_owned())
                .collect()
        };
        assert_eq!(ids(&before), ["pad", "jaws"]);
        scene.messages(&Telemetry::Truth(truth()), &stamp());
        let plan = PlanRecord {
            t: 0.3,
            strategy: "one_step".into(),
            branch: "b".into(),
            target: [35.0, 25.0, 0.0],
            steps: vec![StepRecord {
                kind: "arc".into(),
                start: [30.0, 25.0, 0.5],
                end: [35.0, 25.0, 0.0],
                centre: Some([0.0, 0.0]),
                sweep_rad: -0.5,
                pushing_angle_rad: 0.1,
                path: vec![[30.0, 25.0], [32.0, 25.0], [35.0, 25.0]],
            }],
        };
        scene.messages(&Telemetry::Plan(plan), &stamp());
        let after = scene.messages(&status(), &stamp());
        assert_eq!(
            ids(&after),
            ["pad", "jaws", "peg", "pusher", "plan", "target"]
        );
        for (channel, value) in &after {
            assert_eq!(conforms(value, &channel.schema()), Ok(()), "{value}");
        }
        let update = &after.last().unwrap().1;
        let peg = &update["entities"][2]["cubes"][0]["size"];
        // 76.2 × 6.35 × 6.35 mm in metres, to float rounding.
        for (key, want) in [("x", 0.0762), ("y", 0.00635), ("z", 0.00635)] {
            assert!(
                (peg[key].as_f64().unwrap() - want).abs() < 1e-12,
                "{key}: {peg}"
            );
        }
        let path = &update["entities"][4]["lines"][0]["points"];
        assert!((path[2]["x"].as_f64().unwrap() - 0.035).abs() < 1e-12);
    }
}
