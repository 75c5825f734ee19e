//! A recording's metadata: MCAP metadata records, each a name with string keys and values.
//!
//! The writer adds two of its own: `reorient` at the start (the program and its version,
//! the recording format) and `recorder` at the end (records written, records dropped).
//! Callers add theirs — by convention `config` (the run's settings) and `calibration`
//! (the sensor's threshold and creep law). A structured value is stored one top-level
//! field per key, each value as JSON text, so Foxglove's metadata view lists the fields
//! and [`Metadata::json`] rebuilds the value.

use std::collections::BTreeMap;

use serde::Serialize;
use serde_json::{Value, json};

use crate::runtime::scenario::{Scenario, Sensing};
use crate::telemetry::records::pose_array;
use crate::world::peg::{InGraspPeg, PegContact};

/// The writer's record at the start of every recording.
pub const REORIENT_RECORD: &str = "reorient";
/// The writer's record at the end.
pub const RECORDER_RECORD: &str = "recorder";
/// The version of the channel layout this code writes (docs/recording.md).
pub const FORMAT_VERSION: &str = "1";

/// Named records of string keys and values.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Metadata {
    records: BTreeMap<String, BTreeMap<String, String>>,
}

impl Metadata {
    pub fn new() -> Self {
        Self::default()
    }

    /// Add (or replace) the record `name`.
    pub fn with(mut self, name: &str, map: BTreeMap<String, String>) -> Self {
        self.records.insert(name.to_owned(), map);
        self
    }

    /// Add the record `name` holding `value`: an object one field per key (as JSON text),
    /// anything else under the key `value`.
    pub fn with_json(self, name: &str, value: &impl Serialize) -> Result<Self, String> {
        let value = serde_json::to_value(value).map_err(|e| format!("metadata {name}: {e}"))?;
        let map = match value {
            Value::Object(fields) => fields
                .into_iter()
                .map(|(k, v)| (k, v.to_string()))
                .collect(),
            other => BTreeMap::from([("value".to_owned(), other.to_string())]),
        };
        Ok(self.with(name, map))
    }

    pub fn records(&self) -> &BTreeMap<String, BTreeMap<String, String>> {
        &self.records
    }

    pub fn get(&self, name: &str) -> Option<&BTreeMap<String, String>> {
        self.records.get(name)
    }

    /// The value a record made by [`Self::with_json`] holds (fields that are not JSON are
    /// taken as strings).
    pub fn json(&self, name: &str) -> Option<Value> {
        let map = self.records.get(name)?;
        let field =
            |v: &String| serde_json::from_str(v).unwrap_or_else(|_| Value::String(v.clone()));
        if map.len() == 1
            && let Some(v) = map.get("value")
        {
            return Some(field(v));
        }
        Some(Value::Object(
            map.iter().map(|(k, v)| (k.clone(), field(v))).collect(),
        ))
    }

    pub(crate) fn insert(&mut self, name: String, map: BTreeMap<String, String>) {
        self.records.insert(name, map);
    }

    /// The `reorient` record: who wrote the file.
    pub(crate) fn program_record() -> BTreeMap<String, String> {
        BTreeMap::from([
            ("program".to_owned(), "reorient".to_owned()),
            ("version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
            ("format".to_owned(), FORMAT_VERSION.to_owned()),
        ])
    }
}

/// The `config` metadata of a simulated peg run: the world, the start and target, the
/// sequencer's settings and how the loop sees the peg. The peg's fields are what
/// [`crate::record::reprocess::peg_from_session`] reads back.
pub fn peg_sim_config(config: &Scenario) -> Value {
    let (sensing, array_seed) = match &config.sensing {
        Sensing::Ideal => ("ideal", None),
        Sensing::Tactile(sim) => ("tactile", Some(sim.array.seed)),
    };
    let r = &config.reorient;
    json!({
        "world": "in-grasp peg",
        "peg": peg_json(&config.peg),
        "start": pose_array(&config.start),
        "target": pose_array(&config.target),
        "strategy": r.strategy.name(),
        "v0_mm_s": r.v0,
        "saturation_deg": r.saturation.to_degrees(),
        "band_deg": [r.band.0.to_degrees(), r.band.1.to_degrees()],
        "control_dt_s": config.control_dt,
        "physics_substeps": config.physics_substeps,
        "sensing": sensing,
        "array_seed": array_seed,
    })
}

/// The peg's fields of a `config` record.
pub fn peg_json(peg: &InGraspPeg) -> Value {
    let contact = match peg.contact {
        PegContact::End => "end",
        PegContact::Corner(s) if s > 0 => "corner+1",
        PegContact::Corner(_) => "corner-1",
    };
    json!({
        "width_mm": peg.width_mm,
        "length_mm": peg.length_mm,
        "grip_load_n": peg.grip_load_n,
        "contact": contact,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn structured_values_round_trip_field_by_field() {
        let config = json!({"seed": 7, "sensing": "tactile", "gains": [-10.0, -0.1]});
        let m = Metadata::new().with_json("config", &config).unwrap();
        assert_eq!(m.get("config").unwrap()["seed"], "7");
        assert_eq!(m.json("config"), Some(config));
        let m = m.with_json("threshold", &27).unwrap();
        assert_eq!(m.json("threshold"), Some(json!(27)));
        assert_eq!(m.json("absent"), None);
    }
}
