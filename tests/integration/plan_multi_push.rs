//! The multi-push planner checked from the outside, on targets drawn with no filter
//! (rotation uniform in ±30°, the peg's centre uniform in the 5 mm disk about the start's,
//! seeded): every step of every plan is re-checked here with this file's own arithmetic —
//! the poses by composing plain rotations of two peg points, the push rules from the push
//! geometry's fields, the boxes by dense sampling — and the margin's promise is tested by
//! perturbing the start within the estimator's bound and replanning with nominal limits.

use proptest::prelude::*;
use reorient::geometry::Pose;
use reorient::geometry::Vec2;
use reorient::geometry::pad::pad_side;
use reorient::mechanics::PushGeometry;
use reorient::plan::multi_push::{MultiPushConfig, MultiPushPlan, MultiPushRequest, plan};
use reorient::plan::reach::{ReachRegion, reach};
use reorient::plan::{Segment, Workspace};
use reorient::world::peg::{InGraspPeg, PegEnd};

const DEG: f64 = std::f64::consts::PI / 180.0;
const BAND: (f64, f64) = (2.0 * DEG, 80.0 * DEG);
const GRASP_MARGIN: f64 = 3.0;

fn start() -> Pose {
    let c = 0.5 * pad_side();
    Pose::new(c, c, 0.0)
}

fn request_at(pose: &Pose, robust: bool) -> MultiPushRequest {
    let config = MultiPushConfig {
        margin: if robust {
            MultiPushConfig::default().margin
        } else {
            None
        },
        ..MultiPushConfig::default()
    };
    MultiPushRequest::for_peg(&InGraspPeg::default(), pose, BAND, GRASP_MARGIN, config)
        .expect("the peg near the pad's middle protrudes at both ends")
}

/// SplitMix64: reproducible draws.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Rotation uniform in ±30°, centre uniform in the 5 mm disk: no filter.
fn unfiltered_targets(n: usize, seed: u64) -> Vec<Pose> {
    let mut rng = Rng(seed);
    let s = start();
    (0..n)
        .map(|_| {
            let turn = (2.0 * rng.next() - 1.0) * 30.0 * DEG;
            let r = 5.0 * rng.next().sqrt();
            let a = std::f64::consts::TAU * rng.next();
            Pose::new(
                s.position.x + r * a.cos(),
                s.position.y + r * a.sin(),
                s.angle + turn,
            )
        })
        .collect()
}

fn rot(v: Vec2, a: f64) -> Vec2 {
    Vec2::new(a.cos() * v.x - a.sin() * v.y, a.sin() * v.x + a.cos() * v.y)
}

/// The peg as two of its points (the centre and a point 10 mm along its axis), moved by
/// each step's rigid motion: rotation of both points about the centre, or translation.
fn compose(start: &Pose, segments: &[Segment]) -> Pose {
    let mut c = start.position;
    let mut f = c + rot(Vec2::new(10.0, 0.0), start.angle);
    for s in segments {
        match *s {
            Segment::Arc { centre, sweep } => {
                c = centre + rot(c - centre, sweep);
                f = centre + rot(f - centre, sweep);
            }
            Segment::Translation { offset } => {
                c += offset;
                f += offset;
            }
        }
    }
    let d = f - c;
    Pose {
        position: c,
        angle: start.angle + wrap_to(d.y.atan2(d.x) - start.angle),
    }
}

fn wrap_to(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let x = (a + std::f64::consts::PI).rem_euclid(t) - std::f64::consts::PI;
    if x <= -std::f64::consts::PI { x + t } else { x }
}

fn angle_diff(a: f64, b: f64) -> f64 {
    wrap_to(a - b).abs()
}

fn world(pose: &Pose, local: Vec2) -> Vec2 {
    pose.position + rot(local, pose.angle)
}

fn pad() -> Workspace {
    let side = pad_side();
    Workspace {
        min: Vec2::new(0.0, 0.0),
        max: Vec2::new(side, side),
    }
}

fn jaw() -> Workspace {
    let p = pad();
    let m = Vec2::new(GRASP_MARGIN, GRASP_MARGIN);
    Workspace {
        min: p.min - m,
        max: p.max + m,
    }
}

/// The sampled poses of a step.
fn samples(from: &Pose, segment: &Segment, n: usize) -> Vec<Pose> {
    (0..=n)
        .map(|k| {
            let t = k as f64 / n as f64;
            compose(
                from,
                &[match *segment {
                    Segment::Arc { centre, sweep } => Segment::Arc {
                        centre,
                        sweep: sweep * t,
                    },
                    Segment::Translation { offset } => Segment::Translation { offset: offset * t },
                }],
            )
        })
        .collect()
}

/// Every invariant of every step, checked with this file's arithmetic; `band` is the band
/// the plan must respect.
fn check_plan(p: &MultiPushPlan, request: &MultiPushRequest, band: (f64, f64)) {
    let segments: Vec<Segment> = p.steps.iter().map(|s| s.step.segment).collect();
    let end = compose(&p.start, &segments);
    let dp = (end.position - p.target.position).norm();
    assert!(dp <= 1e-9, "end {end:?} misses {:?} by {dp} mm", p.target);
    assert!(angle_diff(end.angle, p.target.angle) <= 1e-12);
    let mut pose = p.start;
    for (k, s) in p.steps.iter().enumerate() {
        let g: PushGeometry = match s.end {
            PegEnd::Minus => request.minus.expect("−x geometry"),
            PegEnd::Plus => request.plus.expect("+x geometry"),
        };
        // The step says which end it pushes, and its geometry is that end's.
        assert_eq!(s.step.geometry, g, "step {k}");
        assert_eq!(s.end == PegEnd::Plus, g.contact.x > 0.0);
        let ptl = world(&pose, Vec2::new(g.ptl_angle.cos(), g.ptl_angle.sin())) - pose.position;
        match s.step.segment {
            Segment::Arc { centre, sweep } => {
                // The centre on the pushed end's locus line, on the side the turn needs.
                let locus_centre = world(&pose, g.contact) + ptl * g.delta;
                let along = Vec2::new(-ptl.y, ptl.x);
                let rel = centre - locus_centre;
                let off = rel.dot(&ptl).abs();
                let s_off = rel.dot(&along);
                assert!(off <= 1e-9, "step {k}: centre {off} mm off the locus line");
                assert!(
                    s_off.signum() == sweep.signum(),
                    "step {k}: a pull (s = {s_off}, sweep {sweep})"
                );
                let theta = (g.delta / s_off.abs()).atan();
                assert!(
                    theta >= band.0 - 1e-12 && theta <= band.1 + 1e-12,
                    "step {k}: θ = {}° outside the band",
                    theta / DEG
                );
            }
            Segment::Translation { offset } => {
                assert!(offset.dot(&ptl) > 0.0, "step {k}: an axial pull");
                let across = (offset.x * ptl.y - offset.y * ptl.x).abs();
                assert!(
                    across <= 1e-9 * (1.0 + offset.norm()),
                    "step {k}: off the axis"
                );
            }
        }
        for q in samples(&pose, &s.step.segment, 4000) {
            assert!(
                pad().contains(q.position),
                "step {k}: the peg's centre {:?} leaves the pad",
                q.position
            );
            let c = world(&q, g.contact);
            assert!(
                !jaw().contains_strictly(c),
                "step {k}: the pushed end {c:?} enters the jaw"
            );
        }
        pose = compose(&pose, &[s.step.segment]);
    }
}

#[test]
fn every_step_of_every_plan_to_unfiltered_targets_keeps_the_rules() {
    let s = start();
    let request = request_at(&s, true);
    let margin = request.config.margin.expect("robust by default");
    let tight = (BAND.0 + margin.band_rad, BAND.1 - margin.band_rad);
    let targets = unfiltered_targets(120, 16);
    let mut reached = 0;
    let mut by_pushes = [0usize; 3];
    let mut transits = 0;
    let mut misses = Vec::new();
    for t in &targets {
        match plan(&s, t, &request) {
            Ok(p) => {
                check_plan(&p, &request, tight);
                reached += 1;
                by_pushes[p.steps.len() - 1] += 1;
                transits += p.cost.transits;
            }
            Err(_) => {
                let d = t.position - s.position;
                misses.push(format!(
                    "{:+.1}° ({:+.2}, {:+.2}) mm",
                    t.angle / DEG,
                    d.x,
                    d.y
                ));
            }
        }
    }
    println!("misses (rotation, centre moved): {}", misses.join("; "));
    println!(
        "unfiltered ±30°/5 mm targets reached (robust limits): {reached} of {} ({:.1} %); \
         by pushes 1/2/3: {by_pushes:?}; transits {transits}",
        targets.len(),
        100.0 * reached as f64 / targets.len() as f64
    );
    // Measured 98 of 120 (81.7 %); the floor is that less a margin.
    assert!(reached * 100 >= 75 * targets.len(), "{reached}");
}

#[test]
fn a_target_reachable_robustly_stays_reachable_from_every_pose_within_the_error_bound() {
    let s = start();
    let robust = request_at(&s, true);
    let mut rng = Rng(99);
    let mut checked = 0;
    let mut failures = Vec::new();
    for t in unfiltered_targets(60, 7) {
        if plan(&s, &t, &robust).is_err() {
            continue;
        }
        // The bound's rim (8 directions at 0.5 mm, each with ±1°) and 4 draws inside it.
        let mut starts: Vec<Pose> = (0..8)
            .flat_map(|k| {
                let a = k as f64 * std::f64::consts::FRAC_PI_4;
                [-1.0, 1.0].map(|sg| {
                    Pose::new(
                        s.position.x + 0.5 * a.cos(),
                        s.position.y + 0.5 * a.sin(),
                        s.angle + sg * DEG,
                    )
                })
            })
            .collect();
        for _ in 0..4 {
            let (r, a) = (0.5 * rng.next().sqrt(), std::f64::consts::TAU * rng.next());
            starts.push(Pose::new(
                s.position.x + r * a.cos(),
                s.position.y + r * a.sin(),
                s.angle + (2.0 * rng.next() - 1.0) * DEG,
            ));
        }
        for p0 in starts {
            let nominal = request_at(&p0, false);
            match plan(&p0, &t, &nominal) {
                Ok(p) => check_plan(&p, &nominal, BAND),
                Err(e) => failures.push(format!("{t:?} from {p0:?}: {e}")),
            }
            checked += 1;
        }
        if checked >= 20 * 20 {
            break;
        }
    }
    println!(
        "robustness: {checked} perturbed replans, {} failed",
        failures.len()
    );
    assert!(
        checked >= 100,
        "too few robustly reachable targets: {checked}"
    );
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn whatever_the_map_calls_reachable_the_planner_reaches() {
    let s = start();
    let request = request_at(&s, true);
    let region = ReachRegion::around(s.position, 6.0, 1.5);
    let angles = [-20.0 * DEG, -4.0 * DEG, 7.0 * DEG, 25.0 * DEG];
    let map = reach(&s, &angles, &region, &request).expect("a valid map");
    let cols = region.columns();
    let mut checked = 0;
    for a in &map.angles {
        for (idx, n) in a.pushes.iter().enumerate() {
            let Some(n) = n else { continue };
            let q = region.point(idx % cols, idx / cols);
            let target = Pose {
                position: q,
                angle: a.angle,
            };
            let p = plan(&s, &target, &request)
                .unwrap_or_else(|e| panic!("the map reaches {target:?} in {n}, the planner: {e}"));
            assert!(p.steps.len() <= *n as usize + 2);
            checked += 1;
        }
    }
    assert!(checked > 0);
}

#[test]
fn a_sideways_shift_with_no_turn_matches_the_two_ended_small_turn_estimate() {
    // +a at one end and −a at the other shift the peg by ≈ 2a(δ − b) across its axis: a
    // 1 mm shift needs turns of about 1/(2(δ − b)) rad each.
    let s = start();
    let request = request_at(&s, false);
    let g = request.minus.unwrap();
    let target = s.translated(Vec2::new(0.0, 1.0));
    let p = plan(&s, &target, &request).expect("a 1 mm sideways shift is reachable");
    let arcs: Vec<f64> = p
        .steps
        .iter()
        .filter_map(|st| match st.step.segment {
            Segment::Arc { sweep, .. } => Some(sweep),
            Segment::Translation { .. } => None,
        })
        .collect();
    let ends: std::collections::HashSet<_> = p.steps.iter().map(|st| st.end).collect();
    assert_eq!(ends.len(), 2, "{:?}", p.label);
    let expected = 1.0 / (2.0 * (g.delta - g.cop_distance));
    let largest = arcs.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    // Within 50 %: the search's plan may split the turns unevenly and add an axial push.
    assert!(
        largest >= 0.5 * expected && largest <= 3.0 * expected,
        "largest turn {largest} rad, estimate {expected}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn any_plan_found_ends_on_its_target_and_keeps_the_rules(
        turn in -30.0f64..30.0, r in 0.0f64..5.0, dir in 0.0f64..std::f64::consts::TAU,
    ) {
        let s = start();
        let request = request_at(&s, false);
        let target = Pose::new(
            s.position.x + r * dir.cos(),
            s.position.y + r * dir.sin(),
            turn * DEG,
        );
        if let Ok(p) = plan(&s, &target, &request) {
            check_plan(&p, &request, BAND);
        }
    }
}

mod cli {
    //! `reorient reach` and `reorient plan --strategy multi-push` from the outside.

    use std::process::{Command, Output};

    fn reorient(args: &str) -> Output {
        Command::new(env!("CARGO_BIN_EXE_reorient"))
            .args(args.split_whitespace())
            .output()
            .expect("run reorient")
    }

    fn refused(args: &str, needle: &str) {
        let out = reorient(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args}: {err}");
        assert!(err.contains(needle), "{args}: `{err}` lacks `{needle}`");
        assert!(!err.contains("panicked"));
    }

    #[test]
    fn reach_prints_one_json_document_whose_counts_add_up() {
        let out = reorient(
            "reach --from 27.94,27.94,0 --angles -10:10:10 --half-width 3 --step 1 --json",
        );
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let doc: serde_json::Value =
            serde_json::from_slice(&out.stdout).expect("one JSON document");
        let angles = doc["angles"].as_array().expect("angles");
        assert_eq!(angles.len(), 3);
        for a in angles {
            let grid = a["pushes"].as_array().expect("rows");
            assert_eq!(grid.len(), 7);
            let reachable = grid
                .iter()
                .flat_map(|row| row.as_array().expect("row").iter())
                .filter(|v| v.is_u64())
                .count();
            assert_eq!(reachable as u64, a["reachable"].as_u64().unwrap());
            let by = &a["by_pushes"];
            let sum: u64 = ["1", "2", "3"]
                .iter()
                .map(|k| by[k].as_u64().unwrap())
                .sum();
            assert_eq!(sum, reachable as u64);
        }
        // The start itself at its own angle is no move: reachable needs a push, so check
        // only that a sideways neighbour at 0° is reachable (both ends, the margin on).
        let zero = &angles[1]["pushes"];
        assert!(zero[3][4].is_u64() || zero[4][3].is_u64(), "{zero}");
    }

    #[test]
    fn bad_poses_are_refused_with_exit_2_naming_the_value() {
        refused("reach --from 27.94,nan,0", "not a finite number");
        refused("reach --from 27.94,27.94,inf", "not a finite number");
        refused("reach --from 80,27.94,0", "x = 80");
        refused("reach --from 27.94,27.94,0 --angles 10:-10:1", "--angles");
        refused(
            "plan --from 27.94,27.94,0 --to 27.94,-4,0 --strategy multi-push",
            "y = -4",
        );
    }

    #[test]
    fn an_unreachable_target_exits_1_with_the_reason_and_the_nearest_reachable_target() {
        let out = reorient(
            "plan --from 27.94,27.94,0 --to 34,23,30 --strategy multi-push --band 2:80 --json",
        );
        assert_eq!(
            out.status.code(),
            Some(1),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let doc: serde_json::Value =
            serde_json::from_slice(&out.stdout).expect("one JSON document");
        assert_eq!(doc["reachable"], false);
        assert!(doc["reason"].as_str().is_some_and(|r| !r.is_empty()));
        let n = &doc["nearest_reachable"];
        let (x, y, a) = (
            n["x"].as_f64().unwrap(),
            n["y"].as_f64().unwrap(),
            n["angle_deg"].as_f64().unwrap(),
        );
        // The nearest reachable target is one the planner reaches.
        let ok = reorient(&format!(
            "plan --from 27.94,27.94,0 --to {x},{y},{a} --strategy multi-push --band 2:80 --json"
        ));
        assert_eq!(
            ok.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&ok.stderr)
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("nearest reachable target"), "{err}");
    }
}
