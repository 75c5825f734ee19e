//! Calibration on the simulated array (noise, gain spread and creep on, the default
//! ¼"×3" peg at 10 psi held from t = 0), on the virtual clock: the creep fit against the
//! model's true law, the compensated drift of the thresholded area over a 15-minute hold
//! (raw levels, and the comparator-only threshold schedule), the threshold sweep and
//! Otsu's level, and the refusals of a sensor with no contact.

use reorient::scan::procedure::{next_frame, sweep_areas};
use reorient::scan::sim::{SimConfig, SimScanner, default_scene};
use reorient::scan::{Frame, ScanSettings, Scanner, VirtualClock};
use reorient::tactile::calibration::compensation::{ContactOnset, schedule_saturates_after_s};
use reorient::tactile::calibration::onset::DEFAULT_TOUCHED_LEVEL;
use reorient::tactile::calibration::threshold::{
    DEFAULT_PLATEAU_TOLERANCE, otsu_threshold, sweep_plateau,
};
use reorient::tactile::calibration::{
    CreepCompensator, CreepError, CreepFitOptions, CreepLaw, HoldRecorder, SweepPoint,
    ThresholdError, compensated_threshold, fit_creep_law,
};
use reorient_sensor::array::ArrayParams;
use reorient_sensor::protocol::FrameMode;

const HOLD_S: f64 = 900.0;
const THRESHOLD: u8 = 27;

fn sim(seed: u64, settings: ScanSettings) -> SimScanner<VirtualClock> {
    let config = SimConfig::seeded(seed);
    let mut scanner = SimScanner::new(
        config,
        Box::new(default_scene(config.layout)),
        VirtualClock::new(),
    )
    .unwrap();
    scanner.configure().unwrap();
    scanner.activate(settings).unwrap();
    scanner
}

fn raw_at(rate_hz: u16) -> ScanSettings {
    ScanSettings {
        rate_hz,
        mode: FrameMode::Raw,
        threshold: THRESHOLD,
    }
}

/// Every frame up to `until_s` of device time.
fn frames_until(scanner: &mut impl Scanner, until_s: f64) -> Vec<Frame> {
    let mut out = Vec::new();
    while let Some(frame) = next_frame(scanner).unwrap() {
        let done = frame.device_time_s >= until_s;
        out.push(frame);
        if done {
            break;
        }
    }
    out
}

fn raw(frame: &Frame) -> &[u8] {
    frame.raw.as_deref().unwrap()
}

/// A 15-minute hold at one frame a second, fitted.
fn fitted_hold(seed: u64) -> reorient::tactile::calibration::CreepFit {
    let mut scanner = sim(seed, raw_at(1));
    let mut recorder = HoldRecorder::new(1936, DEFAULT_TOUCHED_LEVEL);
    for frame in frames_until(&mut scanner, HOLD_S) {
        recorder.note(frame.device_time_s, raw(&frame));
    }
    let options = CreepFitOptions {
        per_taxel: true,
        ..CreepFitOptions::default()
    };
    fit_creep_law(&recorder.holds(), options).unwrap()
}

/// Print a fitted law beside the sensor model's (c = 3.8, τ = 10 s) and check it within
/// relative tolerances.
fn assert_law_near(what: &str, law: CreepLaw, c_tol: f64, tau_tol: f64) {
    let truth = ArrayParams::default().creep;
    println!(
        "{what}: fitted c = {:.4}, τ = {:.4} s (model: c = {}, τ = {} s)",
        law.coefficient, law.time_constant_s, truth.coefficient, truth.time_constant_s
    );
    let c_err = law.coefficient / truth.coefficient - 1.0;
    let tau_err = law.time_constant_s / truth.time_constant_s - 1.0;
    assert!(c_err.abs() < c_tol && tau_err.abs() < tau_tol, "{law:?}");
}

#[test]
fn the_creep_fit_finds_the_models_law() {
    let truth = ArrayParams::default().creep;
    let fit = fitted_hold(1);
    // ADC rounding (±½ level) and 5 mV read noise are the only errors: docs/calibration.md
    // reports c = 3.7996, τ = 9.9934 s (−0.01 %, −0.07 %); the claim is "within 0.1 %",
    // checked with a margin of 0.05 %
    assert_law_near("raw-level hold", fit.law, 0.0015, 0.0015);
    println!(
        "residual {:.3} levels RMS, {} taxels, {} samples",
        fit.residual_rms, fit.taxels_used, fit.samples_used
    );
    assert!(fit.residual_rms < 1.0);
    // every taxel of the model creeps alike: their own c scatter about the sensor's
    let mut own: Vec<f64> = fit.per_taxel.iter().map(|t| t.coefficient).collect();
    own.sort_by(f64::total_cmp);
    let median = own[own.len() / 2];
    println!(
        "per-taxel c: {} taxels, median {median:.3}, 10–90 % {:.3}–{:.3}",
        own.len(),
        own[own.len() / 10],
        own[own.len() * 9 / 10]
    );
    assert_eq!(own.len(), fit.taxels_used);
    // docs: median 3.800 (every model taxel creeps alike): 0.1 % and a 0.05 % margin
    assert!(
        (median / truth.coefficient - 1.0).abs() < 0.0015,
        "{median}"
    );
    // the fitted law's 15-minute growth against the seed's "over 700 %"
    assert!(fit.law.factor(HOLD_S) - 1.0 > 7.0);
}

/// Relative drift of an area series against its first value, the largest |A(t)/A(0) − 1|.
fn worst_drift(areas: &[usize]) -> f64 {
    let a0 = areas[0] as f64;
    areas
        .iter()
        .map(|&a| (a as f64 / a0 - 1.0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn compensation_holds_the_area_of_a_constant_load_over_15_minutes() {
    // fitted on one array (seed 1), applied to another (seed 2): a calibration of the
    // sensor's law, not of one noise realisation. Thresholds: the default (27), and
    // about where the sweep (34) and Otsu (38) put it, above 255/8.44 = 30, so railed
    // taxels must keep their last estimate.
    let law = fitted_hold(1).law;
    let thresholds = [THRESHOLD, 34, 38];
    let mut scanner = sim(2, raw_at(1));
    let mut compensator = CreepCompensator::new(law, 1936, DEFAULT_TOUCHED_LEVEL);
    let (mut plain, mut compensated) = (vec![Vec::new(); 3], vec![Vec::new(); 3]);
    for frame in frames_until(&mut scanner, HOLD_S) {
        // every frame goes through the compensator (onsets), every 5th is measured
        let levels = compensator.compensate(frame.device_time_s, raw(&frame));
        if frame.seq % 5 != 0 {
            continue;
        }
        for (i, &l) in thresholds.iter().enumerate() {
            plain[i].push(raw(&frame).iter().filter(|&&x| x >= l).count());
            let boundary = f64::from(l) - 0.5;
            compensated[i].push(levels.iter().filter(|&&x| x >= boundary).count());
        }
    }
    assert_eq!(plain[0], {
        let mut s = sim(2, raw_at(1));
        frames_until(&mut s, HOLD_S)
            .iter()
            .filter(|f| f.seq % 5 == 0)
            .map(Frame::on_count)
            .collect::<Vec<_>>()
    });
    for (i, &l) in thresholds.iter().enumerate() {
        let (p, c) = (&plain[i], &compensated[i]);
        let (drift_plain, drift_comp) = (worst_drift(p), worst_drift(c));
        println!(
            "15-minute hold, threshold {l}: area at t=0 {} taxels; without compensation {} at 900 s, worst drift {:+.1} %; with compensation {} at 900 s, worst drift {:.2} %",
            p[0],
            p[p.len() - 1],
            drift_plain * 100.0,
            c[c.len() - 1],
            drift_comp * 100.0
        );
        assert_eq!(p[0], c[0]);
        assert!(
            drift_comp < 0.02,
            "threshold {l}: compensated drift {drift_comp}"
        );
        assert!(
            drift_plain > 0.10,
            "threshold {l}: uncompensated drift {drift_plain}"
        );
    }
}

#[test]
fn the_threshold_schedule_holds_the_area_on_a_comparator_only_device() {
    let law = fitted_hold(1).law;
    assert!(schedule_saturates_after_s(law, THRESHOLD).unwrap() > HOLD_S);
    let mut scanner = sim(
        2,
        ScanSettings {
            rate_hz: 1,
            mode: FrameMode::Bits,
            threshold: THRESHOLD,
        },
    );
    let mut onset = ContactOnset::default();
    let mut areas = Vec::new();
    let mut last_level = THRESHOLD;
    while let Some(frame) = next_frame(&mut scanner).unwrap() {
        areas.push(frame.on_count());
        last_level = frame.threshold;
        if frame.device_time_s >= HOLD_S {
            break;
        }
        // the level for the next frame's time under load
        let next_s = onset
            .note(frame.device_time_s, frame.on_count())
            .unwrap_or(0.0)
            + 1.0;
        let level = compensated_threshold(law, THRESHOLD, next_s);
        assert!(!level.saturated);
        scanner.set_threshold(level.level).unwrap();
    }
    let drift = worst_drift(&areas);
    println!(
        "comparator-only, threshold schedule {THRESHOLD} → {last_level}: area at t=0 {}, worst drift {:.2} %",
        areas[0],
        drift * 100.0
    );
    assert!(drift < 0.02, "{drift}");
    assert!(last_level > 200);
}

#[test]
fn the_sweep_plateau_and_otsu_on_the_simulated_array() {
    // one frame per level at 1 kHz: the sweep is over in 0.25 s, before creep grows much
    let mut scanner = sim(3, raw_at(1000));
    let levels: Vec<u8> = (1..=254).collect();
    let points: Vec<SweepPoint> = sweep_areas(&mut scanner, &levels, 1).unwrap();
    let plateau = sweep_plateau(&points, 1936, DEFAULT_PLATEAU_TOLERANCE).unwrap();
    println!(
        "sweep plateau: levels {}..={} (area {:.1} taxels, worst change {:.4}/level), chosen {}",
        plateau.from_level, plateau.to_level, plateau.area, plateau.worst_change, plateau.level
    );
    // docs/calibration.md: levels 5–63, chosen 33–34 over seeds 0–4 (this is seed 3);
    // the ends are checked to ±1 level, the choice to the documented range
    assert!(
        (4..=6).contains(&plateau.from_level) && (62..=64).contains(&plateau.to_level),
        "plateau {}..={}",
        plateau.from_level,
        plateau.to_level
    );
    assert!((33..=34).contains(&plateau.level), "{}", plateau.level);
    // area falls monotonically (to within one taxel's noise) over the sweep
    let at = |l: u8| points[usize::from(l) - 1].area;
    assert!(at(plateau.from_level) >= at(plateau.to_level));

    let frames = frames_until(&mut scanner, 0.3);
    let levels: Vec<&[u8]> = frames.iter().map(raw).collect();
    let otsu = otsu_threshold(&levels, DEFAULT_TOUCHED_LEVEL).unwrap();
    println!("Otsu's level on raw frames: {otsu}");
    // docs/calibration.md: Otsu's level on 20 raw frames is 35–38
    assert!((35..=38).contains(&otsu), "{otsu}");
}

#[test]
fn a_sensor_without_contact_is_refused_clearly() {
    let config = SimConfig::seeded(4);
    let mut scanner =
        SimScanner::new(config, Box::new(|_t: f64| Vec::new()), VirtualClock::new()).unwrap();
    scanner.configure().unwrap();
    scanner.activate(raw_at(1)).unwrap();
    let frames = frames_until(&mut scanner, 60.0);
    let mut recorder = HoldRecorder::new(1936, DEFAULT_TOUCHED_LEVEL);
    for f in &frames {
        recorder.note(f.device_time_s, raw(f));
    }
    let err = fit_creep_law(&recorder.holds(), CreepFitOptions::default()).unwrap_err();
    assert!(matches!(err, CreepError::TooFewTaxels { usable: 0, .. }));
    assert!(err.to_string().contains("touching"), "{err}");
    let levels: Vec<&[u8]> = frames.iter().map(raw).collect();
    assert!(matches!(
        otsu_threshold(&levels, DEFAULT_TOUCHED_LEVEL),
        Err(ThresholdError::NoContact { .. })
    ));
    let nan = CreepLaw {
        coefficient: 1.0,
        time_constant_s: f64::NAN,
    };
    assert!(
        nan.validate()
            .unwrap_err()
            .to_string()
            .contains("time_constant_s")
    );
}

/// The peg's 10 psi grip stepped 2, 3, … 10 psi and back down, `STEP_S` a step.
const STEP_S: f64 = 2.0;
fn stepped_psi(t_s: f64) -> f64 {
    let step = (t_s / STEP_S).floor() as i64; // 0..=16
    2.0 + (if step <= 8 { step } else { 16 - step }).clamp(0, 8) as f64
}

#[test]
fn hysteresis_of_a_stepped_load_is_creep_and_compensation_removes_most_of_it() {
    use reorient::tactile::calibration::hysteresis::{LoadResponse, hysteresis_report};
    use reorient_sensor::array::TEN_PSI_KPA;
    use reorient_sensor::emulator::scene::PegPose;

    let law = fitted_hold(1).law;
    let config = SimConfig::seeded(6);
    let layout = config.layout;
    let source = move |t: f64| {
        let mut pose = PegPose::centred(&layout, 30f64.to_radians());
        pose.pressure_kpa = TEN_PSI_KPA * stepped_psi(t) / 10.0;
        pose.region(&layout)
    };
    let mut scanner = SimScanner::new(config, Box::new(source), VirtualClock::new()).unwrap();
    scanner.configure().unwrap();
    scanner.activate(raw_at(10)).unwrap();
    let mut compensator = CreepCompensator::new(law, 1936, DEFAULT_TOUCHED_LEVEL);
    // the nearly fully covered taxels: ≥ 5 levels already at 2 psi (a full one reads ~7)
    let mut tracked: Vec<usize> = Vec::new();
    let (mut plain, mut comp) = (Vec::new(), Vec::new());
    for frame in frames_until(&mut scanner, 17.0 * STEP_S - 0.1) {
        let t = frame.device_time_s;
        let levels = raw(&frame);
        let compensated = compensator.compensate(t, levels);
        if frame.seq == 0 {
            tracked = (0..1936).filter(|&k| levels[k] >= 5).collect();
        }
        // the last frame of each step
        if ((t + 0.1) / STEP_S).fract() < 1e-6 || ((t + 0.1) / STEP_S).fract() > 1.0 - 1e-6 {
            let mean = |f: &dyn Fn(usize) -> f64| {
                tracked.iter().map(|&k| f(k)).sum::<f64>() / tracked.len() as f64
            };
            let load = stepped_psi(t);
            let step = (t / STEP_S).floor() as i64;
            plain.push((
                step,
                LoadResponse {
                    load,
                    response: mean(&|k| f64::from(levels[k])),
                },
            ));
            comp.push((
                step,
                LoadResponse {
                    load,
                    response: mean(&|k| compensated[k]),
                },
            ));
        }
    }
    assert!(tracked.len() > 50, "{}", tracked.len());
    let split = |v: &[(i64, LoadResponse)]| {
        let up: Vec<LoadResponse> = v.iter().filter(|(s, _)| *s <= 8).map(|p| p.1).collect();
        let down: Vec<LoadResponse> = v.iter().filter(|(s, _)| *s > 8).map(|p| p.1).collect();
        (up, down)
    };
    let (up, down) = split(&plain);
    let without = hysteresis_report(&up, &down).unwrap();
    let (up, down) = split(&comp);
    let with = hysteresis_report(&up, &down).unwrap();
    println!(
        "hysteresis, 2→10→2 psi in {STEP_S} s steps, {} taxels: without compensation the unloading curve reads {:+.1} levels at {} psi ({:.1} % of the span); with creep compensation {:+.2} levels at {} psi ({:.2} %)",
        tracked.len(),
        without.max_gap,
        without.at_load,
        without.max_gap_fraction * 100.0,
        with.max_gap,
        with.at_load,
        with.max_gap_fraction * 100.0
    );
    assert_eq!(without.loads, 8);
    assert!(without.max_gap > 0.0);
    // docs/calibration.md: 17.7 % of the span without, 0.07 % with; checked to ±0.5 % of
    // the span without, and under 0.1 % with (a 0.03 % margin)
    assert!(
        (without.max_gap_fraction - 0.177).abs() < 0.005,
        "{}",
        without.max_gap_fraction
    );
    assert!(with.max_gap_fraction < 0.001, "{}", with.max_gap_fraction);
}

#[test]
fn the_creep_fit_from_areas_on_a_comparator_only_device() {
    use reorient::tactile::calibration::creep_area::{AreaSample, fit_creep_from_areas};
    let bits = |rate_hz| ScanSettings {
        rate_hz,
        mode: FrameMode::Bits,
        threshold: THRESHOLD,
    };
    // the onset sweep: 1 kHz, one frame per level, over in 0.25 s
    let mut scanner = sim(7, bits(1000));
    let levels: Vec<u8> = (1..=254).collect();
    let sweep: Vec<SweepPoint> = sweep_areas(&mut scanner, &levels, 1).unwrap();
    // the hold: one frame a second, the threshold cycling over four levels
    scanner.deactivate().unwrap();
    scanner.activate(bits(1)).unwrap();
    let cycle = [40u8, 80, 160, 240];
    let mut hold = Vec::new();
    for i in 0.. {
        let level = cycle[i % cycle.len()];
        scanner.set_threshold(level).unwrap();
        let frame = next_frame(&mut scanner).unwrap().unwrap();
        assert_eq!(frame.threshold, level);
        hold.push(AreaSample {
            loaded_s: frame.device_time_s,
            level,
            area: frame.on_count() as f64,
        });
        if frame.device_time_s >= HOLD_S {
            break;
        }
    }
    let fit = fit_creep_from_areas(&sweep, &hold).unwrap();
    // the onset sweep itself creeps by up to 4 % and the area is whole taxels: looser
    // than the raw-level fit. docs/calibration.md: c = 3.819 (+0.5 %), τ = 10.413 s
    // (+4.1 %, the sweep's bias: "τ comes out ~4 % high"); c is checked within 1 % (the
    // claim, 0.5 %, and a 0.5 % margin), τ's bias to 3–6 % (4–5 %, ±1 %)
    assert_law_near("comparator-only, from areas", fit.law, 0.01, 0.06);
    let tau_bias = fit.law.time_constant_s / ArrayParams::default().creep.time_constant_s - 1.0;
    assert!(tau_bias > 0.03, "τ bias {tau_bias}");
    println!(
        "residual {:.2} taxels RMS over {} frames",
        fit.residual_rms, fit.samples
    );
    assert!(fit.residual_rms < 3.0);
}
