//! What push-only contact rules out, in closed form, against the reachability map.
//!
//! The peg can be carried along its axis only so far: the end pushed last must end with
//! its contact outside the jaw, and a push at one end never pulls the peg back toward that
//! end. After the last push at the −x end (its contact at X₋ ≤ −J, J the jaw's half-width
//! from the pad's centre), pushes at the +x end can still move X₋, by exactly
//! −K (cos φₑ − cos φₛ) − s (sin φₑ − sin φₛ) per turn about a centre at offset s on the
//! +x end's locus line (K = 2b − δ, b the peg's half-length), and by −d cos φ ≤ 0 per axial
//! push. With |s| ≥ s_min (the band's 80° edge) the peg's centre ends at most
//!
//! ```text
//! B(φ) = b cos φ − J + max(0, K (cos φ* − cos |φ|) − s_min (sin |φ| − sin φ*)),
//! tan φ* = s_min / K,
//! ```
//!
//! from the pad's centre along x, for any number of pushes (the mirror for −x). The bound
//! was derived, and checked tight to 0.001 mm, by an independent brute force of up to six
//! pushes with continuous sweeps (scripts/reach_bruteforce/, `band.py`); here it is checked
//! against the planner's map under the nominal limits: the map never reaches beyond it,
//! and reaches it to within one grid step and 0.01 mm (the grid is 0.5 mm; at ±20° the
//! grid point at 5.0 mm lies only 0.001 mm inside the bound, and the map does not reach it).

use reorient::geometry::Pose;
use reorient::geometry::pad::pad_side;
use reorient::plan::multi_push::{MultiPushConfig, MultiPushRequest};
use reorient::plan::reach::{ReachRegion, reach};
use reorient::world::peg::InGraspPeg;

const DEG: f64 = std::f64::consts::PI / 180.0;
const GRASP_MARGIN: f64 = 3.0;
const STEP: f64 = 0.5;

/// The closed form above (mm), from the peg's half-length `b`, the jaw's half-width `j`,
/// the locus distance `delta` and the band's smallest locus offset `s_min`.
fn axial_bound(phi: f64, b: f64, j: f64, delta: f64, s_min: f64) -> f64 {
    let k = 2.0 * b - delta;
    let star = (s_min / k).atan();
    let a = phi.abs();
    let turn = if a > star {
        k * (star.cos() - a.cos()) - s_min * (a.sin() - star.sin())
    } else {
        0.0
    };
    b * phi.cos() - j + turn.max(0.0)
}

#[test]
fn the_map_reaches_the_axial_bound_and_never_beyond_it() {
    let peg = InGraspPeg::default();
    let c = 0.5 * pad_side();
    let start = Pose::new(c, c, 0.0);
    let config = MultiPushConfig {
        margin: None,
        ..MultiPushConfig::default()
    };
    let request =
        MultiPushRequest::for_peg(&peg, &start, (2.0 * DEG, 80.0 * DEG), GRASP_MARGIN, config)
            .expect("the centred peg protrudes at both ends");
    let models = request.end_models();
    assert_eq!(models.len(), 2);
    // The bound takes one δ and s_min: the peg is symmetric, so both ends share them.
    let (delta, s_min) = (models[0].geometry.delta, models[0].s_min);
    for m in &models[1..] {
        assert!((m.geometry.delta - delta).abs() < 1e-9 && (m.s_min - s_min).abs() < 1e-9);
    }
    let (b, j) = (0.5 * peg.length_mm, c + GRASP_MARGIN);
    let angles: Vec<f64> = (-7..=7).map(|k| f64::from(4 * k) * DEG).collect();
    let region = ReachRegion::around(start.position, 8.0, STEP);
    let map = reach(&start, &angles, &region, &request).expect("a valid map");
    let cols = region.columns();
    for a in &map.angles {
        let bound = axial_bound(a.angle, b, j, delta, s_min);
        let (mut plus, mut minus) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        for (idx, p) in a.pushes.iter().enumerate() {
            if p.is_some() {
                let dx = region.point(idx % cols, idx / cols).x - start.position.x;
                plus = plus.max(dx);
                minus = minus.max(-dx);
            }
        }
        let deg = a.angle / DEG;
        for (side, reached) in [("+x", plus), ("−x", minus)] {
            assert!(
                reached <= bound + 1e-9,
                "{deg:.0}°: the map reaches {reached:.3} mm toward {side}, past the bound {bound:.3}"
            );
            assert!(
                reached >= bound - STEP - 0.01,
                "{deg:.0}°: the map reaches only {reached:.3} mm toward {side}, the bound is {bound:.3}"
            );
        }
    }
}
