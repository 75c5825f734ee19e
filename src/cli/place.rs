//! `reorient place`: gains that put the closed-loop poles where asked.

use std::fmt::Write as _;

use clap::Args;
use serde::Serialize;

use reorient::control::Gains;
use reorient::control::analysis::analyse_loop;
use reorient::control::placement::place_plant_poles;

use super::output::{emit, emit_json};
use super::parse::{self, PoleList};
use super::plant_args::{
    JsonComplex, ModelKind, PlantArgs, PlantSummary, describe, format_complex_list, json_complex,
};

/// Feedback gains that place the closed-loop poles (Bass–Gura and Ackermann).
///
/// Computes the gains with Bass–Gura (eq. 4.10) and with Ackermann's formula, and checks
/// them by recomputing the closed-loop poles.
///
/// Two poles place (φ, d) with θ = −k_φ φ − k_d d (eq. 4.4); three add the integral state
/// (eq. 4.6). The pole set must be closed under complex conjugation. The printed
/// `--gains` can be passed to `reorient simulate`.
///
/// Example (the thesis's §4.3.1 example, s² + 2s + 2):
///   reorient place --model line --poles=-1+1i,-1-1i
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct PlaceArgs {
    /// Which model: `line` (chapter 4) or `curve` (chapter 6).
    #[arg(long, value_enum)]
    pub model: ModelKind,
    #[command(flatten)]
    pub plant: PlantArgs,
    /// Desired poles in 1/s, `P1,P2[,P3]`, each like `-2`, `-1+1i` or `-1-1i`.
    #[arg(long, value_parser = parse::pole_list, allow_hyphen_values = true)]
    pub poles: PoleList,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct PlaceReport {
    #[serde(flatten)]
    plant: PlantSummary,
    requested: Vec<JsonComplex>,
    gains: Vec<f64>,
    bass_gura: Vec<f64>,
    ackermann: Vec<f64>,
    achieved_poles: Vec<JsonComplex>,
    max_gain_difference: f64,
}

pub fn run(args: PlaceArgs) -> anyhow::Result<()> {
    let plant = args.plant.plant(args.model, [0.0, 0.0])?;
    let placement = place_plant_poles(&plant, &args.poles.0)?;
    let bass_gura: Vec<f64> = placement.bass_gura.iter().copied().collect();
    let ackermann: Vec<f64> = placement.ackermann.iter().copied().collect();
    let achieved = analyse_loop(&plant, &Gains::from_slice(&bass_gura)?)?.closed_loop;
    let difference = bass_gura
        .iter()
        .zip(&ackermann)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    if args.json {
        let report = PlaceReport {
            plant: PlantSummary::new(args.model, &plant),
            requested: json_complex(&args.poles.0),
            gains: bass_gura.clone(),
            bass_gura,
            ackermann,
            achieved_poles: json_complex(&achieved),
            max_gain_difference: difference,
        };
        return emit_json(&report, true);
    }
    let join = |values: &[f64]| {
        values
            .iter()
            .map(|v| format!("{v}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    let mut out = String::new();
    writeln!(out, "model: {}", describe(&plant))?;
    writeln!(
        out,
        "requested poles: {}",
        format_complex_list(&args.poles.0)
    )?;
    writeln!(
        out,
        "gains (Bass–Gura, eq. 4.10): --gains {}",
        join(&bass_gura)
    )?;
    writeln!(
        out,
        "gains (Ackermann):           --gains {}",
        join(&ackermann)
    )?;
    writeln!(out, "largest difference between the two: {difference:.3e}")?;
    writeln!(
        out,
        "closed-loop poles with these gains: {}",
        format_complex_list(&achieved)
    )?;
    emit(&out)
}
