//! `reorient reach`: the targets the multi-push planner reaches from a start pose.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use reorient::geometry::pad::pad_side;
use reorient::geometry::{Pose, wrap_angle};
use reorient::plan::multi_push::{MultiPushConfig, MultiPushRequest};
use reorient::plan::reach::{ReachMap, ReachRegion, reach};
use reorient::world::peg::InGraspPeg;
use serde_json::json;

use super::output::{emit, emit_json};
use super::parse::{finite_list, pose};
use super::reach_plot;

/// The set of targets reachable from a start pose by pushes at either end of the peg.
///
/// For each target angle, the grid of peg centres that the multi-push planner reaches
/// (pushes at either end: arcs about centres on the pushed end's locus line inside the
/// band, and axial pushes; the pushed end never inside the jaw, the pad grown by the
/// grasp margin; the peg's centre on the pad), with the fewest pushes each needs. By
/// default "reachable" is robust: checked against the limits tightened by the estimator's
/// error bound (0.5 mm and 1°; the band 2° narrower at each side), so a reachable target
/// stays reachable from any pose within that bound of the start. Angles are the target's
/// axis angle in the pad frame (degrees); the grid is the square of --half-width about the
/// start's centre, --step apart.
///
/// Example:
///   reorient reach --from 27.94,27.94,0 --angle 10
///   reorient reach --from 27.94,27.94,0 --angles -20:20:1 --json --plot reach.svg
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct ReachArgs {
    /// Start pose X,Y,DEG (peg centre in mm, axis angle in degrees).
    #[arg(long, value_name = "X,Y,DEG", allow_hyphen_values = true)]
    pub from: String,
    /// One target angle (degrees).
    #[arg(
        long,
        value_name = "DEG",
        allow_hyphen_values = true,
        conflicts_with = "angles"
    )]
    pub angle: Option<f64>,
    /// Target angles A:B:STEP (degrees, A and B included).
    #[arg(long, value_name = "A:B:STEP", allow_hyphen_values = true)]
    pub angles: Option<String>,
    /// Half-side of the square of target centres about the start's centre (mm).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 10.0,
        allow_hyphen_values = true
    )]
    pub half_width: f64,
    /// Grid spacing (mm).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 0.5,
        allow_hyphen_values = true
    )]
    pub step: f64,
    /// Usable |pushing angle| band A:B in degrees.
    #[arg(
        long,
        value_name = "A:B",
        default_value = "2:80",
        allow_hyphen_values = true
    )]
    pub band: String,
    /// How far outside the pad the pushed end must stay (mm).
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 3.0,
        allow_hyphen_values = true
    )]
    pub grasp_margin: f64,
    /// Reachable under the nominal limits, without the robust margin.
    #[arg(long)]
    pub nominal: bool,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Draw each angle's reachable centres, shaded by the number of pushes, as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

/// Refuse a pose whose peg centre is off the pad (naming the value).
pub fn check_on_pad(p: &Pose, what: &str) -> Result<()> {
    let side = pad_side();
    for (name, v) in [("x", p.position.x), ("y", p.position.y)] {
        if !(0.0..=side).contains(&v) {
            bail!("{what}: the peg's centre {name} = {v} mm is off the pad (0 to {side:.2} mm)");
        }
    }
    Ok(())
}

/// Parse a band `A:B` in degrees.
pub fn band(text: &str) -> Result<(f64, f64)> {
    match finite_list(&text.replace(':', ","))
        .map_err(|e| anyhow!("--band: {e}"))?
        .as_slice()
    {
        [a, b] if *a >= 0.0 && a < b && *b <= 90.0 => Ok((a.to_radians(), b.to_radians())),
        _ => bail!("--band must be A:B degrees with 0 ≤ A < B ≤ 90, got {text}"),
    }
}

fn angles(args: &ReachArgs, start: &Pose) -> Result<Vec<f64>> {
    if let Some(a) = args.angle {
        if !a.is_finite() {
            bail!("--angle {a} is not a finite number");
        }
        return Ok(vec![a.to_radians()]);
    }
    let Some(text) = &args.angles else {
        return Ok(vec![start.angle]);
    };
    match finite_list(&text.replace(':', ","))
        .map_err(|e| anyhow!("--angles: {e}"))?
        .as_slice()
    {
        [a, b, step] if *step > 0.0 && a <= b => {
            let n = ((b - a) / step + 1e-9).floor() as usize + 1;
            if n > 721 {
                bail!("--angles {text} gives {n} angles; at most 721");
            }
            Ok((0..n).map(|k| (a + k as f64 * step).to_radians()).collect())
        }
        _ => bail!("--angles must be A:B:STEP degrees with A ≤ B and STEP > 0, got {text}"),
    }
}

pub fn run(args: &ReachArgs) -> Result<()> {
    let start = pose(&args.from, "--from")?;
    check_on_pad(&start, "--from")?;
    let angles = angles(args, &start)?;
    let band = band(&args.band)?;
    for (name, v) in [("--half-width", args.half_width), ("--step", args.step)] {
        if !(v.is_finite() && v > 0.0) {
            bail!("{name} must be a positive number of mm, got {v}");
        }
    }
    if args.half_width / args.step > 1000.0 {
        bail!("--half-width / --step must be at most 1000 (a 2001 × 2001 grid)");
    }
    let config = MultiPushConfig {
        margin: if args.nominal {
            None
        } else {
            MultiPushConfig::default().margin
        },
        ..MultiPushConfig::default()
    };
    let peg = InGraspPeg::default();
    if !(args.grasp_margin.is_finite() && args.grasp_margin >= 0.0) {
        bail!(
            "--grasp-margin must be a finite number ≥ 0 mm, got {}",
            args.grasp_margin
        );
    }
    let request = MultiPushRequest::for_peg(&peg, &start, band, args.grasp_margin, config)
        .map_err(|e| anyhow!("--from: {e}"))?;
    let region = ReachRegion::around(start.position, args.half_width, args.step);
    let map = reach(&start, &angles, &region, &request)?;
    if let Some(path) = &args.plot {
        reach_plot::write_svg(path, &map)
            .with_context(|| format!("cannot write plot {}", path.display()))?;
    }
    if args.json {
        emit_json(&map_json(&map, !args.nominal), true)
    } else {
        emit(&map_table(&map, !args.nominal))
    }
}

fn counts(pushes: &[Option<u8>]) -> [usize; 3] {
    let mut c = [0; 3];
    for n in pushes.iter().flatten() {
        c[(*n as usize).clamp(1, 3) - 1] += 1;
    }
    c
}

/// The map as JSON: each angle's grid rows (y ascending), `null` where unreachable.
pub fn map_json(map: &ReachMap, robust: bool) -> serde_json::Value {
    let r = &map.region;
    let cols = r.columns();
    let angles: Vec<_> = map
        .angles
        .iter()
        .map(|a| {
            let rows: Vec<Vec<Option<u8>>> =
                a.pushes.chunks(cols).map(|row| row.to_vec()).collect();
            let c = counts(&a.pushes);
            json!({
                "angle_deg": wrap_angle(a.angle).to_degrees(),
                "reachable": a.reachable(),
                "points": a.pushes.len(),
                "fraction": a.fraction(),
                "by_pushes": {"1": c[0], "2": c[1], "3": c[2]},
                "pushes": rows,
            })
        })
        .collect();
    json!({
        "start": {"x": map.start.position.x, "y": map.start.position.y,
                  "angle_deg": wrap_angle(map.start.angle).to_degrees()},
        "robust": robust,
        "region": {"x_min": r.min.x, "y_min": r.min.y, "x_max": r.max.x, "y_max": r.max.y,
                   "step": r.step, "columns": cols, "rows": r.rows()},
        "angles": angles,
    })
}

fn map_table(map: &ReachMap, robust: bool) -> String {
    let r = &map.region;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "reachable targets from ({:.3}, {:.3}, {:.3}°), {} limits; centres x {:.2}..{:.2}, y {:.2}..{:.2} mm every {} mm",
        map.start.position.x,
        map.start.position.y,
        wrap_angle(map.start.angle).to_degrees(),
        if robust {
            "robust (0.5 mm, 1° margin)"
        } else {
            "nominal"
        },
        r.min.x,
        r.max.x,
        r.min.y,
        r.max.y,
        r.step
    );
    let _ = writeln!(
        out,
        "{:>9}  {:>9}  {:>7}  {:>7}  {:>7}  {:>7}",
        "angle°", "reachable", "share", "1 push", "2", "3"
    );
    for a in &map.angles {
        let c = counts(&a.pushes);
        let _ = writeln!(
            out,
            "{:>9.2}  {:>9}  {:>6.1}%  {:>7}  {:>7}  {:>7}",
            wrap_angle(a.angle).to_degrees(),
            a.reachable(),
            100.0 * a.fraction(),
            c[0],
            c[1],
            c[2]
        );
    }
    if let [a] = map.angles.as_slice() {
        // The grid itself, y downward from the top: the number of pushes, '.' unreachable.
        let cols = r.columns();
        let _ = writeln!(
            out,
            "\npushes needed (rows: y from {:.2} down to {:.2}):",
            r.max.y, r.min.y
        );
        for row in a.pushes.chunks(cols).rev() {
            let line: String = row
                .iter()
                .map(|p| match p {
                    Some(n) => char::from(b'0' + n),
                    None => '.',
                })
                .collect();
            let _ = writeln!(out, "{line}");
        }
    }
    out
}
