//! `reorient locus`: the locus of rotation centres of a pushed object.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use reorient::geometry::Vec2;
use reorient::mechanics::fixed_contact::FixedContactTolerance;
use reorient::mechanics::locus::{
    Locus, LocusSpec, ThesisFrame, fixed_contact_locus, sliding_contact_locus,
};
use reorient::mechanics::{ConeEdge, ContactMode, ContactRegion};
use serde_json::json;

use super::locus_plot;
use super::output::{out, outln};
use super::parse::{finite_list, point};
use super::shape::{SHAPE_HELP, parse_shape};

/// How the pushing angles on the command line are measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AngleReference {
    /// From the pure translation line (contact → centre of pressure), as in thesis ch. 2.
    Ptl,
    /// From the shape's own x axis, as in the tables of thesis appendix 1.
    Shape,
}

/// Sweep the pushing angle and report each instantaneous centre of rotation (COR).
///
/// Solves the quasi-static equation (thesis eq. 2.10: zero frictional moment about the
/// contact) for a fixed contact, or with `--sliding` the sliding-contact equations
/// (eqs. 2.14–2.18). Each centre is given in the thesis frame: origin at the contact, x
/// along the pure translation line toward the centre of pressure. The straight-line fit
/// over `--band` gives δ, the distance from the contact to the locus's line (the plant
/// models' δ). Results do not depend on the support's friction coefficient or on a
/// uniform scaling of pressure.
///
/// Example (Fig. 2.3, the square pushed at a corner):
///   reorient locus --shape rect:50,50 --contact 0,0 --angles 5:135:0.5
///
/// Example (appendix 1, rectangle #2, angles from the shape's x axis):
///   reorient locus --shape rect:2,1 --contact 0,0 --angles 40:180:0.5 --angle-from shape
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct LocusArgs {
    #[arg(long, value_name = "SPEC", long_help = SHAPE_HELP)]
    pub shape: String,
    /// The pushing contact point X,Y (mm, shape coordinates): on the region's edge or
    /// outside it, never strictly inside.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    pub contact: String,
    /// Pushing angles START:END:STEP in degrees (END included; a negative STEP sweeps
    /// down).
    #[arg(
        long,
        value_name = "START:END:STEP",
        default_value = "5:135:0.5",
        allow_hyphen_values = true
    )]
    pub angles: String,
    /// What the angles are measured from.
    #[arg(long, value_enum, default_value = "ptl")]
    pub angle_from: AngleReference,
    /// Band A:B of pushing angles (degrees from the pure translation line) over which to
    /// fit the locus's straight line.
    #[arg(
        long,
        value_name = "A:B",
        default_value = "0:45",
        allow_hyphen_values = true
    )]
    pub band: String,
    /// Solve the sliding-contact problem instead (needs --mu).
    #[arg(long, requires = "mu")]
    pub sliding: bool,
    /// Friction coefficient at the pushing contact (with --sliding only: the fixed contact
    /// has no slip to resist, so it is refused without).
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub mu: Option<f64>,
    /// Direction of the contact normal into the object, degrees from the pure translation
    /// line (with --sliding only; refused without). Default 0.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub normal_deg: Option<f64>,
    /// Relative tolerance on the distance from the contact to each centre.
    #[arg(
        long,
        value_name = "TOL",
        default_value_t = 1e-12,
        allow_hyphen_values = true
    )]
    pub tolerance: f64,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write the polar locus, its deviation from the fitted line and radius against angle
    /// as an SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

/// Parse `A:B:C` (or `A:B` when `parts == 2`) into degrees.
pub fn colon_numbers(text: &str, parts: usize, what: &str) -> Result<Vec<f64>> {
    let values = finite_list(&text.replace(':', ","))
        .map_err(|e| anyhow::anyhow!("{what} `{text}`: {e}"))?;
    if values.len() != parts {
        bail!("{what} `{text}` must have {parts} numbers separated by ':'");
    }
    Ok(values)
}

pub fn run(args: &LocusArgs) -> Result<()> {
    // The sliding contact's flags would silently do nothing on the fixed contact.
    if !args.sliding {
        for (given, flag) in [
            (args.mu.is_some(), "--mu"),
            (args.normal_deg.is_some(), "--normal-deg"),
        ] {
            if given {
                bail!("{flag} applies only with --sliding (the fixed contact does not slip)");
            }
        }
    }
    let normal_deg = args.normal_deg.unwrap_or(0.0);
    let region = parse_shape(&args.shape).context("--shape")?;
    let contact = point(&args.contact).map_err(|e| anyhow::anyhow!("--contact: {e}"))?;
    let contact = Vec2::new(contact[0], contact[1]);
    let frame = ThesisFrame::new(&region, contact).context("--contact")?;
    let angles = colon_numbers(&args.angles, 3, "--angles")?;
    let band = colon_numbers(&args.band, 2, "--band")?;
    let offset = match args.angle_from {
        AngleReference::Ptl => 0.0,
        AngleReference::Shape => frame.axis_angle.to_degrees(),
    };
    let spec = LocusSpec::sweep(
        (angles[0] - offset).to_radians(),
        (angles[1] - offset).to_radians(),
        angles[2].to_radians(),
        (band[0].to_radians(), band[1].to_radians()),
    )
    .context("--angles")?;
    if !(args.tolerance.is_finite() && args.tolerance > 0.0 && args.tolerance < 0.1) {
        bail!(
            "--tolerance must be a small positive number, got {}",
            args.tolerance
        );
    }
    let tolerance = FixedContactTolerance {
        relative: args.tolerance,
        ..FixedContactTolerance::default()
    };
    let locus = if args.sliding {
        let mu = args.mu.unwrap_or(0.0);
        if !(mu.is_finite() && mu >= 0.0) {
            bail!("--mu must be a finite friction coefficient ≥ 0, got {mu}");
        }
        if !normal_deg.is_finite() {
            bail!("--normal-deg must be finite");
        }
        sliding_contact_locus(
            &region,
            contact,
            normal_deg.to_radians(),
            mu,
            &spec,
            tolerance,
        )?
    } else {
        fixed_contact_locus(&region, contact, &spec, tolerance)?
    };
    if let Some(path) = &args.plot {
        locus_plot::write_svg(path, &region, &locus, &args.shape)
            .with_context(|| format!("cannot write plot {}", path.display()))?;
    }
    if args.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&locus_json(&locus, args, offset))?
        );
    } else {
        print_table(&locus, &region, args, offset);
    }
    Ok(())
}

fn mode_json(mode: ContactMode) -> (&'static str, Option<&'static str>) {
    match mode {
        ContactMode::Sticking => ("sticking", None),
        ContactMode::Sliding(ConeEdge::Left) => ("sliding", Some("left")),
        ContactMode::Sliding(ConeEdge::Right) => ("sliding", Some("right")),
    }
}

fn locus_json(locus: &Locus, args: &LocusArgs, offset: f64) -> serde_json::Value {
    let points: Vec<_> = locus
        .points
        .iter()
        .map(|p| {
            let mut entry = json!({
                "angle_deg": p.angle.to_degrees(),
                "input_angle_deg": p.angle.to_degrees() + offset,
                "r": p.centre.map(|c| c.norm()),
                "x": p.centre.map(|c| c.x),
                "y": p.centre.map(|c| c.y),
                "translation": p.centre.is_none(),
                "deviation": match (p.centre, &locus.fit) {
                    (Some(c), Some(fit)) => Some(fit.deviation(c)),
                    _ => None,
                },
            });
            if let Some((force, mode)) = p.sliding {
                let (mode, edge) = mode_json(mode);
                entry["contact_force"] = json!(force);
                entry["mode"] = json!(mode);
                entry["cone_edge"] = json!(edge);
            }
            entry
        })
        .collect();
    json!({
        "shape": args.shape,
        "contact": [locus.frame.contact.x, locus.frame.contact.y],
        "pure_translation_line_deg": locus.frame.axis_angle.to_degrees(),
        "b": locus.frame.b,
        "sigma2": locus.sigma2,
        "asymptote": locus.asymptote(),
        "delta": locus.fit.map(|f| f.delta),
        "fit": locus.fit.map(|f| json!({
            "band_deg": [locus_band(args).0, locus_band(args).1],
            "points": f.count,
            "delta": f.delta,
            "tilt_deg": f.tilt.to_degrees(),
            "max_deviation": f.max_deviation,
            "rms_deviation": f.rms_deviation,
        })),
        "sliding": args.sliding.then(|| json!({"mu": args.mu, "normal_deg": args.normal_deg.unwrap_or(0.0)})),
        "points": points,
    })
}

fn locus_band(args: &LocusArgs) -> (f64, f64) {
    colon_numbers(&args.band, 2, "--band")
        .map(|b| (b[0].min(b[1]), b[0].max(b[1])))
        .unwrap_or((0.0, 0.0))
}

fn print_table(locus: &Locus, region: &ContactRegion, args: &LocusArgs, offset: f64) {
    outln!(
        "shape {}   contact ({}, {})",
        args.shape,
        locus.frame.contact.x,
        locus.frame.contact.y
    );
    outln!(
        "load {:.6}   b = {:.6}   σ² = {:.6}   asymptote b + σ²/b = {:.6}",
        region.load(),
        locus.frame.b,
        locus.sigma2,
        locus.asymptote()
    );
    let (lo, hi) = locus_band(args);
    match &locus.fit {
        Some(fit) => outln!(
            "line fit over {lo}°..{hi}°: δ = {:.6} ({} points), tilt {:.4}°, max deviation {:.3e}",
            fit.delta,
            fit.count,
            fit.tilt.to_degrees(),
            fit.max_deviation
        ),
        None => outln!("line fit over {lo}°..{hi}°: fewer than two finite centres in the band"),
    }
    let sliding = args.sliding;
    out!(
        "{:>10} {:>10} {:>14} {:>14} {:>14} {:>12}",
        "angle°",
        "input°",
        "r",
        "x",
        "y",
        "deviation"
    );
    if sliding {
        out!(" {:>12} {:>9}", "force", "mode");
    }
    outln!();
    for p in &locus.points {
        let angle = p.angle.to_degrees();
        match p.centre {
            Some(c) => out!(
                "{angle:>10.3} {:>10.3} {:>14.8} {:>14.8} {:>14.8} {:>12.3e}",
                angle + offset,
                c.norm(),
                c.x,
                c.y,
                locus.fit.map_or(f64::NAN, |f| f.deviation(c))
            ),
            None => out!(
                "{angle:>10.3} {:>10.3} {:>14} {:>14} {:>14} {:>12}",
                angle + offset,
                "translation",
                "∞",
                "∞",
                "-"
            ),
        }
        if let Some((force, mode)) = p.sliding {
            let (mode, edge) = mode_json(mode);
            out!(
                " {force:>12.6} {:>9}",
                edge.map_or(mode.to_string(), |e| format!("{mode}:{e}"))
            );
        }
        outln!();
    }
}
