//! Flags shared by `poles`, `place` and `simulate`: which model and its parameters, and
//! how complex numbers are printed.

use clap::{Args, ValueEnum};
use nalgebra::Complex;
use serde::Serialize;

use reorient::plant::Plant;

use super::parse;

/// The path the object is pushed along.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// Straight line (thesis ch. 4, eqs. 2.19–2.23).
    Line,
    /// Arc of radius ρ (thesis ch. 6, eqs. 2.24–2.28).
    Curve,
}

/// The range of V0 (mm/s) the command line accepts: a pushing arm's speeds with wide
/// margins (the thesis pushes at 5–10 mm/s). Far outside, the state matrices' entries
/// (V0², V0/ρ²) overflow or underflow f64.
pub const V0_RANGE: (f64, f64) = (1e-3, 1e3);
/// The range of δ (mm) accepted.
pub const DELTA_RANGE: (f64, f64) = (1e-2, 1e4);
/// The range of ρ (mm) accepted: from a tenth of a millimetre to a kilometre (the arc is a
/// line long before that).
pub const RHO_RANGE: (f64, f64) = (1e-1, 1e6);

/// The plant parameters. The defaults are the values that reproduce the thesis's printed
/// closed-loop poles (V0 = 10 mm/s, δ = 35 mm, ρ = 200 mm).
#[derive(Debug, Clone, Args)]
pub struct PlantArgs {
    /// Pushing speed V0 in mm/s, in [0.001, 1000].
    #[arg(long, default_value_t = 10.0, value_parser = parse::number_in("V0", V0_RANGE.0, V0_RANGE.1), allow_hyphen_values = true)]
    pub v0: f64,
    /// δ in mm: distance along the pure translation line from the contact point to the
    /// straight-line approximation of the rotation-centre locus; in [0.01, 10000].
    #[arg(long, default_value_t = 35.0, value_parser = parse::number_in("δ", DELTA_RANGE.0, DELTA_RANGE.1), allow_hyphen_values = true)]
    pub delta: f64,
    /// ρ in mm: radius of the desired arc (curve only; refused with the line); in
    /// [0.1, 1000000]. Default 200.
    #[arg(long, value_parser = parse::number_in("ρ", RHO_RANGE.0, RHO_RANGE.1), allow_hyphen_values = true)]
    pub rho: Option<f64>,
}

/// ρ (mm) when `--rho` is not given.
pub const DEFAULT_RHO: f64 = 200.0;

impl PlantArgs {
    /// The plant for `model`; the arc about `centre` (mm). A `--rho` given with the line
    /// model is refused: it would silently do nothing.
    pub fn plant(&self, model: ModelKind, centre: [f64; 2]) -> anyhow::Result<Plant> {
        Ok(match model {
            ModelKind::Line => {
                curve_only(self.rho.is_some(), "--rho")?;
                Plant::straight_line(self.v0, self.delta)?
            }
            ModelKind::Curve => {
                Plant::curvilinear(self.v0, self.delta, self.rho.unwrap_or(DEFAULT_RHO), centre)?
            }
        })
    }
}

/// Refuse `flag`, given with the line model, that only the curve model reads.
pub fn curve_only(given: bool, flag: &str) -> anyhow::Result<()> {
    if given {
        anyhow::bail!("{flag} applies only to the curve model; the straight line has no arc");
    }
    Ok(())
}

/// The plant parameters as reported in JSON.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct PlantSummary {
    pub model: ModelKind,
    pub v0: f64,
    pub delta: f64,
    pub rho: Option<f64>,
}

impl PlantSummary {
    pub fn new(model: ModelKind, plant: &Plant) -> Self {
        Self {
            model,
            v0: plant.v0(),
            delta: plant.delta(),
            rho: plant.rho(),
        }
    }
}

/// A complex number in JSON.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct JsonComplex {
    pub re: f64,
    pub im: f64,
}

impl From<&Complex<f64>> for JsonComplex {
    fn from(c: &Complex<f64>) -> Self {
        Self { re: c.re, im: c.im }
    }
}

/// Complex numbers for JSON.
pub fn json_complex(values: &[Complex<f64>]) -> Vec<JsonComplex> {
    values.iter().map(JsonComplex::from).collect()
}

/// A complex number for a table, like `-1.005212+0.990217i` or `-2.064109`, to six
/// decimals; a part that rounds to zero prints as 0 (not -0.000000), and a zero imaginary
/// part is left out.
pub fn format_complex(c: &Complex<f64>) -> String {
    let clean = |x: f64| if x.abs() < 5e-7 { 0.0 } else { x };
    let (re, im) = (clean(c.re), clean(c.im));
    if im == 0.0 {
        format!("{re:.6}")
    } else {
        format!("{re:.6}{im:+.6}i")
    }
}

/// Complex numbers for a table, comma-separated.
pub fn format_complex_list(values: &[Complex<f64>]) -> String {
    values
        .iter()
        .map(format_complex)
        .collect::<Vec<_>>()
        .join(", ")
}

/// A one-line description of the plant for table headers.
pub fn describe(plant: &Plant) -> String {
    match plant.rho() {
        None => format!(
            "straight line, V0 = {} mm/s, δ = {} mm",
            plant.v0(),
            plant.delta()
        ),
        Some(rho) => format!(
            "curve, V0 = {} mm/s, δ = {} mm, ρ = {rho} mm",
            plant.v0(),
            plant.delta()
        ),
    }
}
