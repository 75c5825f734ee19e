//! The multi-push planner's speed against the budgets: one plan, with both ends'
//! push geometries computed at the start (budget 50 ms; the geometries alone are timed
//! too), and the reachability map over 41 target angles on the 0.5 mm grid of ±10 mm
//! (budget 5 s; one angle timed too, to read the per-angle cost). Report the ratio
//! median / budget, with the machine's load: there is no peer planner to race.

use criterion::{Criterion, criterion_group, criterion_main};
use reorient::geometry::Pose;
use reorient::geometry::pad::pad_side;
use reorient::plan::multi_push::{MultiPushConfig, MultiPushRequest, plan};
use reorient::plan::reach::{ReachRegion, reach};
use reorient::world::peg::InGraspPeg;
use std::hint::black_box;

const DEG: f64 = std::f64::consts::PI / 180.0;

fn bench(c: &mut Criterion) {
    let peg = InGraspPeg::default();
    let side = pad_side();
    let start = Pose::new(0.5 * side, 0.5 * side, 0.0);
    let band = (2.0 * DEG, 80.0 * DEG);
    let request = || {
        MultiPushRequest::for_peg(&peg, &start, band, 3.0, MultiPushConfig::default())
            .expect("both ends protrude")
    };
    let mut group = c.benchmark_group("plan");
    group.sample_size(10);
    group.bench_function("multi_push_request_geometry", |b| {
        b.iter(|| black_box(request()))
    });
    // A shift with a turn that the robust planner reaches with three pushes at both ends.
    let target = Pose::new(start.position.x + 1.0, start.position.y + 0.5, 5.0 * DEG);
    assert!(
        plan(&start, &target, &request()).is_ok(),
        "the benchmark's target is reachable"
    );
    group.bench_function("multi_push_one_plan_with_geometry", |b| {
        b.iter(|| black_box(plan(&start, &target, &request())))
    });
    // An unreachable target: every candidate is path-checked before the planner gives up.
    let far = Pose::new(start.position.x + 4.5, start.position.y - 4.0, 28.0 * DEG);
    group.bench_function("multi_push_one_plan_unreachable", |b| {
        b.iter(|| black_box(plan(&start, &far, &request())))
    });
    let angles: Vec<f64> = (-20..=20).map(|k| f64::from(k) * DEG).collect();
    let region = ReachRegion::around(start.position, 10.0, 0.5);
    let req = request();
    group.bench_function("reach_1_angle_20deg_0p5mm", |b| {
        b.iter(|| black_box(reach(&start, &[20.0 * DEG], &region, &req)))
    });
    group.bench_function("reach_41_angles_0p5mm", |b| {
        b.iter(|| black_box(reach(&start, &angles, &region, &req)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
