//! The reachable share of the ±10 mm square of target centres per target angle, from the
//! centred peg, robust (0.5 mm, 1° margin) and nominal, and the share of unfiltered
//! ±30°/5 mm targets the planner reaches, split by |rotation|: the figures of
//! docs/planning.md.
//!
//!   cargo run --release --example reach_map

use reorient::geometry::Pose;
use reorient::geometry::pad::pad_side;
use reorient::plan::multi_push::{MultiPushConfig, MultiPushRequest, plan};
use reorient::plan::reach::{ReachRegion, reach};
use reorient::world::peg::InGraspPeg;

const DEG: f64 = std::f64::consts::PI / 180.0;

/// SplitMix64 (the same draw as tests/plan_multi_push.rs).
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

fn main() {
    let peg = InGraspPeg::default();
    let side = pad_side();
    let start = Pose::new(0.5 * side, 0.5 * side, 0.0);
    let band = (2.0 * DEG, 80.0 * DEG);
    let request = |robust: bool| {
        let config = MultiPushConfig {
            margin: if robust {
                MultiPushConfig::default().margin
            } else {
                None
            },
            ..MultiPushConfig::default()
        };
        MultiPushRequest::for_peg(&peg, &start, band, 3.0, config).expect("both ends protrude")
    };
    let (robust, nominal) = (request(true), request(false));
    // The mechanics behind the map (docs/planning.md).
    let g = robust.minus.expect("−x geometry");
    let margin = robust.config.margin.expect("robust by default");
    let lever = g.contact.norm();
    let grow = margin.position_mm + margin.angle_rad * lever;
    println!(
        "δ = {:.3} mm, b = {:.3} mm, δ − b = {:.3} mm; a 5 mm sideways shift needs the ends' \
         turns to differ by {:.1}°; one transit {:.2} s; the robust jaw is {:.3} mm wider",
        g.delta,
        g.cop_distance,
        g.delta - g.cop_distance,
        (5.0 / (g.delta - g.cop_distance)).to_degrees(),
        robust.transit_time().unwrap_or(f64::NAN),
        grow
    );
    println!("axial room of each end from the start's centre (robust jaw):");
    for deg in [0.0f64, 10.0, 20.0, 25.0, 30.0] {
        let reach_x = lever * deg.to_radians().cos();
        let minus = reach_x - 3.0 - grow - start.position.x;
        let plus = start.position.x + reach_x - (side + 3.0 + grow);
        println!("  at {deg:>4.0}°: −x end {minus:.2} mm, +x end {plus:.2} mm");
    }
    let angles: Vec<f64> = (-30..=30).step_by(2).map(|k| f64::from(k) * DEG).collect();
    let region = ReachRegion::around(start.position, 10.0, 0.5);
    let r = reach(&start, &angles, &region, &robust).expect("valid map");
    let n = reach(&start, &angles, &region, &nominal).expect("valid map");
    // The share of the 5 mm disk, the range the issue draws its targets from.
    let disk = |map: &reorient::plan::reach::ReachMap, k: usize| {
        let cols = region.columns();
        let (mut inside, mut reached) = (0, 0);
        for (idx, p) in map.angles[k].pushes.iter().enumerate() {
            let q = region.point(idx % cols, idx / cols);
            if (q - start.position).norm() <= 5.0 {
                inside += 1;
                reached += usize::from(p.is_some());
            }
        }
        100.0 * reached as f64 / inside as f64
    };
    println!("angle°  robust: square %  disk %   nominal: square %  disk %");
    for (k, angle) in angles.iter().enumerate() {
        println!(
            "{:>6.0}  {:>16.1}  {:>6.1}  {:>18.1}  {:>6.1}",
            angle / DEG,
            100.0 * r.angles[k].fraction(),
            disk(&r, k),
            100.0 * n.angles[k].fraction(),
            disk(&n, k)
        );
    }
    // Unfiltered targets: rotation uniform ±30°, centre uniform in the 5 mm disk.
    let mut rng = Rng(2026);
    let mut bins = [(0usize, 0usize, 0usize); 6];
    for _ in 0..400 {
        let turn = (2.0 * rng.next() - 1.0) * 30.0 * DEG;
        let rr = 5.0 * rng.next().sqrt();
        let a = std::f64::consts::TAU * rng.next();
        let target = Pose::new(
            start.position.x + rr * a.cos(),
            start.position.y + rr * a.sin(),
            turn,
        );
        let bin = ((turn.abs() / DEG) / 5.0).floor().min(5.0) as usize;
        bins[bin].0 += 1;
        bins[bin].1 += usize::from(plan(&start, &target, &robust).is_ok());
        bins[bin].2 += usize::from(plan(&start, &target, &nominal).is_ok());
    }
    println!("\nunfiltered targets (400, seed 2026): reached by |rotation|");
    println!("|rot|°    drawn  robust %  nominal %");
    let (mut t, mut rb, mut nm) = (0, 0, 0);
    for (k, (d, rob, nom)) in bins.iter().enumerate() {
        t += d;
        rb += rob;
        nm += nom;
        println!(
            "{:>2}-{:<2}  {:>7}  {:>8.1}  {:>9.1}",
            5 * k,
            5 * k + 5,
            d,
            100.0 * *rob as f64 / (*d).max(1) as f64,
            100.0 * *nom as f64 / (*d).max(1) as f64
        );
    }
    println!(
        "all    {:>7}  {:>8.1}  {:>9.1}",
        t,
        100.0 * rb as f64 / t as f64,
        100.0 * nm as f64 / t as f64
    );
}
