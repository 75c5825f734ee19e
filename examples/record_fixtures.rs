//! Record the fixture sessions of `fixtures/` (fixtures/README.md says what each shows).
//!
//!     cargo run --example record_fixtures -- fixtures [--force]
//!
//! Every session runs on the virtual clock with fixed seeds, and the recording holds no
//! wall-clock time, so the same code gives byte-identical files.

use std::path::{Path, PathBuf};

use reorient::geometry::Pose;

use reorient::plan::Strategy;
use reorient::record::metadata::{peg_json, peg_sim_config};
use reorient::record::{Metadata, Recorder, RecordingSummary};
use reorient::runtime::lockstep::PegSim;
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::runtime::table_sim::{
    ArcRails, LawDelta, THESIS_DELTA, TablePath, TableSimConfig, run_table_experiment,
};
use reorient::scan::clock::VirtualClock;
use reorient::scan::sim::{SimConfig, SimScanner};
use reorient::scan::{ScanEvent, ScanSettings, Scanner};
use reorient::tactile::{ContactImage, PoseConfig, PoseEstimator};
use reorient::telemetry::records::{FrameRecord, PoseRecord, TruthRecord, pose_array};
use reorient::telemetry::{Telemetry, TelemetryBus};
use reorient_sensor::protocol::FrameMode;
use serde_json::json;

/// Records waiting for the recorder at most: more than any fixture holds, so none drop.
const CAPACITY: usize = 1 << 20;
/// The seed of the simulated array in every tactile fixture.
const ARRAY_SEED: u64 = 7;

type Outcome = Result<RecordingSummary, String>;
/// Records one fixture at a path (`force`: replace an existing file).
type Job = fn(&Path, bool) -> Outcome;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let force = args.iter().any(|a| a == "--force");
    let dir = PathBuf::from(
        args.iter()
            .find(|a| !a.starts_with("--"))
            .map_or("fixtures", String::as_str),
    );
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("{}: {e}", dir.display());
        std::process::exit(2);
    }
    let jobs: [(&str, Job); 6] = [
        ("peg-straight.mcap", peg_straight),
        ("peg-arc.mcap", peg_arc),
        ("peg-3step.mcap", peg_3step),
        ("table-line.mcap", |p, f| table(p, f, TablePath::Line)),
        ("table-curve.mcap", |p, f| {
            table(p, f, TablePath::Arc { rho: 200.0 })
        }),
        ("creep-hold.mcap", creep_hold),
    ];
    let mut failed = false;
    for (name, job) in jobs {
        let path = dir.join(name);
        match job(&path, force) {
            Ok(s) => {
                let bytes = std::fs::metadata(&path).map_or(0, |m| m.len());
                println!(
                    "{}: {} records, {} chunks, {} dropped, {bytes} bytes",
                    path.display(),
                    s.records,
                    s.chunks,
                    s.dropped
                );
            }
            Err(e) => {
                eprintln!("{}: {e}", path.display());
                failed = true;
            }
        }
    }
    if failed {
        std::process::exit(2);
    }
}

fn tactile(mut config: Scenario) -> Scenario {
    config.sensing = Sensing::Tactile(SimConfig::seeded(ARRAY_SEED));
    config
}

/// The threshold and creep the simulated array runs with, as the calibration record.
fn calibration() -> serde_json::Value {
    json!({
        "threshold": ScanSettings::default().threshold,
        "creep": "the array model's (reorient-sensor ArrayParams defaults); not compensated",
    })
}

/// Run `config` to its stop with the recorder on its telemetry.
fn record_peg(path: &Path, force: bool, config: Scenario, note: &str) -> Outcome {
    let metadata = Metadata::new()
        .with_json("config", &peg_sim_config(&config))?
        .with_json("calibration", &calibration())?
        .with_json("fixture", &note)?;
    let recorder = Recorder::create(path, force, &metadata).map_err(|e| e.to_string())?;
    let mut sim = PegSim::new(config).map_err(|e| e.to_string())?;
    let handle = recorder
        .spawn(sim.telemetry.subscribe(CAPACITY))
        .map_err(|e| e.to_string())?;
    let summary = sim.run();
    drop(sim);
    let recorded = handle.wait().map_err(|e| e.to_string())?;
    println!("  {}: {}", path.display(), summary.stop_reason);
    Ok(recorded)
}

/// A push along the peg's axis: 4 mm, a translation (no rotation).
fn peg_straight(path: &Path, force: bool) -> Outcome {
    let mut config = tactile(Scenario::default());
    config.reorient.strategy = Strategy::OneStep;
    config.target = Pose::new(config.start.position.x + 4.0, config.start.position.y, 0.0);
    record_peg(
        path,
        force,
        config,
        "peg straight push: 4 mm along the axis",
    )
}

/// One arc: a 3° turn about the locus point a 20° push turns about.
fn peg_arc(path: &Path, force: bool) -> Outcome {
    let mut config = tactile(Scenario::default());
    config.reorient.strategy = Strategy::OneStep;
    // The plan starts from the pose the tactile image shows, about 0.7° off the truth; the
    // arc through it to the target needs a centre up to 3 mm off the locus line, which
    // the feedback absorbs (with the default 1 mm no one-step plan is accepted).
    config.reorient.locus_tolerance = 3.0;
    let g = config
        .peg
        .push_geometry(&config.start, config.reorient.band, None)
        .map_err(|e| e.to_string())?;
    let l = config.start.to_world(g.locus_centre());
    let n = config.start.direction_to_world(g.locus_direction());
    let centre = l - n * (g.delta / 20f64.to_radians().tan());
    config.target = config.start.rotated_about(centre, -3f64.to_radians());
    record_peg(path, force, config, "peg arc: one 3° arc at a 20° push")
}

/// The peg 3-step strategy to a sideways offset of the peg. In this geometry (the ¼" × 3"
/// peg across the 55.88 mm pad, pushing angles within ±30°) the planner finds no feasible
/// 3-step plan for this or any nearby offset tried (1–6 mm along, ±0.3–2 mm across), so
/// the fixture records what it does: the first frame and pose, then the `no_plan` stop.
fn peg_3step(path: &Path, force: bool) -> Outcome {
    let mut config = tactile(Scenario::default());
    config.reorient.strategy = Strategy::Peg3;
    config.target = Pose::new(
        config.start.position.x + 3.0,
        config.start.position.y + 1.0,
        0.0,
    );
    record_peg(path, force, config, "peg 3-step: 3 mm along, 1 mm across")
}

/// A table experiment (§4.5, §6.5), 20 s, as the thesis ran it: the law's δ of 35 mm,
/// the rails along the arc's tangent at its top.
fn table(path: &Path, force: bool, route: TablePath) -> Outcome {
    let config = TableSimConfig {
        path: route,
        duration: 20.0,
        law_delta: LawDelta::Mm(THESIS_DELTA),
        arc_rails: ArcRails::Tangent,
        ..TableSimConfig::default()
    };
    let run = run_table_experiment(&config)?;
    let (name, rho) = match route {
        TablePath::Line => ("line", None),
        TablePath::Arc { rho } => ("arc", Some(rho)),
    };
    let settings = json!({
        "world": "table block",
        "block": {"side_mm": config.block.side_mm, "flange_offset_mm": config.block.flange_offset_mm},
        "path": {"kind": name, "rho_mm": rho},
        "gains": [config.gains.k_phi, config.gains.k_d, config.gains.k_i],
        "model_delta_mm": run.law_delta,
        "v0_mm_s": config.v0,
        "saturation_deg": config.saturation.to_degrees(),
        "phi0_deg": config.phi0.to_degrees(),
        "d0_mm": config.d0,
        "duration_s": config.duration,
        "control_dt_s": config.control_dt,
        "sensing": "encoders",
    });
    let metadata = Metadata::new().with_json("config", &settings)?.with_json(
        "fixture",
        &format!("table {name}: experiment 1 gains, φ0 = 20°, d0 = 20 mm"),
    )?;
    publish_and_record(path, force, &metadata, run.telemetry(&config))
}

/// Hand `records` to a recorder through a telemetry bus, as a loop would.
fn publish_and_record(
    path: &Path,
    force: bool,
    metadata: &Metadata,
    records: impl IntoIterator<Item = Telemetry>,
) -> Outcome {
    let recorder = Recorder::create(path, force, metadata).map_err(|e| e.to_string())?;
    let mut bus = TelemetryBus::new();
    let handle = recorder
        .spawn(bus.subscribe(CAPACITY))
        .map_err(|e| e.to_string())?;
    for r in records {
        bus.publish(&r);
    }
    drop(bus);
    handle.wait().map_err(|e| e.to_string())
}

/// A hold test: the peg still at the pad's centre, raw frames at 2 Hz for 120 s, so the
/// creep of the ink shows as the levels (and the thresholded area) growing.
fn creep_hold(path: &Path, force: bool) -> Outcome {
    let rate_hz = 2;
    let duration_s = 120.0;
    let peg = Scenario::default().peg;
    let pose = Scenario::default().start;
    let regions = peg.sensor_regions(&pose).map_err(|e| e.to_string())?;
    let clock = VirtualClock::new();
    let sim = SimConfig::seeded(ARRAY_SEED);
    let mut scanner = SimScanner::new(sim, Box::new(move |_t: f64| regions.clone()), clock.clone())
        .map_err(|e| e.to_string())?;
    scanner.configure().map_err(|e| e.to_string())?;
    let settings = ScanSettings {
        rate_hz,
        mode: FrameMode::Raw,
        ..ScanSettings::default()
    };
    scanner.activate(settings).map_err(|e| e.to_string())?;
    let mut estimator = PoseEstimator::new(PoseConfig::default());
    let truth = |t: f64| TruthRecord {
        t,
        pose: pose_array(&pose),
        idle_tip: None,
        tip: {
            let p = pose.to_world(reorient::world::SlidingBody::contact_local(&peg));
            [p.x, p.y]
        },
        outline: peg.outline(&pose).iter().map(|p| [p.x, p.y]).collect(),
    };
    let frames = (duration_s * f64::from(rate_hz)) as usize;
    let mut records = Vec::new();
    while records.len() < 3 * frames {
        let frame = match scanner.next_event().map_err(|e| e.to_string())? {
            Some(ScanEvent::Frame(f)) => f,
            Some(_) => continue,
            None => return Err("the scanner ended".into()),
        };
        let t = frame.host_time_s;
        let bits = (0..frame.taxel_count()).map(|k| frame.is_on(k)).collect();
        let image = ContactImage::from_bits(bits).map_err(|e| e.to_string())?;
        let result = estimator.estimate(&image);
        records.push(Telemetry::Truth(truth(t)));
        records.push(Telemetry::Frame(FrameRecord::of_frame(&frame, t)));
        records.push(Telemetry::Pose(PoseRecord::of_result(
            t, frame.seq, &result,
        )));
    }
    let settings = json!({
        "world": "in-grasp peg hold",
        "peg": peg_json(&peg),
        "pose": pose_array(&pose),
        "rate_hz": rate_hz,
        "duration_s": duration_s,
        "mode": "raw",
        "sensing": "tactile",
        "array_seed": ARRAY_SEED,
    });
    let metadata = Metadata::new()
        .with_json("config", &settings)?
        .with_json("calibration", &calibration())?
        .with_json(
            "fixture",
            &"creep hold: the peg still for 120 s, raw frames at 2 Hz",
        )?;
    publish_and_record(path, force, &metadata, records)
}
