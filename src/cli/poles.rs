//! `reorient poles`: the closed-loop poles for given gains.

use std::fmt::Write as _;

use clap::Args;
use serde::Serialize;

use reorient::control::Gains;
use reorient::control::analysis::{analyse_loop, sampled_closed_loop_poles, spectral_radius};

use super::output::{emit, emit_json};
use super::parse;
use super::plant_args::{
    JsonComplex, ModelKind, PlantArgs, PlantSummary, describe, format_complex, format_complex_list,
    json_complex,
};

/// Closed-loop poles, controllability and observability for given gains.
///
/// With two gains the closed loop is eq. 4.5 (line) or eq. 6.8 (curve); with three, the
/// integral state h = ∫d dt is added (eq. 4.9; eq. 6.8 plus h). Also prints whether the
/// system is controllable (rank of Q, eqs. 4.2 / 6.2) and observable (rank of N with both
/// states measured, eqs. 4.3 / 6.4).
///
/// With --dt, also the z-plane poles of the sampled loop (state sampled every dt seconds,
/// input held between samples, as `reorient simulate` does); it is stable when all lie
/// inside the unit circle.
///
/// Examples (straight-line simulation 1 of the thesis; simulation 3 sampled at 0.5 s):
///   reorient poles --model line --gains -10,-0.07,-0.0007
///   reorient poles --model line --gains -20,-0.07,-0.0007 --dt 0.5
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct PolesArgs {
    /// Which model: `line` (chapter 4) or `curve` (chapter 6).
    #[arg(long, value_enum)]
    pub model: ModelKind,
    #[command(flatten)]
    pub plant: PlantArgs,
    /// Feedback gains `KPHI,KD[,KI]` of θ = −k_φ φ − k_d d − k_i ∫d dt (rad/rad, rad/mm,
    /// rad/(mm·s)), as in the thesis (e.g. -10,-0.07,-0.0007).
    #[arg(long, value_parser = parse::gains, allow_hyphen_values = true)]
    pub gains: Gains,
    /// Also analyse the loop sampled every DT seconds with the input held (z-plane poles);
    /// DT in [0.000001, 100].
    #[arg(long, value_parser = parse::number_in("the sampling step DT", 1e-6, 100.0), allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct SampledReport {
    dt: f64,
    poles: Vec<JsonComplex>,
    spectral_radius: f64,
    stable: bool,
}

#[derive(Serialize)]
struct PolesReport {
    #[serde(flatten)]
    plant: PlantSummary,
    gains: Vec<f64>,
    order: usize,
    poles: Vec<JsonComplex>,
    open_loop_poles: Vec<JsonComplex>,
    controllable: bool,
    observable: bool,
    sampled: Option<SampledReport>,
}

pub fn run(args: PolesArgs) -> anyhow::Result<()> {
    let plant = args.plant.plant(args.model, [0.0, 0.0])?;
    let analysis = analyse_loop(&plant, &args.gains)?;
    let sampled = match args.dt {
        Some(dt) => {
            let poles = sampled_closed_loop_poles(&plant, &args.gains, dt)?;
            let radius = spectral_radius(&poles);
            Some(SampledReport {
                dt,
                spectral_radius: radius,
                stable: radius < 1.0,
                poles: json_complex(&poles),
            })
        }
        None => None,
    };
    if args.json {
        let report = PolesReport {
            plant: PlantSummary::new(args.model, &plant),
            gains: args.gains.row().iter().copied().collect(),
            order: analysis.order,
            poles: json_complex(&analysis.closed_loop),
            open_loop_poles: json_complex(&analysis.open_loop),
            controllable: analysis.controllable,
            observable: analysis.observable,
            sampled,
        };
        return emit_json(&report, true);
    }
    let state = if analysis.order == 3 {
        "φ, d, h"
    } else {
        "φ, d"
    };
    let mut out = String::new();
    writeln!(out, "model: {}", describe(&plant))?;
    writeln!(out, "order: {} (state {state})", analysis.order)?;
    writeln!(
        out,
        "open-loop poles:   {}",
        format_complex_list(&analysis.open_loop)
    )?;
    writeln!(
        out,
        "closed-loop poles: {}",
        format_complex_list(&analysis.closed_loop)
    )?;
    writeln!(out, "controllable: {}", yes_no(analysis.controllable))?;
    writeln!(out, "observable:   {}", yes_no(analysis.observable))?;
    if let Some(sampled) = sampled {
        let poles: Vec<String> = sampled
            .poles
            .iter()
            .map(|p| format_complex(&nalgebra::Complex::new(p.re, p.im)))
            .collect();
        writeln!(
            out,
            "sampled every {} s, z-plane poles: {}",
            sampled.dt,
            poles.join(", ")
        )?;
        let verdict = if sampled.stable { "stable" } else { "UNSTABLE" };
        writeln!(
            out,
            "largest |z| = {:.4}: the sampled loop is {verdict}",
            sampled.spectral_radius
        )?;
    }
    emit(&out)
}

fn yes_no(flag: bool) -> &'static str {
    if flag { "yes" } else { "no" }
}
