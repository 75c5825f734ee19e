//! The simulated worlds: the exact quasi-static motion against the straight-line plant
//! model it is approximated by (eq. 2.20), the pressure models against their closed-form
//! centre-of-pressure shift, and the safe failures (off the pad, pusher in the grasp,
//! pulling, non-finite input).

use reorient::geometry::Pose;
use reorient::geometry::pad::pad_side;
use reorient::geometry::{Vec2, unit};
use reorient::mechanics::fixed_contact::FixedContactTolerance;
use reorient::mechanics::locus::{LocusSpec, fixed_contact_locus};
use reorient::world::block::TableBlock;
use reorient::world::peg::InGraspPeg;
use reorient::world::pressure::PressureModel;
use reorient::world::{SlidingBody, SlidingWorld, WorldError};

/// δ of the 50 mm block's locus fitted over 0.5°–30°.
fn block_delta() -> f64 {
    let block = TableBlock::default();
    let pose = Pose::new(0.0, 0.0, 0.0);
    let region = block.contact_region(&pose, unit(0.8)).unwrap();
    let contact = pose.to_world(block.contact_local());
    let band = (0.5f64.to_radians(), 30f64.to_radians());
    let spec = LocusSpec::sweep(band.0, band.1, 0.5f64.to_radians(), band).unwrap();
    fixed_contact_locus(&region, contact, &spec, FixedContactTolerance::default())
        .unwrap()
        .fit
        .unwrap()
        .delta
}

#[test]
fn a_constant_local_push_turns_the_block_at_the_straight_line_models_rate() {
    // Eq. 2.20: φ̇ = −V0 sin θ / δ. The exact locus is nearly straight at these angles, so
    // the exact motion agrees within 1 % (the locus's deviation from its fitted line).
    let delta = block_delta();
    let v0 = 10.0;
    for theta_deg in [5.0, 10.0, 20.0] {
        let mut world = SlidingWorld::new(TableBlock::default(), Pose::new(0.0, 0.0, 0.0)).unwrap();
        let theta = f64::to_radians(theta_deg);
        let steps = 200;
        let dt = 0.01;
        for _ in 0..steps {
            let dir = world
                .pose
                .direction_to_world(unit(std::f64::consts::FRAC_PI_4 + theta));
            world.step(dir * v0, dt).unwrap();
        }
        let rate = world.pose.angle / (steps as f64 * dt);
        let model = -v0 * theta.sin() / delta;
        assert!(
            ((rate - model) / model).abs() < 0.01,
            "θ {theta_deg}°: {rate} vs model {model}"
        );
    }
}

#[test]
fn an_axial_push_translates_the_centred_peg() {
    let side = pad_side();
    let peg = InGraspPeg::default();
    let start = Pose::new(0.5 * side, 0.5 * side, 0.0);
    let mut world = SlidingWorld::new(peg, start).unwrap();
    for _ in 0..100 {
        world.step(Vec2::new(5.0, 0.0), 0.02).unwrap();
    }
    // The footprint stays symmetric about the axis: no turn, 10 mm along it.
    assert!(world.pose.angle.abs() < 1e-9, "turned {}", world.pose.angle);
    assert!((world.pose.position.x - (start.position.x + 10.0)).abs() < 1e-9);
}

#[test]
fn the_pusher_stays_on_its_path_through_the_steps() {
    let peg = InGraspPeg::default();
    let start = Pose::new(30.0, 26.0, 0.2);
    let mut world = SlidingWorld::new(peg, start).unwrap();
    let tip0 = world.pusher_point(&world.pose);
    let v = unit(0.45) * 5.0;
    for _ in 0..100 {
        world.step(v, 0.01).unwrap();
    }
    let tip = world.pusher_point(&world.pose);
    assert!((tip - (tip0 + v * 1.0)).norm() < 1e-9);
}

#[test]
fn a_pusher_above_the_plane_shifts_the_centre_of_pressure_by_mu_h() {
    // Moment balance: ∫ p (x − x̄)·d̂ dA = μ P h, so the centre of pressure moves μ h along
    // the push. Rasterised on a 0.5 mm grid: within 2 % of μ h.
    let model = PressureModel {
        pusher_height_mm: 4.0,
        support_mu: 0.3,
        grid_pitch_mm: 0.5,
        ..PressureModel::default()
    };
    let block = TableBlock {
        pressure: model,
        ..TableBlock::default()
    };
    let pose = Pose::new(0.0, 0.0, 0.0);
    for push_angle in [0.3, std::f64::consts::FRAC_PI_4, 1.2] {
        let d = unit(push_angle);
        let region = block.contact_region(&pose, d).unwrap();
        let shift = region.centre_of_pressure() - pose.position;
        let expected = 0.3 * 4.0;
        assert!(
            (shift.dot(&d) - expected).abs() < 0.02 * expected,
            "{push_angle}: {shift:?}"
        );
        assert!(shift.dot(&Vec2::new(-d.y, d.x)).abs() < 0.02 * expected);
    }
}

#[test]
fn non_uniform_pressure_moves_the_centre_of_rotation() {
    let uniform = TableBlock::default();
    let graded = TableBlock {
        pressure: PressureModel {
            gradient_per_mm: Vec2::new(0.01, -0.005),
            ..PressureModel::default()
        },
        ..TableBlock::default()
    };
    let pose = Pose::new(0.0, 0.0, 0.0);
    let push = unit(std::f64::consts::FRAC_PI_4 + 0.2) * 5.0;
    let a = SlidingWorld::new(uniform, pose)
        .unwrap()
        .twist_at(&pose, push)
        .unwrap();
    let b = SlidingWorld::new(graded, pose)
        .unwrap()
        .twist_at(&pose, push)
        .unwrap();
    let (ca, cb) = (a.centre_local.unwrap(), b.centre_local.unwrap());
    assert!((ca - cb).norm() > 1.0, "{ca:?} vs {cb:?}");
}

#[test]
fn a_flange_offset_keeps_the_corner_ahead_of_the_shaft() {
    let block = TableBlock {
        flange_offset_mm: 8.0,
        ..TableBlock::default()
    };
    let mut world = SlidingWorld::new(block, Pose::new(0.0, 0.0, 0.0)).unwrap();
    for _ in 0..100 {
        let dir = world
            .pose
            .direction_to_world(unit(std::f64::consts::FRAC_PI_4 + 0.3));
        world.step(dir * 5.0, 0.02).unwrap();
    }
    let gap = world.contact_point() - world.pusher_point(&world.pose);
    assert!((gap.norm() - 8.0).abs() < 1e-9);
    let diagonal = world
        .pose
        .direction_to_world(unit(std::f64::consts::FRAC_PI_4));
    assert!((gap.normalize() - diagonal).norm() < 1e-9);
}

#[test]
fn leaving_the_pad_entering_the_grasp_pulling_and_nan_are_safe_errors() {
    let peg = InGraspPeg::default();
    let side = pad_side();
    // The pushed end is on the pad: refused at once.
    assert_eq!(
        SlidingWorld::new(peg, Pose::new(0.5 * side + 30.0, 0.5 * side, 0.0)).err(),
        Some(WorldError::PusherInGrasp)
    );
    let mut world = SlidingWorld::new(peg, Pose::new(0.5 * side, 0.5 * side, 0.0)).unwrap();
    assert!(matches!(
        world.step(Vec2::new(-5.0, 0.0), 0.1),
        Err(WorldError::ContactLost(_))
    ));
    assert_eq!(
        world.step(Vec2::new(f64::NAN, 0.0), 0.1).err(),
        Some(WorldError::NonFinite)
    );
    // Push the peg along its axis until the end reaches the pad: a safe stop, the pose kept.
    let mut last = world.pose;
    let outcome = loop {
        match world.step(Vec2::new(5.0, 0.0), 0.1) {
            Ok(r) => last = r.pose,
            Err(e) => break e,
        }
    };
    assert_eq!(outcome, WorldError::PusherInGrasp);
    assert_eq!(world.pose, last);
    // Pushed sideways off the pad.
    let mut world = SlidingWorld::new(peg, Pose::new(0.5 * side, 2.0, 0.0)).unwrap();
    let mut err = None;
    for _ in 0..2000 {
        if let Err(e) = world.step(unit(-1.2) * 5.0, 0.05) {
            err = Some(e);
            break;
        }
    }
    assert!(
        matches!(
            err,
            Some(WorldError::OffSupport | WorldError::ContactLost(_))
        ),
        "{err:?}"
    );
}
