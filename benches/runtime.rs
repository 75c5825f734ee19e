//! The closed loop on the virtual clock: one whole simulated reorientation of the in-grasp
//! peg, sensed ideally and through the tactile path (array model → scanner → pose
//! estimator), and a 30 s table experiment. Divide each run's simulated duration (printed
//! once) by the measured time for how many times faster than real time the loop runs.

use criterion::{Criterion, criterion_group, criterion_main};
use reorient::geometry::Pose;
use reorient::plan::Strategy;
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::runtime::table_sim::{TableSimConfig, run_table_experiment};
use reorient::scan::sim::SimConfig;
use std::hint::black_box;

fn axial_push(sensing: Sensing) -> Scenario {
    let mut config = Scenario {
        sensing,
        ..Scenario::default()
    };
    config.reorient.strategy = Strategy::OneStep;
    config.target = Pose::new(config.start.position.x + 6.0, config.start.position.y, 0.0);
    config
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("closed_loop");
    group.sample_size(10);
    for (name, sensing) in [
        ("peg_axial_push_ideal", Sensing::Ideal),
        (
            "peg_axial_push_tactile",
            Sensing::Tactile(SimConfig::seeded(7)),
        ),
    ] {
        let config = axial_push(sensing);
        let summary = PegSim::new(config.clone()).map(|mut s| s.run());
        if let Ok(s) = &summary {
            eprintln!(
                "{name}: {:.3} s simulated, reached {}",
                s.duration_s, s.reached
            );
        }
        group.bench_function(name, |b| {
            b.iter(|| PegSim::new(black_box(config.clone())).map(|mut s| s.run()))
        });
    }
    let table = TableSimConfig::default();
    eprintln!("table_line_exp1: {:.1} s simulated", table.duration);
    group.bench_function("table_line_exp1", |b| {
        b.iter(|| run_table_experiment(black_box(&table)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
