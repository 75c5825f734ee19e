//! `reorient plan`: a reorientation plan for the in-grasp peg.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, ValueEnum};
use reorient::geometry::Vec2;
use reorient::geometry::pad::pad_side;
use reorient::geometry::{Pose, wrap_angle};
use reorient::mechanics::PushGeometry;
use reorient::plan::{
    Plan, PlanLimits, PlanRequest, RadiusRule, Segment, Strategy, Workspace, plan, plan_via,
};
use reorient::world::WorldError;
use reorient::world::peg::InGraspPeg;
use serde_json::json;

use super::output::{emit, emit_json};
use super::parse::{finite_list, pose};
use super::plan_multi_push;
use super::plan_plot;
use super::reach::check_on_pad;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StrategyArg {
    /// Tangent arcs (§5.2.2): two arcs that touch, closed by --radius-ratio or
    /// --min-distance; every solution branch.
    Tangent,
    /// Arc bisection (§5.2.1): place the locus centre, then turn about it.
    Bisect,
    /// The peg 3-step (§5.4): rotate about the centre of pressure, push axially, rotate.
    Peg3,
    /// A single rotation, if one can do it (§5.1).
    OneStep,
    /// Up to three pushes at either end of the peg, the cheapest by push length plus
    /// transit time, robust to 0.5 mm and 1° of sensing error; an unreachable target exits
    /// 1 with the nearest reachable one.
    MultiPush,
}

/// Exit status of `reorient plan` for a valid target that no plan reaches.
pub const EXIT_UNREACHABLE: u8 = 1;

/// Plan the pushes that take the in-grasp peg from one pose to another on the pad.
///
/// Poses are the peg's centre and axis angle in the pad frame (mm and degrees; origin at
/// the outer corner of taxel (0, 0), x along columns). The pusher is at the middle of the
/// peg's end on the −axis side, which must protrude beyond the pad. The push geometry —
/// the pure translation line to the centre of pressure of the peg's footprint on the pad,
/// and δ, the distance to the straight-line fit of the rotation-centre locus — is
/// computed by the mechanics at the start pose (or δ given by --delta). Each step is
/// checked: pushable (never a pull), centre on the locus, |pushing angle| inside --band,
/// the peg's centre on the pad. Plans are listed feasible first, then by how far the
/// locus centre travels.
///
/// Example:
///   reorient plan --from 28,28,0 --to 31,26,25 --strategy tangent
///   reorient plan --from 28,28,0 --to 30,30,-20 --strategy peg3 --json
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct PlanArgs {
    /// Start pose X,Y,DEG (peg centre in mm, axis angle in degrees).
    #[arg(long, value_name = "X,Y,DEG", allow_hyphen_values = true)]
    pub from: String,
    /// Target pose X,Y,DEG.
    #[arg(long, value_name = "X,Y,DEG", allow_hyphen_values = true)]
    pub to: String,
    /// Waypoints X,Y,DEG to pass through in order (multi-step, §5.3); repeat the flag.
    #[arg(long, value_name = "X,Y,DEG", allow_hyphen_values = true)]
    pub via: Vec<String>,
    /// The strategy.
    #[arg(long, value_enum, default_value = "tangent")]
    pub strategy: StrategyArg,
    /// Peg width and length W,L in mm.
    #[arg(
        long,
        value_name = "W,L",
        default_value = "6.35,76.2",
        allow_hyphen_values = true
    )]
    pub peg: String,
    /// δ in mm instead of the computed locus fit.
    #[arg(long, value_name = "MM", allow_hyphen_values = true)]
    pub delta: Option<f64>,
    /// Usable |pushing angle| band A:B in degrees for arcs (§5.2.2: away from pure
    /// translation and from the ±30° saturation).
    #[arg(
        long,
        value_name = "A:B",
        default_value = "2:30",
        allow_hyphen_values = true
    )]
    pub band: String,
    /// Tangent arcs' radius rule r₁ = K·r₂ (eq. 5.8); --strategy tangent only. Default 1.
    #[arg(
        long,
        value_name = "K",
        conflicts_with = "min_distance",
        allow_hyphen_values = true
    )]
    pub radius_ratio: Option<f64>,
    /// Tangent arcs by the minimum distance travelled by the locus centre instead;
    /// --strategy tangent only.
    #[arg(long)]
    pub min_distance: bool,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Draw the pad, the peg at each step, the arcs and their centres as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
}

/// Plans; `Ok(false)` when the multi-push planner finds the valid target unreachable.
/// The largest δ accepted (mm): a metre, far beyond any peg on a 56 mm pad; past ~1e150
/// the tangent-arc geometry overflows.
const MAX_DELTA_MM: f64 = 1000.0;

pub fn run(args: &PlanArgs) -> Result<bool> {
    let start = pose(&args.from, "--from")?;
    let target = pose(&args.to, "--to")?;
    let via = args
        .via
        .iter()
        .map(|v| pose(v, "--via"))
        .collect::<Result<Vec<_>>>()?;
    let (width, length) = match finite_list(&args.peg)
        .map_err(|e| anyhow!("--peg: {e}"))?
        .as_slice()
    {
        [w, l] if *w > 0.0 && *l > 0.0 => (*w, *l),
        _ => bail!("--peg must be two positive numbers W,L"),
    };
    let band = match finite_list(&args.band.replace(':', ","))
        .map_err(|e| anyhow!("--band: {e}"))?
        .as_slice()
    {
        [a, b] => (a.to_radians(), b.to_radians()),
        _ => bail!("--band must be A:B in degrees"),
    };
    if !(band.0 >= 0.0 && band.0 < band.1 && band.1 <= std::f64::consts::FRAC_PI_2) {
        bail!(
            "--band must be A:B degrees with 0 ≤ A < B ≤ 90, got {}",
            args.band
        );
    }
    if let Some(d) = args.delta
        && !(d.is_finite() && d > 0.0 && d <= MAX_DELTA_MM)
    {
        bail!("--delta must be in (0, {MAX_DELTA_MM}] mm, got {d}");
    }
    let radius_ratio = args.radius_ratio.unwrap_or(1.0);
    if !(radius_ratio.is_finite() && radius_ratio > 0.0) {
        bail!("--radius-ratio: the radius ratio must be a finite number > 0, got {radius_ratio}");
    }
    // Only the tangent arcs have a radius rule: on another strategy the flags would do
    // nothing.
    if args.strategy != StrategyArg::Tangent {
        for (flag, given) in [
            ("--radius-ratio", args.radius_ratio.is_some()),
            ("--min-distance", args.min_distance),
        ] {
            if given {
                bail!("{flag} applies to --strategy tangent only (the tangent arcs' radius rule)");
            }
        }
    }
    let peg = InGraspPeg {
        width_mm: width,
        length_mm: length,
        ..InGraspPeg::default()
    };
    if args.strategy == StrategyArg::MultiPush {
        if !via.is_empty() {
            bail!("--via does not apply to the multi-push strategy (it plans its own pushes)");
        }
        check_on_pad(&start, "--from")?;
        check_on_pad(&target, "--to")?;
        return plan_multi_push::run(args, &peg, &start, &target, band);
    }
    let geometry = peg
        .push_geometry(&start, band, args.delta)
        .map_err(|e| match e {
            WorldError::PusherInGrasp => anyhow!(
                "--peg {} at --from: the pushed end must protrude beyond the pad, where the pusher can reach it",
                args.peg
            ),
            WorldError::OffSupport => anyhow!("the peg at the start pose is not on the pad"),
            other => anyhow!("push geometry at the start pose: {other}"),
        })?;
    let side = pad_side();
    let pad = Workspace {
        min: Vec2::new(0.0, 0.0),
        max: Vec2::new(side, side),
    };
    let request = PlanRequest {
        geometry,
        far_contact: Some(Vec2::new(0.5 * length, 0.0)),
        far_geometry: None,
        limits: PlanLimits {
            band,
            workspace: Some(pad),
            contact_keep_out: Some(pad),
        },
        radius: if args.min_distance {
            RadiusRule::MinimumDistance
        } else {
            RadiusRule::Ratio(radius_ratio)
        },
    };
    let strategy = Strategy::from(args.strategy);
    let plans = if via.is_empty() {
        plan(strategy, &start, &target, &request)?
    } else {
        vec![plan_via(strategy, &start, &via, &target, &request)?]
    };
    let tolerance = reorient::plan::LOCUS_TOLERANCE * geometry.delta;
    if let Some(path) = &args.plot {
        plan_plot::write_svg(path, &plans, width, length, side)
            .with_context(|| format!("cannot write plot {}", path.display()))?;
    }
    if args.json {
        emit_json(&plans_json(&plans, &geometry, tolerance), true)?;
    } else {
        emit(&plans_table(&plans, &geometry, tolerance))?;
    }
    Ok(true)
}

pub(super) fn pose_json(p: &Pose) -> serde_json::Value {
    json!({"x": p.position.x, "y": p.position.y, "angle_deg": wrap_angle(p.angle).to_degrees()})
}

pub(super) fn plans_json(plans: &[Plan], g: &PushGeometry, tolerance: f64) -> serde_json::Value {
    let plans: Vec<_> = plans
        .iter()
        .map(|p| {
            let steps: Vec<_> = p
                .steps
                .iter()
                .map(|s| {
                    let mut step = match s.segment {
                        Segment::Arc { centre, sweep } => json!({
                            "kind": "arc", "centre": [centre.x, centre.y], "sweep_deg": sweep.to_degrees(),
                            "contact_radius": s.push.contact_radius,
                        }),
                        Segment::Translation { offset } => json!({
                            "kind": "translation", "offset": [offset.x, offset.y],
                        }),
                    };
                    step["pushing_angle_deg"] = json!(s.push.pushing_angle.to_degrees());
                    step["off_locus"] = json!(s.push.off_locus);
                    step["pushable"] = json!(s.push.pushable);
                    step["in_band"] = json!(s.in_band);
                    step["in_workspace"] = json!(s.in_workspace);
                    step["end"] = pose_json(&s.end);
                    step
                })
                .collect();
            json!({
                "branch": p.branch,
                "feasible": p.is_feasible(tolerance),
                "locus_centre_travel": p.locus_centre_travel(),
                "total_rotation_deg": p.total_rotation().to_degrees(),
                "steps": steps,
            })
        })
        .collect();
    json!({
        "geometry": {"delta": g.delta, "b": g.cop_distance, "ptl_deg": g.ptl_angle.to_degrees()},
        "plans": plans,
    })
}

pub(super) fn plans_table(plans: &[Plan], g: &PushGeometry, tolerance: f64) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "push geometry: b = {:.3} mm, δ = {:.3} mm, pure translation line at {:.3}° in the peg frame",
        g.cop_distance,
        g.delta,
        g.ptl_angle.to_degrees()
    );
    if plans.is_empty() {
        let _ = writeln!(out, "no plan");
    }
    for (i, p) in plans.iter().enumerate() {
        let _ = writeln!(
            out,
            "\nplan {} — {} — {} — locus centre travels {:.2} mm, turns {:.2}°",
            i + 1,
            p.branch,
            if p.is_feasible(tolerance) {
                "feasible"
            } else {
                "NOT feasible"
            },
            p.locus_centre_travel(),
            p.total_rotation().to_degrees()
        );
        for s in &p.steps {
            let what = match s.segment {
                Segment::Arc { centre, sweep } => format!(
                    "arc about ({:.3}, {:.3}) by {:+.3}°, contact radius ρ = {:.2}",
                    centre.x,
                    centre.y,
                    sweep.to_degrees(),
                    s.push.contact_radius
                ),
                Segment::Translation { offset } => {
                    format!("translate by ({:+.3}, {:+.3}) mm", offset.x, offset.y)
                }
            };
            let mut flags = Vec::new();
            if !s.push.pushable {
                flags.push("needs a pull");
            }
            if !s.in_band {
                flags.push("outside the band");
            }
            if !s.in_workspace {
                flags.push("leaves the pad");
            }
            if s.push.off_locus > tolerance {
                flags.push("centre off the locus");
            }
            let _ = writeln!(
                out,
                "  {what}; θ = {:+.2}°; ends at ({:.3}, {:.3}, {:.3}°){}",
                s.push.pushing_angle.to_degrees(),
                s.end.position.x,
                s.end.position.y,
                wrap_angle(s.end.angle).to_degrees(),
                if flags.is_empty() {
                    String::new()
                } else {
                    format!("  [{}]", flags.join(", "))
                }
            );
        }
    }
    out
}
