//! `reorient arm fk|ik|jacobian`: inspect the pushing arm's kinematics (thesis §3.2.2,
//! eqs. 3.2, 3.3). Degrees at this edge, millimetres throughout.

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use nalgebra::{Matrix2, Matrix4};
use reorient::arm::cartesian::{CartesianConfig, CartesianVelocityController};
use reorient::arm::kinematics::{ArmGeometry, JointPositions, JointRange};
use serde_json::{Value, json};

use super::output::outln;
use super::parse::{finite_number, point};

/// Forward kinematics, inverse kinematics and Jacobians of the prismatic–revolute arm.
///
/// The arm: a lead-screw platform travelling d along X₀ carries a revolute link of
/// length R turning by θ about Z₁; the tip is at (R cos θ + d, R sin θ). The Jacobians are
/// singular at θ = ±90°, where the tip can only move along X₀.
///
/// Examples:
///   reorient arm fk --d 120 --theta 30
///   reorient arm ik --tip 180,50 --json
///   reorient arm jacobian --theta 85 --margin 10
#[derive(Debug, Args)]
#[command(verbatim_doc_comment)]
pub struct ArmArgs {
    #[command(subcommand)]
    pub command: ArmCommand,
    #[command(flatten)]
    pub geometry: GeometryArgs,
    /// Print one JSON document on stdout instead of text.
    #[arg(long, global = true)]
    pub json: bool,
}

/// The arm's geometry; defaults are the project's assumed arm (see `ArmGeometry`).
#[derive(Debug, Args)]
pub struct GeometryArgs {
    /// Revolute link length R (mm).
    #[arg(long, global = true, value_name = "MM", default_value = "100", value_parser = finite_number, allow_hyphen_values = true)]
    pub link_length: f64,
    /// Prismatic travel MIN,MAX (mm).
    #[arg(long, global = true, value_name = "MIN,MAX", default_value = "0,250", value_parser = point, allow_hyphen_values = true)]
    pub prismatic_range: [f64; 2],
    /// Revolute range MIN,MAX (degrees).
    #[arg(long, global = true, value_name = "MIN,MAX", default_value = "-100,100", value_parser = point, allow_hyphen_values = true)]
    pub revolute_range: [f64; 2],
}

#[derive(Debug, Subcommand)]
pub enum ArmCommand {
    /// Forward kinematics: the transform ⁰₂T (§3.2.2) and the tip position for joints (d, θ).
    Fk {
        /// Prismatic joint travel d (mm).
        #[arg(long, value_parser = finite_number, allow_hyphen_values = true)]
        d: f64,
        /// Revolute joint angle θ (degrees).
        #[arg(long, value_parser = finite_number, allow_hyphen_values = true)]
        theta: f64,
    },
    /// Inverse kinematics: both joint solutions (link forward, |θ| ≤ 90°, and folded back)
    /// reaching a tip position, each marked inside or outside the joint limits.
    Ik {
        /// Tip position X,Y in the base frame (mm).
        #[arg(long, value_name = "X,Y", value_parser = point, allow_hyphen_values = true)]
        tip: [f64; 2],
    },
    /// Jacobians at θ: tool frame ³J (eq. 3.2), base frame ⁰J (eq. 3.3), their inverses
    /// and determinant, and what the cartesian controller's singular margin does there.
    Jacobian {
        /// Revolute joint angle θ (degrees).
        #[arg(long, value_parser = finite_number, allow_hyphen_values = true)]
        theta: f64,
        /// Singular margin around ±90° (degrees) for the controller's policy report.
        #[arg(long, value_name = "DEG", default_value = "10", value_parser = finite_number, allow_hyphen_values = true)]
        margin: f64,
    },
}

/// Run `reorient arm …`.
pub fn run(args: &ArmArgs) -> Result<()> {
    let geometry = geometry(&args.geometry)?;
    let report = match &args.command {
        ArmCommand::Fk { d, theta } => fk_report(&geometry, *d, *theta),
        ArmCommand::Ik { tip } => ik_report(&geometry, *tip)?,
        ArmCommand::Jacobian { theta, margin } => jacobian_report(&geometry, *theta, *margin)?,
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(&report, 0);
    }
    Ok(())
}

fn geometry(args: &GeometryArgs) -> Result<ArmGeometry> {
    let geometry = ArmGeometry {
        link_length: args.link_length,
        prismatic: JointRange {
            min: args.prismatic_range[0],
            max: args.prismatic_range[1],
        },
        revolute: JointRange {
            min: args.revolute_range[0].to_radians(),
            max: args.revolute_range[1].to_radians(),
        },
    };
    // A metre-scale arm; far beyond, the kinematics' squares overflow f64.
    let limit = 1e4;
    if !(args.link_length > 0.0 && args.link_length <= limit) {
        bail!(
            "--link-length must be in (0, {limit}] mm, got {}",
            args.link_length
        );
    }
    for (flag, [min, max]) in [
        ("--prismatic-range", args.prismatic_range),
        ("--revolute-range", args.revolute_range),
    ] {
        if !(min < max && min.abs() <= limit && max.abs() <= limit) {
            bail!("{flag} must be MIN,MAX with MIN < MAX, each within ±{limit}, got {min},{max}");
        }
    }
    geometry
        .validate()
        .context("--link-length, --prismatic-range, --revolute-range")?;
    Ok(geometry)
}

fn matrix2_json(m: &Matrix2<f64>) -> Value {
    json!([[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]])
}

fn matrix4_json(m: &Matrix4<f64>) -> Value {
    Value::Array(
        (0..4)
            .map(|r| json!([m[(r, 0)], m[(r, 1)], m[(r, 2)], m[(r, 3)]]))
            .collect(),
    )
}

fn fk_report(geometry: &ArmGeometry, d: f64, theta_deg: f64) -> Value {
    let q = JointPositions {
        d,
        theta: theta_deg.to_radians(),
    };
    let tip = geometry.tip_position(q);
    json!({
        "d_mm": d,
        "theta_deg": theta_deg,
        "link_length_mm": geometry.link_length,
        "tip_mm": [tip.x, tip.y],
        "transform_0_to_2": matrix4_json(&geometry.transform_0_to_2(q)),
        "within_limits": geometry.within_limits(q),
    })
}

fn ik_report(geometry: &ArmGeometry, tip: [f64; 2]) -> Result<Value> {
    let solutions = geometry
        .inverse_kinematics(tip[0], tip[1])
        .context("--tip")?;
    let rows: Vec<Value> = solutions
        .iter()
        .map(|s| {
            json!({
                "branch": s.branch,
                "d_mm": s.joints.d,
                "theta_deg": s.joints.theta.to_degrees(),
                "within_limits": s.within_limits,
            })
        })
        .collect();
    Ok(json!({ "tip_mm": tip, "link_length_mm": geometry.link_length, "solutions": rows }))
}

fn jacobian_report(geometry: &ArmGeometry, theta_deg: f64, margin_deg: f64) -> Result<Value> {
    if !(0.0..90.0).contains(&margin_deg) {
        bail!("--margin must be in [0, 90) degrees, got {margin_deg}");
    }
    let theta = theta_deg.to_radians();
    let inverse = |m: Result<Matrix2<f64>, _>| match m {
        Ok(m) => matrix2_json(&m),
        Err(_) => Value::Null,
    };
    let controller = CartesianVelocityController::new(CartesianConfig {
        geometry: *geometry,
        singular_margin: margin_deg.to_radians(),
        ..CartesianConfig::default()
    })?;
    let scale = controller.singular_scale(theta)?;
    Ok(json!({
        "theta_deg": theta_deg,
        "link_length_mm": geometry.link_length,
        "jacobian_tool": matrix2_json(&geometry.jacobian_tool(theta)),
        "jacobian_base": matrix2_json(&geometry.jacobian_base(theta)),
        "determinant_mm": geometry.jacobian_tool(theta).determinant(),
        "inverse_jacobian_tool": inverse(geometry.inverse_jacobian_tool(theta)),
        "inverse_jacobian_base": inverse(geometry.inverse_jacobian_base(theta)),
        "singular_margin_deg": margin_deg,
        "inside_singular_margin": scale < 1.0,
        "singular_speed_scale": scale,
    }))
}

/// Text form of a report: one `key: value` line per field, matrices row by row.
fn print_text(value: &Value, indent: usize) {
    let pad = " ".repeat(indent);
    let Value::Object(map) = value else {
        outln!("{pad}{value}");
        return;
    };
    for (key, field) in map {
        match field {
            Value::Array(rows) if rows.iter().all(Value::is_object) => {
                outln!("{pad}{key}:");
                for row in rows {
                    print_text(row, indent + 2);
                    outln!();
                }
            }
            Value::Array(rows) if rows.iter().all(Value::is_array) => {
                outln!("{pad}{key}:");
                for row in rows {
                    outln!("{pad}  {row}");
                }
            }
            Value::Null => outln!("{pad}{key}: (singular)"),
            other => outln!("{pad}{key}: {other}"),
        }
    }
}
