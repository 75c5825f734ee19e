//! `reorient simulate`: a closed-loop run of the thesis's simulations, printed and drawn.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;
use clap::Args;
use serde::Serialize;

use reorient::control::{AntiWindup, Gains, PushLaw, simulate_closed_loop};
use reorient::plant::{Dynamics, Outline, Plant, PlantState, Sample, StepConfig, Trajectory};

use super::output::{emit, emit_json};
use super::parse::{self, Polygon};
use super::plant_args::{ModelKind, PlantArgs, PlantSummary, curve_only, describe};
use super::plot;

/// Simulate the closed loop on the straight-line or curvilinear model, and plot it.
///
/// The push law samples (φ, d, h) every control step, its saturated input is held while RK4
/// integrates the plant, and the object's pose is recorded at every step.
///
/// The law is θ = −k_φ (φ − φ_ref) − k_d d − k_i h + θ_ss with h = ∫d dt, saturated at
/// ±--sat-deg; on the line φ_ref = θ_ss = 0 (eqs. 4.6, 4.11), on the curve θ_ss = δ/ρ and
/// φ_ref = −δ/ρ (eqs. 6.5–6.7). The line is the x axis travelled towards +x, the contact
/// starting at (0, d0); the curve is the circle of radius ρ about --centre travelled
/// clockwise, the contact starting at polar angle --psi0-deg and radius ρ + d0.
///
/// Output: a table of t, φ, d, θ and the contact point (thinned to about 60 rows), or all
/// samples with --csv or --json; --plot draws the trajectory with the object's outlines
/// and the φ, d, θ histories into an SVG file.
///
/// Examples (the thesis's straight-line simulation 1 and curvilinear simulation 1):
///   reorient simulate line --gains -10,-0.07,-0.0007 --plot line1.svg
///   reorient simulate curve --gains -10,-0.1,-0.001 --v0 20 --rho 100 --d0 40 --plot curve1.svg
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct SimulateArgs {
    /// Which path: `line` (chapter 4) or `curve` (chapter 6).
    #[arg(value_enum)]
    pub model: ModelKind,
    /// Feedback gains `KPHI,KD[,KI]` (rad/rad, rad/mm, rad/(mm·s)); without KI there is no
    /// integral term.
    #[arg(long, value_parser = parse::gains, allow_hyphen_values = true)]
    pub gains: Gains,
    #[command(flatten)]
    pub plant: PlantArgs,
    /// Centre `X,Y` (mm) of the desired arc (curve only; refused with the line). Default
    /// 0,0.
    #[arg(long, value_parser = parse::point, allow_hyphen_values = true)]
    pub centre: Option<[f64; 2]>,
    /// Polar angle (degrees) of the starting contact point about the arc's centre (curve
    /// only; refused with the line); 90 starts at the top of the circle, moving towards
    /// +x. Default 90.
    #[arg(long, value_parser = parse::finite_number, allow_hyphen_values = true)]
    pub psi0_deg: Option<f64>,
    /// Initial φ in degrees: angle of the pure translation line from the desired path.
    #[arg(long, default_value_t = 20.0, value_parser = parse::finite_number, allow_hyphen_values = true)]
    pub phi0_deg: f64,
    /// Initial d in mm: offset of the contact point from the desired path (left of the
    /// motion, i.e. outside the arc, is positive).
    #[arg(long, default_value_t = 20.0, value_parser = parse::finite_number, allow_hyphen_values = true)]
    pub d0: f64,
    /// Duration in seconds.
    #[arg(long, default_value_t = 30.0, value_parser = parse::finite_number, allow_hyphen_values = true)]
    pub t: f64,
    /// Control step in seconds: the law samples the state and holds its input this long.
    /// The thesis's listings use 0.23 s (line) and 0.26 s (curve); its text says 0.5 s.
    #[arg(long, default_value_t = 0.25, value_parser = parse::finite_number, allow_hyphen_values = true)]
    pub dt: f64,
    /// RK4 steps per control step (the integration step is dt / substeps).
    #[arg(long, default_value_t = 4, allow_hyphen_values = true)]
    pub substeps: usize,
    /// Integrate the linearized equations (eqs. 2.23, 2.28) instead of the nonlinear ones.
    #[arg(long)]
    pub linear: bool,
    /// Input saturation in degrees: |θ| ≤ this (0 < S ≤ 90).
    #[arg(long, default_value_t = 30.0, value_parser = parse::finite_number, allow_hyphen_values = true)]
    pub sat_deg: f64,
    /// Integrator dead band in mm: d is integrated only while |d| exceeds it (the thesis's
    /// listings use 0.2); 0 integrates always.
    #[arg(long, default_value_t = 0.2, value_parser = parse::finite_number, allow_hyphen_values = true)]
    pub dead_band: f64,
    /// Anti-windup by conditional integration: freeze h while saturated whenever
    /// integrating would push further into saturation. Off by default, as in the thesis.
    #[arg(long)]
    pub anti_windup: bool,
    /// Side in mm of the square pushed at a corner that is drawn (Figs. 4.3, 6.4).
    #[arg(long, default_value_t = 50.0, value_parser = parse::finite_number, allow_hyphen_values = true)]
    pub side: f64,
    /// Any other outline to draw, `X1,Y1;X2,Y2;...` in mm in the object's frame: origin at
    /// the contact point, x along the pure translation line. Replaces --side.
    #[arg(long, value_parser = parse::polygon, allow_hyphen_values = true)]
    pub outline: Option<Polygon>,
    /// Number of outlines drawn along the trajectory (0 picks about 16).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true)]
    pub outlines: usize,
    /// Print every sample as one JSON document.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Print every sample as CSV.
    #[arg(long)]
    pub csv: bool,
    /// Draw the trajectory and the φ, d, θ histories into this SVG file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// One sample as printed: degrees in `*_deg` fields, mm and seconds elsewhere.
#[derive(Debug, Serialize)]
struct Row {
    t: f64,
    phi_deg: f64,
    d: f64,
    h: f64,
    theta_deg: f64,
    integrating: bool,
    x: f64,
    y: f64,
    heading_deg: f64,
}

impl From<&Sample> for Row {
    fn from(s: &Sample) -> Self {
        Self {
            t: s.t,
            phi_deg: s.state.phi.to_degrees(),
            d: s.state.d,
            h: s.state.h,
            theta_deg: s.input.theta.to_degrees(),
            integrating: s.input.integrate,
            x: s.pose.contact[0],
            y: s.pose.contact[1],
            heading_deg: s.pose.heading.to_degrees(),
        }
    }
}

#[derive(Serialize)]
struct Report<'a> {
    #[serde(flatten)]
    plant: PlantSummary,
    dynamics: &'static str,
    centre: Option<[f64; 2]>,
    gains: Vec<f64>,
    sat_deg: f64,
    dead_band: f64,
    anti_windup: bool,
    dt: f64,
    substeps: usize,
    phi_ref_deg: f64,
    theta_ss_deg: f64,
    outline: &'a [[f64; 2]],
    samples: Vec<Row>,
}

pub fn run(args: SimulateArgs) -> anyhow::Result<()> {
    if args.model == ModelKind::Line {
        curve_only(args.centre.is_some(), "--centre")?;
        curve_only(args.psi0_deg.is_some(), "--psi0-deg")?;
    }
    let plant = args.plant.plant(args.model, centre(&args))?;
    let law = PushLaw::for_plant(&plant, args.gains)
        .with_saturation(args.sat_deg.to_radians())
        .context("--sat-deg")?
        .with_dead_band(args.dead_band)
        .context("--dead-band")?
        .with_anti_windup(if args.anti_windup {
            AntiWindup::Conditional
        } else {
            AntiWindup::Off
        });
    let outline = match &args.outline {
        Some(polygon) => Outline::new(polygon.0.clone()).context("--outline")?,
        None => Outline::square_pushed_at_corner(args.side).context("--side")?,
    };
    let dynamics = if args.linear {
        Dynamics::Linear
    } else {
        Dynamics::Nonlinear
    };
    let start = initial_state(&args, &plant);
    let steps = StepConfig::new(args.t, args.dt, args.substeps).context("--t, --dt, --substeps")?;
    let trajectory = simulate_closed_loop(&plant, dynamics, &law, start, &steps)?;
    let gains = args
        .gains
        .row()
        .iter()
        .map(|g| g.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let linear = if args.linear { ", linearized" } else { "" };
    let title = format!("{}{linear}, gains {gains}", describe(&plant));
    if let Some(path) = &args.plot {
        plot::write_svg(path, &trajectory, &outline, args.outlines, &title)?;
    }
    if args.json {
        return print_json(&args, &plant, &law, &outline, &trajectory);
    }
    let mut out = if args.csv {
        csv(&trajectory)?
    } else {
        table(&title, &trajectory, &law)?
    };
    if let (Some(path), false) = (&args.plot, args.csv) {
        writeln!(out, "plot written to {}", path.display())?;
    }
    emit(&out)
}

/// The arc's centre: `--centre` or the origin.
fn centre(args: &SimulateArgs) -> [f64; 2] {
    args.centre.unwrap_or([0.0, 0.0])
}

fn initial_state(args: &SimulateArgs, plant: &Plant) -> PlantState {
    let s = if plant.rho().is_some() {
        args.psi0_deg.unwrap_or(90.0).to_radians()
    } else {
        0.0
    };
    PlantState {
        phi: args.phi0_deg.to_radians(),
        d: args.d0,
        h: 0.0,
        s,
    }
}

fn print_json(
    args: &SimulateArgs,
    plant: &Plant,
    law: &PushLaw,
    outline: &Outline,
    run: &Trajectory,
) -> anyhow::Result<()> {
    let (phi_ref, theta_ss) = law.feed_forward();
    let report = Report {
        plant: PlantSummary::new(args.model, plant),
        dynamics: if args.linear { "linear" } else { "nonlinear" },
        centre: plant.rho().map(|_| centre(args)),
        gains: args.gains.row().iter().copied().collect(),
        sat_deg: args.sat_deg,
        dead_band: args.dead_band,
        anti_windup: args.anti_windup,
        dt: args.dt,
        substeps: args.substeps,
        phi_ref_deg: phi_ref.to_degrees(),
        theta_ss_deg: theta_ss.to_degrees(),
        outline: outline.vertices(),
        samples: run.samples.iter().map(Row::from).collect(),
    };
    emit_json(&report, false)
}

fn csv(run: &Trajectory) -> anyhow::Result<String> {
    let mut out = String::from("t,phi_deg,d,h,theta_deg,integrating,x,y,heading_deg\n");
    for r in run.samples.iter().map(Row::from) {
        let integrating = u8::from(r.integrating);
        writeln!(
            out,
            "{},{},{},{},{},{integrating},{},{},{}",
            r.t, r.phi_deg, r.d, r.h, r.theta_deg, r.x, r.y, r.heading_deg
        )?;
    }
    Ok(out)
}

const TABLE_ROWS: usize = 60;

fn table(title: &str, run: &Trajectory, law: &PushLaw) -> anyhow::Result<String> {
    let (phi_ref, theta_ss) = law.feed_forward();
    let (phi_ref, theta_ss, limit) = (
        phi_ref.to_degrees(),
        theta_ss.to_degrees(),
        law.limit().to_degrees(),
    );
    let mut out = format!("{title}\n");
    writeln!(
        out,
        "steady state (eqs. 6.5, 6.6): φ_ref = {phi_ref:.3}°, θ_ss = {theta_ss:.3}°; saturation ±{limit:.1}°"
    )?;
    writeln!(
        out,
        "{:>9} {:>9} {:>10} {:>9} {:>10} {:>10}",
        "t (s)", "φ (°)", "d (mm)", "θ (°)", "x (mm)", "y (mm)"
    )?;
    let n = run.samples.len();
    let stride = n.div_ceil(TABLE_ROWS).max(1);
    for (i, sample) in run.samples.iter().enumerate() {
        if i % stride != 0 && i + 1 != n {
            continue;
        }
        let r = Row::from(sample);
        writeln!(
            out,
            "{:>9.3} {:>9.3} {:>10.3} {:>9.3} {:>10.3} {:>10.3}",
            r.t, r.phi_deg, r.d, r.theta_deg, r.x, r.y
        )?;
    }
    if stride > 1 {
        writeln!(
            out,
            "(one sample in {stride} of {n} shown; --csv or --json prints all)"
        )?;
    }
    Ok(out)
}
