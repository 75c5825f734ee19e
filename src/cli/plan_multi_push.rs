//! `reorient plan --strategy multi-push`: the cheapest plan of pushes at either end, or
//! (exit 1) why there is none and the nearest target there is one to.

use std::fmt::Write as _;

use anyhow::{Result, anyhow};
use reorient::geometry::{Pose, wrap_angle};
use reorient::plan::multi_push::{MultiPushConfig, MultiPushPlan, MultiPushRequest, plan};
use reorient::plan::nearest::{NEAREST_ANGLE_SPAN, NEAREST_HALF_WIDTH_MM, nearest_reachable};
use reorient::plan::reach::NearestTarget;
use reorient::plan::{LOCUS_TOLERANCE, PlanError};
use reorient::world::peg::InGraspPeg;
use serde_json::json;

use super::output::{emit, emit_json};
use super::plan::{PlanArgs, plans_json, plans_table, pose_json};

/// Returns whether a plan was found (`false`: unreachable, reported).
pub fn run(
    args: &PlanArgs,
    peg: &InGraspPeg,
    start: &Pose,
    target: &Pose,
    band: (f64, f64),
) -> Result<bool> {
    let grasp_margin = 3.0;
    let request =
        MultiPushRequest::for_peg(peg, start, band, grasp_margin, MultiPushConfig::default())
            .map_err(|e| anyhow!("--from: {e}"))?;
    let request = match args.delta {
        Some(d) => MultiPushRequest {
            minus: request
                .minus
                .map(|g| reorient::mechanics::PushGeometry { delta: d, ..g }),
            plus: request
                .plus
                .map(|g| reorient::mechanics::PushGeometry { delta: d, ..g }),
            ..request
        },
        None => request,
    };
    match plan(start, target, &request) {
        Ok(p) => {
            let g = request
                .minus
                .or(request.plus)
                .ok_or_else(|| anyhow!("no geometry"))?;
            let plans = [p.to_plan()];
            if let Some(path) = &args.plot {
                super::plan_plot::write_svg(
                    path,
                    &plans,
                    peg.width_mm,
                    peg.length_mm,
                    reorient::geometry::pad::pad_side(),
                )
                .map_err(|e| anyhow!("cannot write plot {}: {e}", path.display()))?;
            }
            let tolerance = LOCUS_TOLERANCE * g.delta;
            if args.json {
                let mut doc = plans_json(&plans, &g, tolerance);
                doc["multi_push"] = multi_push_json(&p);
                emit_json(&doc, true)?;
            } else {
                emit(&format!(
                    "{}{}",
                    plans_table(&plans, &g, tolerance),
                    multi_push_table(&p)
                ))?;
            }
            Ok(true)
        }
        Err(PlanError::NoSolution { why, .. }) => {
            // The nearest reachable target: the map about the start, at the target's angle
            // and within 5° of it (plan::nearest).
            let nearest = nearest_reachable(start, target, &request, 0.5 * peg.length_mm)?;
            if args.json {
                emit_json(
                    &json!({
                        "reachable": false,
                        "reason": why,
                        "nearest_reachable": nearest.map(|n| {
                            let mut v = pose_json(&n.pose);
                            v["pushes"] = json!(n.pushes);
                            v
                        }),
                    }),
                    true,
                )?;
            }
            eprintln!(
                "unreachable: {why}\nnearest reachable target: {}",
                nearest_text(nearest)
            );
            Ok(false)
        }
        Err(e) => Err(e.into()),
    }
}

/// The nearest reachable target in words: `X,Y,DEG (N pushes)`, as `--target` takes it.
pub fn nearest_text(nearest: Option<NearestTarget>) -> String {
    nearest.map_or_else(
        || {
            format!(
                "none within {NEAREST_HALF_WIDTH_MM} mm and {:.0}°",
                NEAREST_ANGLE_SPAN.to_degrees()
            )
        },
        |n| {
            format!(
                "{:.3},{:.3},{:.3} ({} pushes)",
                n.pose.position.x,
                n.pose.position.y,
                wrap_angle(n.pose.angle).to_degrees(),
                n.pushes
            )
        },
    )
}

fn multi_push_json(p: &MultiPushPlan) -> serde_json::Value {
    let steps: Vec<_> = p
        .steps
        .iter()
        .map(|s| {
            json!({
                "end": s.end,
                "contact_path_mm": s.contact_path_mm,
                "transit_before": s.transit_before.map(|t| json!({
                    "from": t.from, "to": t.to,
                    "from_point": [t.from_point.x, t.from_point.y],
                    "to_point": [t.to_point.x, t.to_point.y],
                    "duration_s": t.duration_s,
                })),
            })
        })
        .collect();
    json!({"label": p.label, "robust": p.robust, "cost": p.cost, "steps": steps})
}

fn multi_push_table(p: &MultiPushPlan) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\ncost {:.2} s: push {:.2} mm ({:.2} s) + {} transit(s) ({:.2} s); {} limits",
        p.cost.total_s,
        p.cost.push_length_mm,
        p.cost.push_time_s,
        p.cost.transits,
        p.cost.transit_time_s,
        if p.robust {
            "robust (0.5 mm, 1°)"
        } else {
            "nominal"
        }
    );
    for (i, s) in p.steps.iter().enumerate() {
        if let Some(t) = s.transit_before {
            let _ = writeln!(
                out,
                "  transit {} → {}: ({:.2}, {:.2}) → ({:.2}, {:.2}), {:.2} s",
                t.from.name(),
                t.to.name(),
                t.from_point.x,
                t.from_point.y,
                t.to_point.x,
                t.to_point.y,
                t.duration_s
            );
        }
        let _ = writeln!(
            out,
            "  push {}: {}, contact path {:.2} mm",
            i + 1,
            s.end.name(),
            s.contact_path_mm
        );
    }
    out
}
