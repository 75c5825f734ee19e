//! The in-grasp campaign of issue 8: seeded targets (`runtime::targets::seeded_target`),
//! the tactile loop with noise and creep on (`SimConfig::default()`), each strategy on the
//! same targets; prints one line per run and a table per strategy (docs/runtime.md).
//!
//! `cargo run --release --example peg_campaign -- [TARGETS] [FIRST_SEED]`

use reorient::plan::Strategy;
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::seeded_target;
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::runtime::step::RunSummary;
use reorient::scan::sim::SimConfig;

fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let only_tangent = std::env::var("TANGENT_ONLY").is_ok();
    let n: u64 = args.next().map_or(20, |s| s.parse().expect("TARGETS"));
    let first: u64 = args.next().map_or(1, |s| s.parse().expect("FIRST_SEED"));
    let mut base = Scenario {
        sensing: Sensing::Tactile(SimConfig::default()),
        ..Scenario::default()
    };
    if let Ok(m) = std::env::var("GRASP_MARGIN") {
        base.reorient.grasp_margin = m.parse().expect("GRASP_MARGIN");
    }
    let targets: Vec<_> = (first..first + n)
        .map(|seed| (seed, seeded_target(seed, &base).expect("a target")))
        .collect();
    for strategy in [Strategy::Tangent, Strategy::Bisect, Strategy::Peg3] {
        if only_tangent && strategy != Strategy::Tangent {
            continue;
        }
        let mut runs: Vec<RunSummary> = Vec::new();
        for (seed, target) in &targets {
            let mut config = base.clone();
            config.reorient.strategy = strategy;
            config.target = *target;
            let s = PegSim::new(config).expect("a simulation").run();
            let start = base.start;
            println!(
                "{:<13} seed {seed:3} target ({:+5.2}, {:+5.2}) mm {:+6.2}°: {} err {:.2} mm {:+.2}° in {:.1} s, max θ {:.1}°: {}",
                strategy.name(),
                target.position.x - start.position.x,
                target.position.y - start.position.y,
                target.angle.to_degrees(),
                if s.reached { "reached" } else { "stopped" },
                s.final_error.x_mm.hypot(s.final_error.y_mm),
                s.final_error.angle_deg,
                s.duration_s,
                s.max_abs_theta_deg,
                s.stop_reason
            );
            runs.push(s);
        }
        let reached: Vec<&RunSummary> = runs.iter().filter(|s| s.reached).collect();
        let mut pos: Vec<f64> = reached
            .iter()
            .map(|s| s.final_error.x_mm.hypot(s.final_error.y_mm))
            .collect();
        let mut ang: Vec<f64> = reached
            .iter()
            .map(|s| s.final_error.angle_deg.abs())
            .collect();
        let mut dur: Vec<f64> = reached.iter().map(|s| s.duration_s).collect();
        println!(
            "| {} | {}/{} | {:.2} / {:.2} | {:.2} / {:.2} | {:.1} / {:.1} |",
            strategy.name(),
            reached.len(),
            runs.len(),
            quantile(&mut pos, 0.5),
            quantile(&mut pos, 1.0),
            quantile(&mut ang, 0.5),
            quantile(&mut ang, 1.0),
            quantile(&mut dur, 0.5),
            quantile(&mut dur, 1.0),
        );
    }
}
