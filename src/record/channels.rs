//! The channels of a recording: their topics, schema names and JSON schemas
//! (docs/recording.md is the reference and must agree with this file).
//!
//! The tactile images, the pose overlay and the 3-D scene use Foxglove's schemas
//! (`foxglove.RawImage`, `foxglove.ImageAnnotations`, `foxglove.FrameTransform`,
//! `foxglove.SceneUpdate`), vendored verbatim from `@foxglove/schemas` 2.1.0 in
//! `schemas/` (its README), so they open in Foxglove as they are. Everything else is a
//! `reorient.*` schema written from the serde types of [`crate::telemetry::records`]; those
//! schemas forbid unknown fields, so a field added to a record without its schema fails
//! the schema tests instead of going unrecorded.
//!
//! This is the one definition of the channels: the MCAP recorder ([`super::writer`]) and
//! the live server (`crate::live`) both declare them from here and fill them from
//! [`super::encode::Encoder`].

use serde_json::{Value, json};

/// Schema encoding of every channel (MCAP well-known encoding).
pub const SCHEMA_ENCODING: &str = "jsonschema";
/// Message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "json";

/// One channel of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Channel {
    /// A frame's stamp, threshold and size; its pixels are on the two image channels.
    Frame,
    Bits,
    Raw,
    Pose,
    /// Drawn from the pose record; replay does not read it back.
    PoseOverlay,
    Cycle,
    Plan,
    Truth,
    Status,
    Stopped,
    /// A transit between the ends' pushers, at each of its phases.
    Transit,
    /// `foxglove.FrameTransform`s of the rig (world → gripper → pad → peg, pusher), in
    /// metres and radians ([`super::scene`]).
    Transforms,
    /// `foxglove.SceneUpdate`s: the pad, jaws, peg, pusher, plan and target.
    Scene,
    /// The device's own stamp of a frame (its wire sequence number and clock); written by
    /// `reorient scan --record` only, so it is not one of [`Channel::ALL`].
    Device,
}

impl Channel {
    /// The channels of a loop's telemetry. A recording declares a channel when its first
    /// message comes, so one with no data (`/tactile/raw` of a run without raw levels) is
    /// not in the file.
    pub const ALL: [Channel; 13] = [
        Channel::Frame,
        Channel::Bits,
        Channel::Raw,
        Channel::Pose,
        Channel::PoseOverlay,
        Channel::Cycle,
        Channel::Plan,
        Channel::Truth,
        Channel::Status,
        Channel::Stopped,
        Channel::Transit,
        Channel::Transforms,
        Channel::Scene,
    ];

    pub fn topic(self) -> &'static str {
        match self {
            Channel::Frame => "/tactile/frame",
            Channel::Bits => "/tactile/bits",
            Channel::Raw => "/tactile/raw",
            Channel::Pose => "/tactile/pose",
            Channel::PoseOverlay => "/tactile/pose_overlay",
            Channel::Cycle => "/control/cycle",
            Channel::Plan => "/plan",
            Channel::Truth => "/world/truth",
            Channel::Status => "/status",
            Channel::Stopped => "/supervisor/stopped",
            Channel::Transit => "/control/transit",
            Channel::Transforms => "/tf",
            Channel::Scene => "/scene",
            Channel::Device => "/tactile/device",
        }
    }

    pub fn schema_name(self) -> &'static str {
        match self {
            Channel::Frame => "reorient.Frame",
            Channel::Bits | Channel::Raw => "foxglove.RawImage",
            Channel::Pose => "reorient.Pose",
            Channel::PoseOverlay => "foxglove.ImageAnnotations",
            Channel::Cycle => "reorient.Cycle",
            Channel::Plan => "reorient.Plan",
            Channel::Truth => "reorient.Truth",
            Channel::Status => "reorient.Status",
            Channel::Stopped => "reorient.Stopped",
            Channel::Transit => "reorient.Transit",
            Channel::Transforms => "foxglove.FrameTransform",
            Channel::Scene => "foxglove.SceneUpdate",
            Channel::Device => "reorient.DeviceStamp",
        }
    }

    /// The channels a recording may hold besides [`Channel::ALL`].
    pub const OPTIONAL: [Channel; 1] = [Channel::Device];

    /// The channel recorded on `topic` with schema `schema`, if it is one of ours.
    pub fn of(topic: &str, schema: &str) -> Option<Channel> {
        Channel::ALL
            .into_iter()
            .chain(Channel::OPTIONAL)
            .find(|c| c.topic() == topic && c.schema_name() == schema)
    }

    /// The channel's JSON schema.
    pub fn schema(self) -> Value {
        let mut schema = match self {
            Channel::Frame => frame_schema(),
            Channel::Bits | Channel::Raw => official(RAW_IMAGE),
            Channel::Pose => pose_schema(),
            Channel::PoseOverlay => official(IMAGE_ANNOTATIONS),
            Channel::Transforms => official(FRAME_TRANSFORM),
            Channel::Scene => official(SCENE_UPDATE),
            Channel::Cycle => cycle_schema(),
            Channel::Plan => plan_schema(),
            Channel::Truth => truth_schema(),
            Channel::Status => status_schema(),
            Channel::Stopped => stopped_schema(),
            Channel::Transit => transit_schema(),
            Channel::Device => device_schema(),
        };
        if let Some(map) = schema.as_object_mut() {
            map.insert("title".into(), self.schema_name().into());
        }
        schema
    }
}

fn number() -> Value {
    json!({"type": "number"})
}

fn integer() -> Value {
    json!({"type": "integer", "minimum": 0})
}

fn string() -> Value {
    json!({"type": "string"})
}

fn boolean() -> Value {
    json!({"type": "boolean"})
}

fn nullable(schema: Value) -> Value {
    json!({"anyOf": [schema, {"type": "null"}]})
}

fn array(items: Value) -> Value {
    json!({"type": "array", "items": items})
}

/// A fixed-length array of numbers (a point, a pose).
fn numbers(n: usize) -> Value {
    json!({"type": "array", "items": number(), "minItems": n, "maxItems": n})
}

/// An object with exactly these properties, all required (serde writes every field).
fn strict(description: &str, properties: &[(&str, Value)]) -> Value {
    let required: Vec<&str> = properties.iter().map(|(k, _)| *k).collect();
    let props: serde_json::Map<String, Value> = properties
        .iter()
        .map(|(k, v)| ((*k).to_owned(), v.clone()))
        .collect();
    json!({
        "type": "object",
        "description": description,
        "properties": props,
        "required": required,
        "additionalProperties": false,
    })
}

fn time_field(description: &str) -> (&'static str, Value) {
    ("t", json!({"type": "number", "description": description}))
}

fn frame_schema() -> Value {
    strict(
        "A tactile frame as the loop received it; its pixels are the messages of the same \
         log time and sequence on /tactile/bits and (when has_raw) /tactile/raw",
        &[
            time_field("s on the loop's clock"),
            ("seq", integer()),
            ("rows", integer()),
            ("cols", integer()),
            ("threshold", integer()),
            ("has_raw", boolean()),
        ],
    )
}

fn device_schema() -> Value {
    strict(
        "The device's stamp of a frame recorded by `reorient scan --record`: same log time \
         and sequence as the frame's /tactile/frame message",
        &[
            time_field("s on the host's clock (the frame's t)"),
            ("seq", integer()),
            ("device_seq", integer()),
            (
                "device_time_s",
                json!({"type": "number", "description": "start of the scan, s on the device's clock"}),
            ),
        ],
    )
}

/// The official schemas, as `@foxglove/schemas` 2.1.0 publishes them (schemas/README.md).
const RAW_IMAGE: &str = include_str!("schemas/foxglove.RawImage.json");
const IMAGE_ANNOTATIONS: &str = include_str!("schemas/foxglove.ImageAnnotations.json");
const FRAME_TRANSFORM: &str = include_str!("schemas/foxglove.FrameTransform.json");
const SCENE_UPDATE: &str = include_str!("schemas/foxglove.SceneUpdate.json");

/// A vendored schema. They are files of this crate, checked to parse by the tests, so a
/// failure here is a broken build, not bad input.
fn official(text: &str) -> Value {
    serde_json::from_str(text).expect("a vendored Foxglove schema is valid JSON")
}

fn pose_schema() -> Value {
    let line = strict(
        "A line x cos θ + y sin θ = ρ in the pad frame",
        &[("rho_mm", number()), ("theta_rad", number())],
    );
    let summary = strict(
        "The pose estimate (telemetry::records::PoseSummary)",
        &[
            ("centre_mm", numbers(2)),
            ("angle_rad", number()),
            ("moments_angle_rad", number()),
            ("hough_angle_rad", nullable(number())),
            ("width_mm", nullable(number())),
            ("source", string()),
            ("confidence", number()),
            ("clipped", boolean()),
            ("area_mm2", number()),
            ("lines", array(line.clone())),
            ("footprint_lines", array(line)),
        ],
    );
    strict(
        "The pose stage's result for one frame (telemetry::records::PoseRecord)",
        &[
            time_field("s on the loop's clock"),
            ("seq", integer()),
            ("pose", nullable(summary)),
            ("no_pose", nullable(string())),
        ],
    )
}

fn cycle_schema() -> Value {
    strict(
        "One control cycle: states and command (telemetry::records::CycleRecord)",
        &[
            time_field("s on the loop's clock"),
            ("pose", numbers(3)),
            ("tip", numbers(2)),
            ("end", json!({"type": "string", "enum": ["minus", "plus"]})),
            ("phi", number()),
            ("d", number()),
            ("h", number()),
            ("theta", number()),
            ("saturated", boolean()),
            ("segment", integer()),
            ("segments", integer()),
            ("progress", number()),
            ("v0", number()),
            ("gains", numbers(3)),
            ("direction", numbers(2)),
            ("confidence", number()),
            ("latency_s", nullable(number())),
        ],
    )
}

fn plan_schema() -> Value {
    let step = strict(
        "One step of a plan (telemetry::records::StepRecord)",
        &[
            (
                "kind",
                json!({"type": "string", "enum": ["arc", "translation"]}),
            ),
            ("start", numbers(3)),
            ("end", numbers(3)),
            ("centre", nullable(numbers(2))),
            ("sweep_rad", number()),
            ("pushing_angle_rad", number()),
            ("path", array(numbers(2))),
        ],
    );
    strict(
        "A new plan (telemetry::records::PlanRecord)",
        &[
            time_field("s on the loop's clock"),
            ("strategy", string()),
            ("branch", string()),
            ("target", numbers(3)),
            ("steps", array(step)),
        ],
    )
}

fn truth_schema() -> Value {
    strict(
        "The simulated world's truth (telemetry::records::TruthRecord)",
        &[
            time_field("s on the loop's clock"),
            ("pose", numbers(3)),
            ("tip", numbers(2)),
            ("idle_tip", nullable(numbers(2))),
            ("outline", array(numbers(2))),
        ],
    )
}

fn status_schema() -> Value {
    strict(
        "The loop's health (telemetry::records::StatusRecord)",
        &[
            time_field("s on the loop's clock"),
            ("scanner", string()),
            ("board", string()),
            ("frames", integer()),
            ("scan_rate_hz", number()),
            ("latency_median_s", nullable(number())),
            ("latency_p99_s", nullable(number())),
            ("dropped_frames", integer()),
            ("lost_frames", integer()),
            ("paused", boolean()),
            ("telemetry_dropped", integer()),
        ],
    )
}

fn transit_schema() -> Value {
    let end = json!({"type": "string", "enum": ["minus", "plus"]});
    strict(
        "A phase of a transit between the ends' pushers (telemetry::records::TransitRecord)",
        &[
            time_field("s on the loop's clock"),
            ("from", end.clone()),
            ("to", end),
            (
                "phase",
                json!({"type": "string", "enum": ["retract", "travel", "approach", "arrived"]}),
            ),
            ("park", numbers(2)),
            ("approach", numbers(2)),
            ("contact", numbers(2)),
        ],
    )
}

fn stopped_schema() -> Value {
    // The reason is runtime::supervisor::StopReason, tagged by `reason`; its other fields
    // depend on the reason, so they are left open here and listed in docs/recording.md.
    let reason = json!({
        "type": "object",
        "properties": {"reason": {"type": "string", "enum": [
            "target_reached", "lost_contact", "low_confidence", "sensor_silent",
            "sensor_error", "board_error", "workspace_limit", "no_plan", "timeout", "target_missed",
            "emergency_stop", "operator_quit"
        ]}},
        "required": ["reason"]
    });
    strict(
        "The loop stopped (telemetry::records::StoppedRecord)",
        &[time_field("s on the loop's clock"), ("reason", reason)],
    )
}

/// Whether `value` conforms to `schema`, for the subset of JSON Schema used above (type,
/// properties, required, additionalProperties, items, min/maxItems, anyOf, oneOf/const,
/// enum, minimum, maximum). The first violation, with its path, otherwise.
pub fn conforms(value: &Value, schema: &Value) -> Result<(), String> {
    check(value, schema, "$")
}

fn check(value: &Value, schema: &Value, at: &str) -> Result<(), String> {
    if let Some(options) = schema.get("anyOf").or_else(|| schema.get("oneOf"))
        && let Some(options) = options.as_array()
        && !options.iter().any(|s| check(value, s, at).is_ok())
    {
        return Err(format!("{at}: {value} matches none of the alternatives"));
    }
    if let Some(c) = schema.get("const")
        && value != c
    {
        return Err(format!("{at}: {value} is not {c}"));
    }
    if let Some(allowed) = schema.get("enum").and_then(Value::as_array)
        && !allowed.contains(value)
    {
        return Err(format!("{at}: {value} is not one of {allowed:?}"));
    }
    if let Some(kind) = schema.get("type").and_then(Value::as_str) {
        check_type(value, kind, at)?;
    }
    if let Some(n) = value.as_f64() {
        let below = schema
            .get("minimum")
            .and_then(Value::as_f64)
            .is_some_and(|m| n < m);
        let above = schema
            .get("maximum")
            .and_then(Value::as_f64)
            .is_some_and(|m| n > m);
        if below || above {
            return Err(format!("{at}: {n} is out of range"));
        }
    }
    if let Some(map) = value.as_object() {
        check_object(map, schema, at)?;
    }
    if let Some(items) = value.as_array() {
        let n = items.len() as u64;
        let short = schema
            .get("minItems")
            .and_then(Value::as_u64)
            .is_some_and(|m| n < m);
        let long = schema
            .get("maxItems")
            .and_then(Value::as_u64)
            .is_some_and(|m| n > m);
        if short || long {
            return Err(format!("{at}: {n} items"));
        }
        if let Some(item) = schema.get("items") {
            for (k, v) in items.iter().enumerate() {
                check(v, item, &format!("{at}[{k}]"))?;
            }
        }
    }
    Ok(())
}

fn check_type(value: &Value, kind: &str, at: &str) -> Result<(), String> {
    let ok = match kind {
        "object" => value.is_object(),
        "array" => value.is_array(),
        "string" => value.is_string(),
        "boolean" => value.is_boolean(),
        "null" => value.is_null(),
        "number" => value.is_number(),
        "integer" => value.is_u64() || value.is_i64(),
        _ => false,
    };
    if ok {
        Ok(())
    } else {
        Err(format!("{at}: {value} is not of type {kind}"))
    }
}

fn check_object(
    map: &serde_json::Map<String, Value>,
    schema: &Value,
    at: &str,
) -> Result<(), String> {
    let properties = schema.get("properties").and_then(Value::as_object);
    for key in schema
        .get("required")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .filter_map(Value::as_str)
    {
        if !map.contains_key(key) {
            return Err(format!("{at}: missing `{key}`"));
        }
    }
    let closed = schema.get("additionalProperties") == Some(&Value::Bool(false));
    for (key, v) in map {
        match properties.and_then(|p| p.get(key)) {
            Some(s) => check(v, s, &format!("{at}.{key}"))?,
            None if closed => return Err(format!("{at}: unknown field `{key}`")),
            None => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_and_schema_names_identify_each_channel() {
        for c in Channel::ALL.into_iter().chain(Channel::OPTIONAL) {
            assert_eq!(Channel::of(c.topic(), c.schema_name()), Some(c));
            assert_eq!(c.schema()["title"], c.schema_name());
        }
        assert_eq!(Channel::of("/tactile/bits", "sensor_msgs/Image"), None);
    }

    #[test]
    fn the_vendored_schemas_parse_and_name_their_channel() {
        for c in [
            Channel::Bits,
            Channel::PoseOverlay,
            Channel::Transforms,
            Channel::Scene,
        ] {
            let s = c.schema();
            assert_eq!(s["title"], c.schema_name());
            assert_eq!(s["type"], "object");
            assert!(s["required"].as_array().is_some_and(|r| !r.is_empty()));
        }
    }

    #[test]
    fn the_checker_refuses_what_the_schemas_forbid() {
        let s = Channel::Truth.schema();
        let good = json!({"t": 0.5, "pose": [1, 2, 3], "tip": [0, 0], "idle_tip": null, "outline": [[0, 1]]});
        assert_eq!(conforms(&good, &s), Ok(()));
        let extra = json!({"t": 0.5, "pose": [1, 2, 3], "tip": [0, 0], "idle_tip": null, "outline": [], "x": 1});
        assert!(
            conforms(&extra, &s)
                .unwrap_err()
                .contains("unknown field `x`")
        );
        let short =
            json!({"t": 0.5, "pose": [1, 2], "tip": [0, 0], "idle_tip": null, "outline": []});
        assert!(conforms(&short, &s).unwrap_err().contains("$.pose"));
        let missing = json!({"t": 0.5, "pose": [1, 2, 3], "tip": [0, 0], "idle_tip": null});
        assert!(conforms(&missing, &s).unwrap_err().contains("outline"));
    }
}
