//! Pressure grids: a polygon rasterised onto the 44×44, 1.27 mm pad gives the polygon's
//! own centres to within the rasterisation error, and the grid's closed-form fan sums
//! agree with brute-force midpoint sums over the same grid pressure.

use crate::common;

use common::brute_force::{Sampled, midpoints, rotation_centre};
use reorient::geometry::{Vec2, clip_to_box, rotation};
use reorient::mechanics::fixed_contact::{FixedContactTolerance, rotation_centre_fixed_contact};
use reorient::mechanics::locus::ThesisFrame;
use reorient::mechanics::{ContactRegion, PressureGrid};

const PAD: f64 = 44.0 * 1.27;

/// The in-grasp case: a 6.35 mm × 76.2 mm peg at 17° across the pad, its footprint
/// clipped by the pad; the pusher at the middle of the peg's protruding end.
fn peg_on_pad() -> (Vec<Vec2>, Vec2) {
    let (w, l) = (6.35, 76.2);
    let centre = Vec2::new(30.0, 26.0);
    let rot = rotation(17f64.to_radians());
    let corners = [
        (-l / 2.0, -w / 2.0),
        (l / 2.0, -w / 2.0),
        (l / 2.0, w / 2.0),
        (-l / 2.0, w / 2.0),
    ]
    .map(|(x, y)| centre + rot * Vec2::new(x, y));
    let contact = centre + rot * Vec2::new(l / 2.0, 0.0);
    (corners.to_vec(), contact)
}

#[test]
fn rasterised_polygon_gives_the_polygon_centres_within_the_rasterisation_error() {
    let (peg, contact) = peg_on_pad();
    let footprint = clip_to_box(&peg, 0.0, PAD, 0.0, PAD);
    let polygon = ContactRegion::polygon(&footprint, 1.0).unwrap();
    let grid = PressureGrid::rasterise_polygon(44, 44, 1.27, Vec2::zeros(), &peg, 1.0).unwrap();
    let grid = ContactRegion::grid(grid).unwrap();
    // Rasterisation keeps the load exactly and moves the centre of pressure by a fraction
    // of a pitch: partial cells spread their area over the whole cell.
    assert!((grid.load() - polygon.load()).abs() < 1e-9 * polygon.load());
    let shift = (grid.centre_of_pressure() - polygon.centre_of_pressure()).norm();
    assert!(shift < 0.02 * 1.27, "centre of pressure moved {shift} mm");
    let frame = ThesisFrame::new(&polygon, contact).unwrap();
    let tol = FixedContactTolerance::default();
    let mut worst = 0.0_f64;
    for angle_deg in [1.0, 5.0, 15.0, 30.0, 60.0, 90.0, 120.0, -20.0] {
        let push = frame.direction(f64::to_radians(angle_deg));
        let a = rotation_centre_fixed_contact(&polygon, contact, push, tol).unwrap();
        let b = rotation_centre_fixed_contact(&grid, contact, push, tol).unwrap();
        let (a, b) = (a.centre.point().unwrap(), b.centre.point().unwrap());
        let rel = (a - b).norm() / (a - contact).norm();
        worst = worst.max(rel);
    }
    // The stated rasterisation error: the centres differ by under 0.1 % of the distance
    // from the contact (the grid's second moments differ from the polygon's by O(pitch²)
    // over the few boundary cells).
    println!("worst relative difference polygon vs rasterised grid: {worst:.3e}");
    assert!(worst < 1e-3, "worst {worst:e}");
}

#[test]
fn grid_fan_sums_match_brute_force_midpoints_on_the_same_pressure() {
    // A non-uniform grid: a pressure ramp over a blob, so interior edges carry jumps.
    let grid = PressureGrid::from_fn(44, 44, 1.27, Vec2::zeros(), |r, c| {
        let (x, y) = (c as f64 - 20.0, r as f64 - 22.0);
        if x * x / 100.0 + y * y / 30.0 < 1.0 {
            1.0 + 0.05 * c as f64
        } else {
            0.0
        }
    })
    .unwrap();
    let pressure =
        |x: f64, y: f64| grid.value((y / 1.27).floor() as isize, (x / 1.27).floor() as isize);
    // 11 × 11 midpoints per taxel.
    let cells = midpoints(
        &Sampled {
            x_range: (0.0, PAD),
            y_range: (0.0, PAD),
            pressure: &pressure,
        },
        44 * 11,
    );
    let region = ContactRegion::grid(grid.clone()).unwrap();
    let contact = Vec2::new(45.0 * 1.27 * 0.8, 22.0 * 1.27 + 0.4);
    let frame = ThesisFrame::new(&region, contact).unwrap();
    for angle_deg in [3.0, 20.0, 50.0, 100.0] {
        let push = frame.direction(f64::to_radians(angle_deg));
        let s =
            rotation_centre_fixed_contact(&region, contact, push, FixedContactTolerance::default())
                .unwrap();
        let ours = s.centre.point().unwrap();
        let (bx, by) =
            rotation_centre(&cells, (contact.x, contact.y), (push.x, push.y), 1e5).unwrap();
        let rel = (ours - Vec2::new(bx, by)).norm() / (ours - contact).norm();
        // Midpoint sums on 121 points per taxel: error ~1e-5 relative.
        assert!(
            rel < 5e-5,
            "{angle_deg}°: {ours:?} vs ({bx}, {by}), rel {rel:e}"
        );
    }
}
