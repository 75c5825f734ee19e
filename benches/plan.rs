//! The multi-push planner's speed against the budgets: one plan, with both ends'
//! push geometries computed at the start (budget 50 ms), and the reachability map over 41
//! target angles on a 0.5 mm grid (budget 5 s). Report the ratio median / budget.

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
    // A sideways shift with a turn: both ends, two or three pushes.
    let target = Pose::new(start.position.x - 1.0, start.position.y + 1.5, 8.0 * DEG);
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
    group.bench_function("reach_41_angles_0p5mm", |b| {
        b.iter(|| black_box(reach(&start, &angles, &region, &req)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
