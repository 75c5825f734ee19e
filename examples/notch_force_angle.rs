//! The force the V-notch pusher must exert on the in-grasp peg's end, against the pushing
//! direction θ measured from the pure translation line (docs/runtime.md, "What changed":
//! why the law saturates at ±85°), and the exact rotation centre's distance R from the
//! contact near the band's far end.
//!
//! Quasi-static pushing at a fixed contact (thesis §2.2, eq. 2.10): the pusher's force
//! balances the support's friction on the footprint, so it is −f_f of the solution for
//! the push direction. Its angle off the peg's axis says how far the notch must hold the
//! end sideways; a 90° notch with friction μ on its flanks holds up to 45° + atan μ.
//!
//! ```text
//! cargo run --release --example notch_force_angle
//! ```

use reorient::geometry::pad::pad_side;
use reorient::geometry::{Pose, Vec2, rotation};
use reorient::mechanics::fixed_contact::FixedContactTolerance;
use reorient::mechanics::{ContactRegion, rotation_centre_fixed_contact};
use reorient::world::peg::{InGraspPeg, PegEnd};

const PUSH_ANGLES_DEG: [f64; 7] = [30.0, 60.0, 75.0, 80.0, 85.0, 88.0, 90.0];

/// For the −x end of `peg` at `pose`: per push angle θ (deg, from the pure translation
/// line, turning the peg counter-clockwise), the force's angle off the peg's axis (deg) and
/// the rotation centre's distance from the contact (mm; infinite for a translation).
fn force_angles(peg: &InGraspPeg, pose: &Pose) -> Result<Vec<(f64, f64, f64)>, String> {
    let footprint = peg.footprint_on_pad(pose).ok_or("the peg is off the pad")?;
    let region = ContactRegion::polygon(&footprint, 1.0).map_err(|e| e.to_string())?;
    let contact = pose.to_world(peg.end_contact_local(PegEnd::Minus));
    let ptl = (region.centre_of_pressure() - contact).normalize();
    let axis = Vec2::new(pose.angle.cos(), pose.angle.sin());
    PUSH_ANGLES_DEG
        .iter()
        .map(|&deg| {
            let push = rotation(deg.to_radians()) * ptl;
            let solution = rotation_centre_fixed_contact(
                &region,
                contact,
                push,
                FixedContactTolerance::default(),
            )
            .map_err(|e| format!("θ = {deg}°: {e}"))?;
            let force = -solution.friction.force;
            let off_axis = force.y.atan2(force.x) - axis.y.atan2(axis.x);
            let r = solution
                .centre
                .point()
                .map_or(f64::INFINITY, |c| (c - contact).norm());
            Ok((deg, off_axis.to_degrees().abs(), r))
        })
        .collect()
}

fn main() -> Result<(), String> {
    let peg = InGraspPeg::default();
    let c = 0.5 * pad_side();
    let poses = [
        ("centred, axis along x", Pose::new(c, c, 0.0)),
        (
            "pushed 5 mm in and turned 20°",
            Pose::new(c + 5.0, c, 20f64.to_radians()),
        ),
    ];
    println!(
        "The ¼\" × 3\" peg ({} × {} mm) pushed at its −x end; θ from the pure translation line.",
        peg.width_mm, peg.length_mm
    );
    for (name, pose) in poses {
        println!("\n{name}:");
        println!("| θ | force off the peg's axis | R (contact to rotation centre) |");
        println!("|---:|---:|---:|");
        for (deg, off, r) in force_angles(&peg, &pose)? {
            println!("| {deg:.0}° | {off:.1}° | {r:.1} mm |");
        }
    }
    Ok(())
}
