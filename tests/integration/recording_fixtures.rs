//! The fixtures of `fixtures/` replayed through the pipeline and checked against their
//! recorded ground truth: the pose estimator on every frame against the peg's true
//! footprint, and the loop's state estimates (φ, d) against the states of the true pose.
//!
//! The references are independent of the estimators: the true centre of pressure is the
//! centroid (shoelace formula) of the peg's outline clipped to the pad, the true φ and d
//! come from the true contact and the true pure translation line through the path of the
//! recorded plan step. Tolerances are stated at each assertion, with the figures measured
//! on the fixtures as committed.

use reorient::estimate::{Observation, PathReference, path_state};
use reorient::geometry::wrap_angle;
use reorient::geometry::{Vec2, clip_to_box, twice_signed_area};
use reorient::record::reprocess::{path_of_step, peg_from_session, reprocess};
use reorient::record::{Session, read_session};
use reorient::tactile::{ContactImage, PAD_SIZE_MM, PoseConfig, PoseEstimator};
use reorient::telemetry::StopReason;
use reorient::telemetry::Telemetry;
use reorient::telemetry::records::{CycleRecord, PlanRecord, TruthRecord, pose_of_array};
use reorient::world::SlidingBody;

fn fixture(name: &str) -> Session {
    let path = format!("{}/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    let session = read_session(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(session.truncation.is_none(), "{name} is complete");
    session
}

/// The truth record at exactly `t` (the world's pose when the frame was rendered and the
/// contact read: the truth of the end of the previous cycle).
fn truth_at(session: &Session, t: f64) -> Option<&TruthRecord> {
    session.records.iter().find_map(|r| match r {
        Telemetry::Truth(x) if x.t == t => Some(x),
        _ => None,
    })
}

/// The centroid of the outline clipped to the pad: the centre of pressure of a uniform
/// grip over the footprint.
fn true_centre_of_pressure(outline: &[[f64; 2]]) -> Vec2 {
    let poly: Vec<Vec2> = outline.iter().map(|p| Vec2::new(p[0], p[1])).collect();
    let piece = clip_to_box(&poly, 0.0, PAD_SIZE_MM, 0.0, PAD_SIZE_MM);
    let a2 = twice_signed_area(&piece);
    let n = piece.len();
    let mut c = Vec2::zeros();
    for k in 0..n {
        let (p, q) = (piece[k], piece[(k + 1) % n]);
        let cross = p.x * q.y - q.x * p.y;
        c += (p + q) * cross;
    }
    c / (3.0 * a2)
}

/// Largest errors of the pose estimator over the frames that have a truth record:
/// centre of pressure (mm), axis angle (deg, modulo 180°), and how many frames.
fn pose_errors(session: &Session) -> (f64, f64, usize) {
    let mut estimator = PoseEstimator::new(PoseConfig::default());
    let (mut centre, mut angle, mut n) = (0.0f64, 0.0f64, 0);
    for r in &session.records {
        let Telemetry::Frame(frame) = r else { continue };
        let image = ContactImage::from_bits(frame.bits.iter().map(|&b| b == 1).collect()).unwrap();
        let estimate = estimator.estimate(&image);
        let Some(truth) = truth_at(session, frame.t) else {
            continue;
        };
        let pose = estimate.unwrap_or_else(|e| panic!("frame {}: {e}", frame.seq));
        let cop = true_centre_of_pressure(&truth.outline);
        centre = centre.max((pose.centre_of_pressure - cop).norm());
        let da = 0.5 * wrap_angle(2.0 * (pose.axis_angle - truth.pose[2]));
        angle = angle.max(da.abs().to_degrees());
        n += 1;
    }
    (centre, angle, n)
}

/// Largest |φ − φ_true| (deg) and |d − d_true| (mm) over the cycles, given the path and the
/// true heading of each cycle.
fn state_errors(
    session: &Session,
    path: impl Fn(&CycleRecord, &PlanRecord) -> PathReference,
    true_heading: impl Fn(&TruthRecord) -> f64,
) -> (f64, f64, usize) {
    let mut plan = None;
    let (mut phi, mut d, mut n) = (0.0f64, 0.0f64, 0);
    for r in &session.records {
        match r {
            Telemetry::Plan(p) => plan = Some(p),
            Telemetry::Cycle(c) => {
                let (Some(p), Some(truth)) = (plan, truth_at(session, c.t)) else {
                    continue;
                };
                let state = path_state(
                    &path(c, p),
                    &Observation {
                        contact: Vec2::new(truth.tip[0], truth.tip[1]),
                        heading: true_heading(truth),
                        heading_age: 0.0,
                        heading_rate: 0.0,
                    },
                );
                phi = phi.max(wrap_angle(c.phi - state.phi).abs().to_degrees());
                d = d.max((c.d - state.d).abs());
                n += 1;
            }
            _ => {}
        }
    }
    (phi, d, n)
}

fn stop_of(session: &Session) -> Option<&StopReason> {
    session.records.iter().find_map(|r| match r {
        Telemetry::Stopped(s) => Some(&s.reason),
        _ => None,
    })
}

fn check_peg_run(name: &str) -> (f64, f64, f64, f64) {
    let session = fixture(name);
    let (centre, angle, frames) = pose_errors(&session);
    let peg = peg_from_session(&session).expect("the peg in the config metadata");
    let (phi, d, cycles) = state_errors(
        &session,
        |c, p| path_of_step(&p.steps[c.segment], peg.contact_local()).expect("a path"),
        |t| {
            peg.ptl_heading(&pose_of_array(t.pose))
                .expect("the peg on the pad")
        },
    );
    eprintln!(
        "{name}: {frames} frames, centre of pressure within {centre:.3} mm, axis within {angle:.3}°; \
         {cycles} cycles, φ within {phi:.3}°, d within {d:.3} mm"
    );
    assert!(
        frames > 50 && cycles > 50,
        "{frames} frames, {cycles} cycles"
    );
    assert!(matches!(
        stop_of(&session),
        Some(StopReason::TargetReached { .. })
    ));
    // Everything the loop recorded is what the pipeline computes from its frames.
    let report = reprocess(&session);
    assert!(
        report.differences.is_empty(),
        "{:?}",
        &report.differences[..1]
    );
    assert_eq!(report.cycles_compared as usize, cycles + 1);
    (centre, angle, phi, d)
}

#[test]
fn peg_straight_push_poses_and_states_match_the_truth() {
    let (centre, angle, phi, d) = check_peg_run("peg-straight.mcap");
    // Tolerances: centre of pressure 0.5 mm (0.4 taxel pitch), axis 1.5°, φ 1.5°, d 0.5 mm.
    assert!(centre < 0.5 && angle < 1.5, "{centre} mm, {angle}°");
    assert!(phi < 1.5 && d < 0.5, "φ {phi}°, d {d} mm");
}

#[test]
fn peg_arc_poses_and_states_match_the_truth() {
    let (centre, angle, phi, d) = check_peg_run("peg-arc.mcap");
    assert!(centre < 0.5 && angle < 1.5, "{centre} mm, {angle}°");
    assert!(phi < 1.5 && d < 0.5, "φ {phi}°, d {d} mm");
}

#[test]
fn peg_3step_records_that_the_planner_found_no_plan() {
    let session = fixture("peg-3step.mcap");
    assert!(
        matches!(stop_of(&session), Some(StopReason::NoPlan { message }) if message.contains("peg 3-step")),
        "{:?}",
        stop_of(&session)
    );
    // The frame it saw before giving up is still a good image of the peg.
    let (centre, angle, _) = pose_errors(&session);
    assert!(centre < 0.5 && angle < 1.5, "{centre} mm, {angle}°");
}

/// The table's path from the `config` metadata, and the true heading of the pure
/// translation line: the block's diagonal through the pushed corner (uniform pressure).
fn check_table_run(name: &str) -> (f64, f64, usize) {
    let session = fixture(name);
    let config = session.metadata.json("config").expect("config");
    let rho = config["path"]["rho_mm"].as_f64();
    let path = match rho {
        None => PathReference::Line {
            origin: Vec2::zeros(),
            direction: Vec2::new(1.0, 0.0),
            length: f64::INFINITY,
        },
        Some(rho) => PathReference::Arc {
            centre: Vec2::new(0.0, -rho),
            rho,
            start_angle: std::f64::consts::FRAC_PI_2,
            sweep: -std::f64::consts::TAU,
        },
    };
    let (phi, d, n) = state_errors(
        &session,
        |_, _| path,
        |t| t.pose[2] + std::f64::consts::FRAC_PI_4,
    );
    eprintln!("{name}: {n} cycles, φ within {phi:.4}°, d within {d:.4} mm");
    assert_eq!(n, 400);
    (phi, d, n)
}

#[test]
fn table_line_states_match_the_truth() {
    let (phi, d, _) = check_table_run("table-line.mcap");
    // The encoders' quantisation (measured: φ 0.0000°, d 0.073 mm on the testbed's
    // 250 mm link, whose revolute count is 2.5 times as long at the tip as the former
    // 100 mm link's, which measured 0.029 mm): φ within 0.05°, d within 0.1 mm.
    assert!(phi < 0.05 && d < 0.1, "φ {phi}°, d {d} mm");
}

#[test]
fn table_curve_states_match_the_truth() {
    let (phi, d, _) = check_table_run("table-curve.mcap");
    // Measured: φ 0.014°, d 0.070 mm (the 250 mm link, as above).
    assert!(phi < 0.05 && d < 0.1, "φ {phi}°, d {d} mm");
}

#[test]
fn creep_hold_grows_the_contact_while_the_pose_stays() {
    let session = fixture("creep-hold.mcap");
    let (centre, angle, frames) = pose_errors(&session);
    let frames_on: Vec<(usize, f64)> = session
        .records
        .iter()
        .filter_map(|r| match r {
            Telemetry::Frame(f) => {
                let raw = f.raw.as_ref().expect("raw frames");
                let mean = raw.iter().map(|&v| f64::from(v)).sum::<f64>() / raw.len() as f64;
                Some((f.bits.iter().filter(|&&b| b == 1).count(), mean))
            }
            _ => None,
        })
        .collect();
    let (first, last) = (frames_on[0], frames_on[frames_on.len() - 1]);
    eprintln!(
        "creep hold: {frames} frames, centre within {centre:.3} mm, axis within {angle:.3}°; \
         taxels on {} → {}, mean level {:.2} → {:.2}",
        first.0, last.0, first.1, last.1
    );
    assert_eq!(frames, 240);
    assert!(centre < 0.5 && angle < 1.5, "{centre} mm, {angle}°");
    // Creep: under a constant load the levels rise (the log-time law of appendix 2.2).
    assert!(last.1 > 1.2 * first.1, "{first:?} → {last:?}");
    assert!(last.0 >= first.0);
}
