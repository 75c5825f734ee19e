//! The in-grasp campaign of issue 16: targets drawn with no filter (`plan::targets`: the
//! rotation uniform in ±30°, the centre uniform within 5 mm of the start), the tactile loop
//! with the array model's default noise and creep (`SimConfig::default()`), the default
//! sequencer (multi-push, a pusher at each end). For each seed: whether the planner calls
//! the target reachable from the true start (robust plan), and how the run ended. Prints
//! one line per run, every miss with its reason, and the table of docs/runtime.md.
//!
//! `cargo run --release --example peg_campaign -- [TARGETS] [FIRST_SEED] [tactile|ideal]
//! [TOL_MM,TOL_DEG]` (200 from 1, tactile, 1 mm and 1°). With `ideal` the loop sees the
//! world's true pose: what the planner and the push law do alone, without the estimator's
//! error. The tolerances are the supervisor's; the sequencer stops 10 % inside them, as
//! the default scenario's do.

use reorient::plan::sequencer::multi_push_plan;
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::{Scenario, Sensing, seeded_target};
use reorient::scan::sim::SimConfig;
use reorient::world::peg::PegEnd;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[(v.len() - 1) / 2]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: u64 = args.next().map_or(200, |s| s.parse().expect("TARGETS"));
    let first: u64 = args.next().map_or(1, |s| s.parse().expect("FIRST_SEED"));
    let ideal = match args.next().as_deref() {
        None | Some("tactile") => false,
        Some("ideal") => true,
        Some(other) => panic!("sensing: tactile or ideal, not {other}"),
    };
    let tolerance: Option<(f64, f64)> = args.next().map(|s| {
        let (a, b) = s.split_once(',').expect("TOL_MM,TOL_DEG");
        (a.parse().expect("TOL_MM"), b.parse().expect("TOL_DEG"))
    });
    let mut base = Scenario {
        sensing: Sensing::Tactile(SimConfig::default()),
        ..Scenario::default()
    };
    if let Some((mm, deg)) = tolerance {
        base.supervisor.position_tolerance_mm = mm;
        base.supervisor.angle_tolerance_deg = deg;
        base.reorient.position_tolerance = 0.9 * mm;
        base.reorient.angle_tolerance = (0.9 * deg).to_radians();
    }
    let start = base.start;
    let (mut reached, mut plannable, mut plannable_reached) = (0, 0, 0);
    let (mut pos, mut ang, mut dur) = (Vec::new(), Vec::new(), Vec::new());
    let mut misses = Vec::new();
    // The worst final error over the targets the planner calls reachable (mm, °).
    let (mut worst_pos, mut worst_ang) = (0.0f64, 0.0f64);
    for seed in first..first + n {
        let target = seeded_target(seed, &base).expect("a target in the range");
        let reachable = multi_push_plan(
            &base.reorient,
            &base.peg,
            &start,
            &target,
            PegEnd::Minus,
            true,
        )
        .is_ok();
        let config = Scenario {
            target,
            sensing: if ideal {
                Sensing::Ideal
            } else {
                Sensing::Tactile(SimConfig::seeded(seed))
            },
            ..base.clone()
        };
        let s = PegSim::new(config).expect("a simulation").run();
        let e = s.final_error.x_mm.hypot(s.final_error.y_mm);
        let line = format!(
            "seed {seed:3} target ({:+5.2}, {:+5.2}) mm {:+6.2}° planner: {:<11} {} err {:.2} mm {:+.2}° in {:.1} s: {}",
            target.position.x - start.position.x,
            target.position.y - start.position.y,
            target.angle.to_degrees(),
            if reachable {
                "reachable"
            } else {
                "unreachable"
            },
            if s.reached { "reached" } else { "stopped" },
            e,
            s.final_error.angle_deg,
            s.duration_s,
            s.stop_reason
        );
        println!("{line}");
        plannable += usize::from(reachable);
        if s.reached {
            reached += 1;
            plannable_reached += usize::from(reachable);
            pos.push(e);
            ang.push(s.final_error.angle_deg.abs());
            dur.push(s.duration_s);
            if reachable {
                worst_pos = worst_pos.max(e);
                worst_ang = worst_ang.max(s.final_error.angle_deg.abs());
            }
        } else {
            misses.push(line);
        }
    }
    println!("\nmisses ({}):", misses.len());
    for m in &misses {
        println!("  {m}");
    }
    println!(
        "\n| targets | reached | planner: reachable | of those reached | median error (mm / °) | median time (s) |"
    );
    println!("|---|---|---|---|---|---|");
    println!(
        "| {n} | {reached} ({:.1} %) | {plannable} | {plannable_reached} ({:.1} %) | {:.2} / {:.2} | {:.1} |",
        100.0 * reached as f64 / n as f64,
        100.0 * plannable_reached as f64 / plannable.max(1) as f64,
        median(&mut pos),
        median(&mut ang),
        median(&mut dur),
    );
    println!(
        "sensing {}: worst final error of the reached planner-reachable targets {worst_pos:.3} mm, {worst_ang:.3}°",
        if ideal { "ideal" } else { "tactile" }
    );
}
