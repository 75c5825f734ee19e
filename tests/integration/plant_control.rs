//! The plant and control library against the thesis's tables, closed forms and
//! brute-force references.

use nalgebra::Complex;
use proptest::prelude::*;
use reorient::control::analysis::{
    analyse_loop, closed_loop_matrix, eigenvalues, linear_system, sampled_closed_loop_poles,
    spectral_radius, zero_order_hold,
};
use reorient::control::placement::place_plant_poles;
use reorient::control::{AntiWindup, Gains, PushLaw, simulate_closed_loop};
use reorient::plant::{
    Dynamics, HeldInput, Plant, PlantState, StepConfig, Trajectory, advance_held, simulate,
};

/// The parameters that reproduce the printed poles (ARCHITECTURE.md); the printed tables
/// themselves are checked through the command line in `tests/cli_poles.rs`.
const V0: f64 = 10.0;
const DELTA: f64 = 35.0;

#[test]
fn analysis_reports_the_open_loop_and_ranks() {
    let plant = Plant::straight_line(V0, DELTA).unwrap();
    let report = analyse_loop(&plant, &Gains::from_slice(&[-10.0, -0.07]).unwrap()).unwrap();
    assert_eq!(report.order, 2);
    assert!(report.controllable && report.observable);
    assert!(
        report.open_loop.iter().all(|p| p.norm() == 0.0),
        "eq. 4.1: a double integrator"
    );
    // Closed form for eq. 4.5: s² − (V0 kφ/δ − V0 kd) s − V0² kd/δ.
    let (kphi, kd) = (-10.0, -0.07);
    let trace = V0 * kphi / DELTA - V0 * kd;
    let det = -V0 * V0 * kd / DELTA;
    let disc = (trace * trace - 4.0 * det).sqrt();
    let expected = [(trace - disc) / 2.0, (trace + disc) / 2.0];
    for (p, e) in report.closed_loop.iter().zip(expected) {
        assert!((p.re - e).abs() < 1e-12 && p.im == 0.0);
    }
}

fn random_poles(order: usize, rate: f64, seeds: &[f64; 6]) -> Vec<Complex<f64>> {
    // Well separated stable poles on the plant's own time scale r = V0/δ: a real pole and
    // either a complex pair or a second real. Far faster poles need gains of 10⁴ and more,
    // where the closed-loop matrix is so non-normal that its eigenvalues are only
    // computable to ~1e-7; a nearly repeated pole moves by √ε.
    let scaled = |u: f64, lo: f64, width: f64| rate * (lo + width * u);
    let mut poles = Vec::new();
    if seeds[5] < 0.5 {
        let (re, im) = (-scaled(seeds[0], 0.2, 2.8), scaled(seeds[1], 0.2, 1.8));
        poles.push(Complex::new(re, im));
        poles.push(Complex::new(re, -im));
    } else {
        poles.push(Complex::new(-scaled(seeds[0], 0.2, 2.8), 0.0));
        poles.push(Complex::new(-scaled(seeds[1], 3.5, 2.5), 0.0));
    }
    if order == 3 {
        poles.push(Complex::new(-scaled(seeds[2], 6.5, 2.5), 0.0));
    }
    poles
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn placement_round_trips(
        v0 in 2.0f64..50.0,
        delta in 10.0f64..100.0,
        rho in prop::option::of(50.0f64..1000.0),
        order in 2usize..=3,
        seeds in prop::array::uniform6(0.0f64..1.0),
    ) {
        let plant = match rho {
            Some(rho) => Plant::curvilinear(v0, delta, rho, [0.0, 0.0]).unwrap(),
            None => Plant::straight_line(v0, delta).unwrap(),
        };
        let requested = random_poles(order, v0 / delta, &seeds);
        let placed = place_plant_poles(&plant, &requested).unwrap();
        let scale = placed.bass_gura.abs().max().max(1.0);
        prop_assert!((&placed.bass_gura - &placed.ackermann).abs().max() <= 1e-9 * scale);
        let (a, b) = linear_system(&plant, order == 3);
        let achieved = eigenvalues(&closed_loop_matrix(&a, &b, &placed.bass_gura)).unwrap();
        for p in &requested {
            let nearest = achieved.iter().map(|q| (q - p).norm()).fold(f64::INFINITY, f64::min);
            prop_assert!(nearest <= 1e-9, "pole {p} came back {nearest:e} away in {achieved:?}");
        }
    }
}

// --- simulations -------------------------------------------------------------------------

fn line_run(gains: [f64; 3], dynamics: Dynamics, dt: f64, substeps: usize) -> Trajectory {
    let plant = Plant::straight_line(V0, DELTA).unwrap();
    let law = PushLaw::for_plant(&plant, Gains::from_slice(&gains).unwrap());
    let start = PlantState {
        phi: 20f64.to_radians(),
        d: 20.0,
        h: 0.0,
        s: 0.0,
    };
    let steps = StepConfig::new(30.0, dt, substeps).unwrap();
    simulate_closed_loop(&plant, dynamics, &law, start, &steps).unwrap()
}

#[test]
fn simulation_1_nonlinear_and_linear_agree_closely() {
    // Simulations 1 and 4: the thesis finds the linear model "closely resembles" the
    // nonlinear one even for φ and θ up to 20–30°. Measured here: max |Δφ| = 1.74°,
    // max |Δd| = 1.23 mm over 30 s from φ = 20°, d = 20 mm. Both bring d within 5% of d0
    // by 30 s as the thesis says; φ is still −2° there, held by the slow integral mode
    // (pole −0.0119/s).
    let nonlinear = line_run([-10.0, -0.07, -0.0007], Dynamics::Nonlinear, 0.5, 4);
    let linear = line_run([-10.0, -0.07, -0.0007], Dynamics::Linear, 0.5, 4);
    let mut max_phi = 0.0f64;
    let mut max_d = 0.0f64;
    for (n, l) in nonlinear.samples.iter().zip(&linear.samples) {
        max_phi = max_phi.max((n.state.phi - l.state.phi).abs());
        max_d = max_d.max((n.state.d - l.state.d).abs());
    }
    assert!(
        max_phi.to_degrees() < 2.5,
        "max |Δφ| = {}°",
        max_phi.to_degrees()
    );
    assert!(max_d < 2.0, "max |Δd| = {max_d} mm");
    for run in [&nonlinear, &linear] {
        let last = run.last().unwrap();
        assert!(
            last.state.d.abs() < 1.0 && last.state.phi.abs() < 3f64.to_radians(),
            "{last:?}"
        );
    }
}

#[test]
fn simulation_5_diverges() {
    // Two closed-loop poles at 0.3622 ± 0.3897i: the saturated input switches from +30° to
    // −30° and the swings of φ and d grow until the object has turned past 45°.
    let run = line_run([-1.0, -0.1, -0.001], Dynamics::Nonlinear, 0.5, 4);
    let peak = |from: f64, to: f64, f: fn(&PlantState) -> f64| {
        run.samples
            .iter()
            .filter(|s| s.t >= from && s.t <= to)
            .map(|s| f(&s.state).abs())
            .fold(0.0, f64::max)
    };
    let first_d = peak(0.0, 15.0, |x| x.d);
    let second_d = peak(15.0, 30.0, |x| x.d);
    assert!(
        second_d > 2.0 * first_d,
        "d swings {first_d} then {second_d}"
    );
    assert!(second_d > 4.0 * 20.0);
    assert!(peak(0.0, 30.0, |x| x.phi) > 70f64.to_radians());
}

fn curve_run(dynamics: Dynamics, dead_band: f64, t: f64) -> Trajectory {
    // Curvilinear simulations 1 and 4: ρ = 100 mm about the origin, V0 = 20 mm/s,
    // φ0 = 20°, d0 = 40 mm.
    let plant = Plant::curvilinear(20.0, DELTA, 100.0, [0.0, 0.0]).unwrap();
    let law = PushLaw::for_plant(&plant, Gains::from_slice(&[-10.0, -0.1, -0.001]).unwrap())
        .with_dead_band(dead_band)
        .unwrap();
    let start = PlantState {
        phi: 20f64.to_radians(),
        d: 40.0,
        h: 0.0,
        s: std::f64::consts::FRAC_PI_2,
    };
    let steps = StepConfig::new(t, 0.25, 2).unwrap();
    simulate_closed_loop(&plant, dynamics, &law, start, &steps).unwrap()
}

#[test]
fn curvilinear_runs_settle_at_eqs_6_5_6_6() {
    // Linear model: φ → −δ/ρ and θ → δ/ρ exactly (eqs. 6.5, 6.6). Nonlinear model: the
    // exact equilibrium of eqs. 2.24, 2.25 at d = 0 is θ = asin(δ/ρ) = −φ, of which eq. 6.5
    // is the linearization (0.3576 against 0.35 for δ/ρ = 0.35). The slowest pole is
    // −0.0074/s at V0 = 20, ρ = 100, so the runs are 1500 s long; without the dead band
    // they settle to 1e-5 rad, with it (|d| < 0.2 mm stops the integrator) to 1e-3 rad.
    let ratio: f64 = 35.0 / 100.0;
    for (dynamics, steady) in [
        (Dynamics::Linear, ratio),
        (Dynamics::Nonlinear, ratio.asin()),
    ] {
        for (dead_band, tolerance) in [(0.0, 1e-5), (0.2, 1e-3)] {
            let run = curve_run(dynamics, dead_band, 1500.0);
            let last = run.last().unwrap();
            let label = format!("{dynamics:?}, dead band {dead_band}: {last:?}");
            assert!((last.state.phi + steady).abs() < tolerance, "{label}");
            assert!((last.input.theta - steady).abs() < tolerance, "{label}");
            assert!(last.state.d.abs() <= dead_band.max(1e-4), "{label}");
        }
    }
    // Within the 30 s of the thesis's figures φ and θ are already within 1° of it.
    let last = *curve_run(Dynamics::Nonlinear, 0.2, 30.0).last().unwrap();
    assert!(
        (last.state.phi + ratio.asin()).abs() < 1f64.to_radians(),
        "{last:?}"
    );
}

#[test]
fn anti_windup_shortens_the_saturated_overshoot() {
    // Simulation 1 with conditional integration: the integrator does not charge while the
    // input sits at +30°, so |h| stays smaller than without anti-windup.
    let plant = Plant::straight_line(V0, DELTA).unwrap();
    let law = PushLaw::for_plant(&plant, Gains::from_slice(&[-10.0, -0.07, -0.0007]).unwrap());
    let start = PlantState {
        phi: 20f64.to_radians(),
        d: 20.0,
        h: 0.0,
        s: 0.0,
    };
    let steps = StepConfig::new(30.0, 0.5, 4).unwrap();
    let peak_h = |law: &PushLaw| {
        let run = simulate_closed_loop(&plant, Dynamics::Nonlinear, law, start, &steps).unwrap();
        run.samples
            .iter()
            .map(|s| s.state.h.abs())
            .fold(0.0, f64::max)
    };
    let off = peak_h(&law);
    let on = peak_h(&law.with_anti_windup(AntiWindup::Conditional));
    assert!(on < off, "peak |h| {on} with anti-windup, {off} without");
}

#[test]
fn halving_the_rk4_step_shrinks_the_error_sixteenfold_in_closed_loop() {
    // The control step stays 0.5 s (the input is held over it, so the sampled-data system
    // is the same); the RK4 step is 0.25, 0.125, 0.0625 s. A fourth-order method's
    // successive differences then shrink by 2⁴ = 16 (measured: 16.0002).
    let runs: Vec<Trajectory> = [2, 4, 8]
        .iter()
        .map(|&n| line_run([-10.0, -0.07, -0.0007], Dynamics::Nonlinear, 0.5, n))
        .collect();
    let ratio = max_difference(&runs[0], &runs[1]) / max_difference(&runs[1], &runs[2]);
    assert!((ratio - 16.0).abs() < 0.5, "ratio {ratio}");
}

fn max_difference(a: &Trajectory, b: &Trajectory) -> f64 {
    a.samples
        .iter()
        .zip(&b.samples)
        .map(|(x, y)| {
            (x.state.d - y.state.d)
                .abs()
                .max((x.state.phi - y.state.phi).abs())
        })
        .fold(0.0, f64::max)
}

#[test]
fn rk4_error_against_the_closed_form_is_fourth_order() {
    // Constant θ on the nonlinear line (Fig. 2.9): φ(t) = φ0 − V0 sin θ t/δ and
    // d(t) = d0 + δ (cos(φ + θ) − cos(φ0 + θ)) / sin θ. Halving the step divides the error
    // at t = 10 s by 16.
    let plant = Plant::straight_line(V0, DELTA).unwrap();
    let theta = 20f64.to_radians();
    let start = PlantState {
        phi: 0.3,
        d: 5.0,
        h: 0.0,
        s: 0.0,
    };
    let error = |dt: f64| {
        let steps = StepConfig::new(10.0, dt, 1).unwrap();
        let run = simulate(&plant, Dynamics::Nonlinear, start, &steps, |_, _| {
            HeldInput {
                theta,
                integrate: false,
            }
        })
        .unwrap();
        let last = run.last().unwrap();
        let phi = start.phi - V0 * theta.sin() * last.t / DELTA;
        let d = start.d + DELTA * ((phi + theta).cos() - (start.phi + theta).cos()) / theta.sin();
        (last.state.d - d).abs().max((last.state.phi - phi).abs())
    };
    let (coarse, fine) = (error(1.0), error(0.5));
    assert!(
        coarse > 1e-9,
        "the coarse step must show an error, got {coarse}"
    );
    assert!(
        (coarse / fine - 16.0).abs() < 1.0,
        "ratio {}",
        coarse / fine
    );
}

#[test]
fn zero_order_hold_matches_a_fine_rk4_run_of_the_held_input() {
    // Φ x + Γ θ over one held step, against RK4 of the linear model (φ, d, h) in 64 substeps.
    let plant = Plant::straight_line(V0, DELTA).unwrap();
    let (a, b) = linear_system(&plant, true);
    let dt = 0.5;
    let theta = 0.1;
    let (phi, gamma) = zero_order_hold(&a, &b, dt);
    let x0 = nalgebra::DVector::from_vec(vec![0.2, 5.0, 1.0]);
    let exact = &phi * &x0 + &gamma * theta;
    let start = PlantState {
        phi: 0.2,
        d: 5.0,
        h: 1.0,
        s: 0.0,
    };
    let held = HeldInput {
        theta,
        integrate: true,
    };
    let rk4 = advance_held(&plant, Dynamics::Linear, &start.to_vector(), held, dt, 64);
    for i in 0..3 {
        assert!(
            (exact[i] - rk4[i]).abs() < 1e-10,
            "state {i}: {} vs {}",
            exact[i],
            rk4[i]
        );
    }
}

#[test]
fn sampled_loop_explains_the_chatter_at_the_thesis_steps() {
    // Straight-line simulation 3 (k_φ = −20) sampled every 0.5 s (§4.4) has a z-plane pole
    // of modulus 1.51: unstable, so the input flips between ±30° at every sample. The
    // listing's 0.23 s keeps it inside the unit circle and the run is smooth. Curvilinear
    // simulation 3 (k_φ = −30, V0 = 20 mm/s, ρ = 100 mm) at the listing's 0.26 s: 2.98.
    let line = Plant::straight_line(V0, DELTA).unwrap();
    let sim3 = Gains::from_slice(&[-20.0, -0.07, -0.0007]).unwrap();
    let radius = |plant: &Plant, gains: &Gains, dt: f64| {
        spectral_radius(&sampled_closed_loop_poles(plant, gains, dt).unwrap())
    };
    assert!((radius(&line, &sim3, 0.5) - 1.512).abs() < 1e-3);
    assert!(radius(&line, &sim3, 0.23) < 1.0);
    let arc = Plant::curvilinear(20.0, DELTA, 100.0, [0.0, 0.0]).unwrap();
    let curve3 = Gains::from_slice(&[-30.0, -0.1, -0.001]).unwrap();
    assert!((radius(&arc, &curve3, 0.26) - 2.976).abs() < 1e-3);
    assert!(radius(&arc, &curve3, 0.05) < 1.0);
    // The simulations agree: over the last 5 s the input changes sign at nearly every
    // sample at 0.5 s and never at 0.23 s.
    let flips = |dt: f64| {
        let run = line_run([-20.0, -0.07, -0.0007], Dynamics::Nonlinear, dt, 4);
        let tail: Vec<f64> = run
            .samples
            .iter()
            .filter(|s| s.t >= 25.0)
            .map(|s| s.input.theta)
            .collect();
        (
            tail.windows(2).filter(|w| w[0] * w[1] < 0.0).count(),
            tail.len() - 1,
        )
    };
    let (coarse, coarse_pairs) = flips(0.5);
    assert!(
        coarse * 10 >= coarse_pairs * 8,
        "{coarse} sign changes in {coarse_pairs} steps"
    );
    assert_eq!(flips(0.23).0, 0);
}
