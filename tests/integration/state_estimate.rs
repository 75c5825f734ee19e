//! The state estimator against the plant's own geometry: an object placed by the plant
//! model at known (φ, d) on its path is read back as (φ, d); a counter-clockwise arc reads
//! as the mirror image of a clockwise one; the scan delay is carried forward.

use reorient::estimate::{Observation, PathReference, path_state};
use reorient::geometry::Vec2;
use reorient::plant::{Path, PlantState, pose_of};

fn observe(contact: [f64; 2], heading: f64) -> Observation {
    Observation {
        contact: Vec2::new(contact[0], contact[1]),
        heading,
        heading_age: 0.0,
        heading_rate: 0.0,
    }
}

#[test]
fn states_placed_by_the_plant_are_read_back() {
    let centre = [10.0, -200.0];
    let rho = 200.0;
    let arc = Path::Arc { rho, centre };
    let reference = PathReference::Arc {
        centre: Vec2::new(centre[0], centre[1]),
        rho,
        start_angle: std::f64::consts::FRAC_PI_2,
        sweep: -1.0,
    };
    for (phi, d, s) in [(0.1, 3.0, 1.4), (-0.3, -7.5, 1.2), (0.0, 0.0, 0.9)] {
        let pose = pose_of(&arc, &PlantState { phi, d, h: 0.0, s });
        let state = path_state(&reference, &observe(pose.contact, pose.heading));
        assert!((state.phi - phi).abs() < 1e-12, "φ {} vs {phi}", state.phi);
        assert!((state.d - d).abs() < 1e-9, "d {} vs {d}", state.d);
        assert!(!state.mirrored);
        let expected_progress = (s - std::f64::consts::FRAC_PI_2) / -1.0;
        assert!((state.progress - expected_progress).abs() < 1e-12);
    }
    let line = PathReference::Line {
        origin: Vec2::new(0.0, 0.0),
        direction: Vec2::new(1.0, 0.0),
        length: 100.0,
    };
    let pose = pose_of(
        &Path::Line,
        &PlantState {
            phi: 0.2,
            d: -4.0,
            h: 0.0,
            s: 25.0,
        },
    );
    let state = path_state(&line, &observe(pose.contact, pose.heading));
    assert!((state.phi - 0.2).abs() < 1e-12 && (state.d + 4.0).abs() < 1e-12);
    assert!((state.progress - 0.25).abs() < 1e-12);
}

#[test]
fn a_counter_clockwise_arc_reads_as_the_mirrored_clockwise_one() {
    // Mirror the clockwise arc about the x axis: centre (0, 200) becomes (0, −200)…
    let cw = PathReference::Arc {
        centre: Vec2::new(0.0, 200.0),
        rho: 200.0,
        start_angle: -1.2,
        sweep: -0.5,
    };
    let ccw = PathReference::Arc {
        centre: Vec2::new(0.0, -200.0),
        rho: 200.0,
        start_angle: 1.2,
        sweep: 0.5,
    };
    let contact = Vec2::new(40.0, 200.0 - 190.0);
    let heading = -0.3;
    let a = path_state(&cw, &observe([contact.x, contact.y], heading));
    let b = path_state(&ccw, &observe([contact.x, -contact.y], -heading));
    assert!(b.mirrored && !a.mirrored);
    assert!((a.phi - b.phi).abs() < 1e-12 && (a.d - b.d).abs() < 1e-12);
    assert!((a.progress - b.progress).abs() < 1e-12);
    assert!((b.world_pushing_angle(0.2) + 0.2).abs() < 1e-15);
}

#[test]
fn the_scan_delay_is_carried_forward() {
    let line = PathReference::Line {
        origin: Vec2::zeros(),
        direction: Vec2::new(1.0, 0.0),
        length: 10.0,
    };
    let mut obs = observe([1.0, 0.0], 0.1);
    obs.heading_age = 0.02;
    obs.heading_rate = -0.5;
    let state = path_state(&line, &obs);
    assert!((state.phi - (0.1 - 0.01)).abs() < 1e-12);
}
