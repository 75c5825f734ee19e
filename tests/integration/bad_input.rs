//! The bad-input table (issue 20): hundreds of bad inputs across every subcommand —
//! malformed, NaN, infinite, negative, zero and huge numbers, empty values, empty files and
//! directories given as files, truncated and wrong-size images, garbage TOML and MCAP —
//! each run with a time bound of 10 s (killed on timeout: a failure), each expected to
//! end with exit status 2, a message on stderr naming the input (the flag, the settings
//! key or the file) and no panic.
//!
//! The rows are generated from compact per-subcommand specs: a valid command line, the
//! flag given a bad value, and the list of bad values; a negative value is passed as its
//! own argument (`--mu -0.3`, no `=`), which clap refused before any check could name it.

use crate::common;

use std::path::Path;
use std::time::Duration;

use common::reorient_within;

/// The time bound of every row.
const LIMIT: Duration = Duration::from_secs(10);

/// Any real number is allowed, but not these.
const REAL: &[&str] = &[
    "nan", "NaN", "inf", "-inf", "1e999", "abc", "", "1,2", "0x10",
];
/// A number that must be > 0: the reals' bad values and these.
const POSITIVE: &[&str] = &["0", "-1", "-0.001", "-1e300"];
/// A number with a stated upper bound: values far beyond it.
const HUGE: &[&str] = &["1e300", "1e154", "1e200"];
/// An unsigned integer: negative, fractional, malformed, overflowing.
const UNSIGNED: &[&str] = &[
    "-1",
    "-6",
    "1.5",
    "abc",
    "",
    "1e3",
    "99999999999999999999999",
];
/// A pair `X,Y`.
const PAIR: &[&str] = &[
    "1", "1,2,3", "nan,1", "1,inf", "a,b", "", ",", "1e999,0", "-1",
];
/// A pose `X,Y,DEG`.
const POSE: &[&str] = &[
    "1,2", "1,2,3,4", "nan,0,0", "0,inf,0", "0,0,-inf", "x,y,z", "", "-6,76",
];
/// Gains `K_PHI,K_D[,K_I]`.
const GAINS: &[&str] = &[
    "-10",
    "-10,nan",
    "nan,-0.1",
    "-1e300,-0.1",
    "-10,-0.1,inf",
    "",
    "a,b",
    "-10,-1,-1,-1",
];
/// A band `A:B`.
const BAND: &[&str] = &["1", "1:2:3", "nan:2", "a:b", "", "2:inf"];
/// A sweep `START:END:STEP`.
const SWEEP: &[&str] = &[
    "1", "1:2", "nan:2:1", "0:90:0", "0:90:-1", "0:inf:1", "", "a:b:c",
];

/// One spec: a valid command line, a flag (empty: a positional argument) and the bad
/// values to give it; each row's message must contain `needle` (the flag when empty).
struct Spec {
    base: &'static str,
    flag: &'static str,
    values: Vec<&'static str>,
    needle: &'static str,
}

fn spec(base: &'static str, flag: &'static str, sets: &[&[&'static str]]) -> Spec {
    Spec {
        base,
        flag,
        values: sets.iter().flat_map(|s| s.iter().copied()).collect(),
        needle: flag,
    }
}

/// The specs of the flags, subcommand by subcommand.
fn flag_specs() -> Vec<Spec> {
    let poles = "poles --model curve --gains -10,-0.1,-0.001";
    let place = "place --model curve --poles -1,-2,-3";
    let sim = "simulate line --gains -10,-0.07";
    let locus = "locus --shape rect:20,10 --contact 10,0";
    let sliding = "locus --shape rect:20,10 --contact 10,0 --sliding";
    let plan = "plan --from 28,28,0 --to 30,28,10";
    let tangent = "plan --from 28,28,0 --to 30,28,10 --strategy tangent";
    let reach = "reach --from 28,28,0";
    let fk = "arm fk --d 120 --theta 30";
    let ik = "arm ik --tip 100,50";
    let jac = "arm jacobian --theta 30";
    let scan = "scan --frames 5";
    let run = "run --headless";
    let table = "run --headless --scenario table";
    let threshold = "calibrate threshold --method otsu";
    let creep = "calibrate creep --duration 5";
    let sensor = "emulate sensor --pty --duration 1";
    let board = "emulate board --pty --duration 1";
    // Checked before the terminal: these rows run without one.
    let dashboard = "dashboard";
    vec![
        spec(dashboard, "--target", &[POSE]),
        spec(dashboard, "--speed", &[REAL, POSITIVE]),
        // poles, place: the plant, the gains, the poles, the sampling step
        spec(poles, "--v0", &[REAL, POSITIVE, HUGE]),
        spec(poles, "--delta", &[REAL, POSITIVE, HUGE]),
        spec(poles, "--rho", &[REAL, POSITIVE, HUGE, &["1e-300"]]),
        spec(poles, "--gains", &[GAINS]),
        spec(poles, "--dt", &[REAL, POSITIVE, HUGE]),
        spec(place, "--v0", &[POSITIVE, HUGE]),
        spec(place, "--rho", &[POSITIVE, &["1e-300"]]),
        spec(
            place,
            "--poles",
            &[&[
                "-1,-2",
                "nan,-1,-2",
                "-1+1i,-2,-3",
                "-1e300,-1,-2",
                "",
                "a,b,c",
            ]],
        ),
        // simulate
        spec(sim, "--gains", &[GAINS]),
        spec(sim, "--v0", &[POSITIVE, HUGE]),
        spec(sim, "--delta", &[POSITIVE]),
        spec(sim, "--t", &[REAL, POSITIVE, HUGE]),
        spec(sim, "--dt", &[REAL, POSITIVE]),
        spec(sim, "--substeps", &[UNSIGNED, &["0"]]),
        spec(sim, "--phi0-deg", &[REAL]),
        spec(sim, "--d0", &[REAL]),
        spec(sim, "--sat-deg", &[REAL, POSITIVE, &["90.5", "1e300"]]),
        spec(sim, "--dead-band", &[REAL, &["-1"]]),
        spec(sim, "--side", &[REAL, POSITIVE]),
        spec(sim, "--centre", &[PAIR]),
        spec(sim, "--outline", &[&["0,0;1,0", "0,0;nan,1;1,1", "", "a"]]),
        spec(sim, "--outlines", &[UNSIGNED]),
        // locus
        spec(
            "locus --contact 10,0",
            "--shape",
            &[&[
                "rect:1e200,1e200",
                "rect:0,1",
                "rect:-1,2",
                "rect:nan,1",
                "rect:1",
                "ellipse:0,1",
                "ellipse:inf,1",
                "polygon:0,0;1,0",
                "circle:1",
                "",
                "rect",
            ]],
        ),
        spec(locus, "--contact", &[PAIR]),
        spec(locus, "--angles", &[SWEEP, &["0:90:1e-300"]]),
        spec(locus, "--band", &[BAND]),
        spec(locus, "--tolerance", &[REAL, POSITIVE, &["1"]]),
        spec(sliding, "--mu", &[REAL, &["-0.3", "-1"]]),
        spec(sliding, "--normal-deg", &[REAL]),
        // plan, reach
        spec(plan, "--peg", &[PAIR, &["-6,76", "0,76", "80,6"]]),
        spec(plan, "--delta", &[REAL, POSITIVE, HUGE]),
        spec(plan, "--band", &[BAND]),
        spec(tangent, "--radius-ratio", &[REAL, POSITIVE]),
        spec("plan --to 30,28,10", "--from", &[POSE]),
        spec("plan --from 28,28,0", "--to", &[POSE]),
        spec(plan, "--via", &[POSE]),
        spec("reach", "--from", &[POSE]),
        spec(reach, "--angle", &[REAL]),
        spec(reach, "--angles", &[SWEEP]),
        spec(reach, "--half-width", &[REAL, POSITIVE, HUGE]),
        spec(reach, "--step", &[REAL, POSITIVE, &["1e-300"]]),
        spec(reach, "--band", &[BAND]),
        spec(reach, "--grasp-margin", &[REAL, &["-1"]]),
        // arm
        spec("arm fk --theta 30", "--d", &[REAL]),
        spec("arm fk --d 120", "--theta", &[REAL]),
        spec("arm ik", "--tip", &[PAIR]),
        spec(jac, "--margin", &[REAL, &["-10"]]),
        spec(fk, "--link-length", &[REAL, POSITIVE, HUGE]),
        spec(ik, "--prismatic-range", &[PAIR, &["250,0"]]),
        spec(ik, "--revolute-range", &[PAIR, &["100,-100"]]),
        // pose
        spec("pose missing.pbm", "--peg", &[PAIR, &["-6,76", "0,76"]]),
        spec("pose missing.pbm", "--threshold", &[UNSIGNED, &["256"]]),
        // scan
        spec(scan, "--frames", &[UNSIGNED]),
        spec(scan, "--rate", &[UNSIGNED, &["0", "70000"]]),
        spec(scan, "--threshold", &[UNSIGNED, &["256"]]),
        spec(scan, "--seed", &[UNSIGNED]),
        spec(scan, "--speed", &[REAL, POSITIVE]),
        spec(
            scan,
            "--sensor",
            &[&["", "bogus", "serial:", "replay:", "emulated:nan=1"]],
        ),
        // run (peg)
        spec(run, "--gains", &[GAINS]),
        spec(run, "--target", &[POSE]),
        spec(run, "--time-limit", &[REAL, POSITIVE, HUGE]),
        spec(run, "--speed", &[REAL, POSITIVE]),
        spec(run, "--seed", &[UNSIGNED]),
        spec(
            run,
            "--sensor",
            &[&["", "bogus", "serial:", "emulated:hangup=x"]],
        ),
        spec(
            run,
            "--board",
            &[&["", "bogus", "serial:", "emulated:bogus=1"]],
        ),
        // run (table)
        spec(
            table,
            "--path",
            &[&["arc:0", "arc:-5", "arc:nan", "arc:", "circle", ""]],
        ),
        spec(table, "--gains", &[GAINS]),
        spec(table, "--time-limit", &[POSITIVE, HUGE]),
        // calibrate
        spec(threshold, "--frames", &[UNSIGNED, &["0"]]),
        spec(threshold, "--rate", &[UNSIGNED, &["0"]]),
        spec(threshold, "--from", &[UNSIGNED, &["256"]]),
        spec(threshold, "--to", &[UNSIGNED, &["256"]]),
        spec(threshold, "--frames-per-level", &[UNSIGNED, &["0"]]),
        spec(threshold, "--tolerance", &[REAL, POSITIVE, &["2"]]),
        spec(
            threshold,
            "--method",
            &[&["", "bogus", "fixed:", "fixed:300", "fixed:-1"]],
        ),
        spec(creep, "--rate", &[UNSIGNED, &["0", "5000"]]),
        spec(
            "calibrate creep",
            "--duration",
            &[REAL, POSITIVE, HUGE, &["1e12"]],
        ),
        spec(creep, "--levels", &[&["", "-1", "300", "a,b", "40,,80"]]),
        // the emulators
        spec(sensor, "--baud", &[UNSIGNED, &["0"]]),
        spec(sensor, "--threshold", &[UNSIGNED, &["256"]]),
        spec(sensor, "--duration", &[REAL, POSITIVE]),
        spec(sensor, "--scene", &[&["", "bogus"]]),
        spec(
            sensor,
            "--faults",
            &[&["bogus", "flip=nan", "flip=-1", "hangup=inf"]],
        ),
        spec(
            sensor,
            "--autostart",
            &[&["", "0", "-5", "abc", "10:bogus"]],
        ),
        spec(board, "--baud", &[UNSIGNED, &["0"]]),
        spec(board, "--telemetry-ms", &[UNSIGNED, &["0"]]),
        spec(board, "--duration", &[REAL, POSITIVE]),
        spec(board, "--faults", &[&["bogus", "drop=nan", "drop=2"]]),
        // replay
        spec(
            "replay missing.mcap --headless",
            "--speed",
            &[REAL, POSITIVE],
        ),
    ]
}

/// The damaged files of the table, written into `dir`: (name, bytes).
fn damaged_files() -> Vec<(&'static str, Vec<u8>)> {
    let mut truncated_pbm = b"P1\n44 44\n".to_vec();
    truncated_pbm.extend(std::iter::repeat_n(b"0 ".as_slice(), 100).flatten());
    vec![
        ("empty.bin", Vec::new()),
        ("truncated.pbm", truncated_pbm),
        ("small.pbm", b"P1\n3 2\n1 0 1\n0 1 0\n".to_vec()),
        ("wide.pgm", {
            let mut v = b"P5\n45 44\n255\n".to_vec();
            v.extend(vec![0u8; 45 * 44]);
            v
        }),
        ("truncated.png", b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR".to_vec()),
        (
            "garbage.png",
            b"\x89PNG\r\n\x1a\nthis is not a png".to_vec(),
        ),
        (
            "noise.bin",
            (0..4096u32)
                .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
                .collect(),
        ),
        ("garbage.toml", b"this is = = not toml [[[".to_vec()),
        ("binary.toml", vec![0xff, 0xfe, 0x00, 0x01]),
        ("magic_only.mcap", b"\x89MCAP0\r\n".to_vec()),
        ("garbage.mcap", {
            let mut v = b"\x89MCAP0\r\n".to_vec();
            v.extend((0..2000u32).map(|i| (i * 7919 % 251) as u8));
            v
        }),
        ("text.mcap", b"not an mcap file at all\n".to_vec()),
    ]
}

/// Settings files whose value is bad, each with the key its message must name.
const BAD_SETTINGS: &[(&str, &str)] = &[
    (
        "[supervisor]\ntime_limit_s = inf",
        "supervisor.time_limit_s",
    ),
    (
        "[supervisor]\ntime_limit_s = nan",
        "supervisor.time_limit_s",
    ),
    ("[supervisor]\ntime_limit_s = 0", "supervisor.time_limit_s"),
    ("[supervisor]\ntime_limit_s = -5", "supervisor.time_limit_s"),
    (
        "[supervisor]\ntime_limit_s = 1e300",
        "supervisor.time_limit_s",
    ),
    (
        "[supervisor]\nsensor_timeout_s = 0",
        "supervisor.sensor_timeout_s",
    ),
    (
        "[supervisor]\nmin_confidence = nan",
        "supervisor.min_confidence",
    ),
    (
        "[supervisor]\nlost_contact_frames = 0",
        "supervisor.lost_contact_frames",
    ),
    (
        "[supervisor]\nlost_contact_frames = -1",
        "lost_contact_frames",
    ),
    ("[peg]\nwidth_mm = 80\nlength_mm = 6", "peg.width_mm"),
    ("[peg]\nwidth_mm = 0", "peg.width_mm"),
    ("[peg]\nwidth_mm = nan", "peg.width_mm"),
    ("[peg]\nlength_mm = inf", "peg.length_mm"),
    ("[peg]\nlength_mm = -76", "peg.length_mm"),
    ("[peg]\ngrip_load_n = 0", "peg.grip_load_n"),
    ("[peg]\nwidth_mm = \"wide\"", "width_mm"),
    ("[reorient]\nv0_mm_s = 0", "reorient.v0_mm_s"),
    ("[reorient]\nv0_mm_s = 1e200", "reorient.v0_mm_s"),
    ("[reorient]\nv0_mm_s = nan", "reorient.v0_mm_s"),
    ("[reorient]\nsaturation_deg = 95", "reorient.saturation_deg"),
    ("[reorient]\nsaturation_deg = -1", "reorient.saturation_deg"),
    ("[reorient]\nband_deg = [10, 5]", "reorient.band_deg"),
    ("[reorient]\nband_deg = [nan, 5]", "reorient.band_deg"),
    ("[reorient]\ngains = [1]", "reorient.gains"),
    ("[reorient]\ngains = [nan, -0.1]", "reorient.gains"),
    ("[reorient]\ngains = [-1e300, -0.1]", "reorient.gains"),
    (
        "[reorient]\nposition_tolerance_mm = 0",
        "reorient.position_tolerance_mm",
    ),
    (
        "[reorient]\nangle_tolerance_deg = -1",
        "reorient.angle_tolerance_deg",
    ),
    ("[reorient]\nstrategy = \"bogus\"", "strategy"),
    ("[reorient]\nspeed = 5", "speed"),
    ("[control]\nperiod_s = 0", "control.period_s"),
    ("[control]\nperiod_s = inf", "control.period_s"),
    (
        "[control]\nphysics_substeps = 0",
        "control.physics_substeps",
    ),
    ("[target]\nx_mm = 1", "target"),
    ("[target]\nx_mm = nan\ny_mm = 1\nangle_deg = 0", "target"),
    ("[start]\nx_mm = 1\ny_mm = inf\nangle_deg = 0", "start"),
    ("seed = -1", "seed"),
    ("seed = \"x\"", "seed"),
];

/// Flags that do nothing in the context given, with the flag the refusal must name: valid
/// values, so only the context is wrong (a silently ignored flag runs something else than
/// what was asked).
const NOT_APPLICABLE: &[(&str, &str)] = &[
    ("locus --shape rect:20,10 --contact 10,0 --mu 0.3", "--mu"),
    ("locus --shape rect:20,10 --contact 10,0 --mu -0.3", "--mu"),
    (
        "locus --shape rect:20,10 --contact 10,0 --normal-deg 10",
        "--normal-deg",
    ),
    ("poles --model line --gains -10,-0.1 --rho 100", "--rho"),
    ("place --model line --poles -1,-2 --rho 100", "--rho"),
    ("simulate line --gains -10,-0.07 --rho 100", "--rho"),
    ("simulate line --gains -10,-0.07 --centre 5,5", "--centre"),
    (
        "simulate line --gains -10,-0.07 --psi0-deg 45",
        "--psi0-deg",
    ),
];

/// The rows: argument lists with the needle their message must contain.
fn rows(dir: &Path) -> Vec<(Vec<String>, String)> {
    let mut rows = Vec::new();
    for spec in flag_specs() {
        for value in &spec.values {
            let mut args: Vec<String> = spec.base.split(' ').map(str::to_owned).collect();
            args.push(spec.flag.to_owned());
            args.push((*value).to_owned());
            rows.push((args, spec.needle.to_owned()));
        }
    }
    let directory = dir.join("a_directory");
    std::fs::create_dir(&directory).expect("create dir");
    let missing = dir.join("missing.file");
    let mut files = vec![directory, missing];
    for (name, bytes) in damaged_files() {
        let path = dir.join(name);
        std::fs::write(&path, bytes).expect("write damaged file");
        files.push(path);
    }
    // Every file-reading input given every damaged file, a directory and a missing file.
    let readers = [
        "pose {}",
        "pose {} --json",
        "locus --contact 10,0 --shape grid:{}",
        "decode {}",
        "decode {} --json",
        "replay {} --headless",
        "replay {} --headless --reprocess --json",
        "run --headless --config {}",
        "run --headless --calibration {}",
        "dashboard --calibration {}",
        "scan --frames 5 --calibration {}",
        "scan --frames 5 --sensor replay:{}",
        "calibrate threshold --method otsu --sensor replay:{}",
    ];
    for template in readers {
        for file in &files {
            let shown = file.to_str().expect("utf-8 path");
            // An empty settings or calibration file is valid (every key optional: the
            // defaults), and a decoder reports on any bytes (their CRC and framing
            // errors): only a directory or a missing capture is bad input to it.
            let name = file.file_name().and_then(|n| n.to_str()).unwrap_or("");
            let valid = (name == "empty.bin"
                && (template.contains("--config") || template.contains("--calibration")))
                || (template.starts_with("decode") && file.is_file());
            if valid {
                continue;
            }
            let args = template
                .split(' ')
                .map(|a| a.replace("{}", shown))
                .collect();
            rows.push((args, shown.to_owned()));
        }
    }
    // Outputs that are directories or missing directories.
    let out_dir = dir.join("a_directory");
    let nowhere = dir.join("no/such/dir/out");
    for out in [&out_dir, &nowhere] {
        let shown = out.to_str().expect("utf-8 path");
        for template in [
            "locus --shape rect:20,10 --contact 10,0 --plot {}",
            "plan --from 28,28,0 --to 30,28,10 --plot {}",
            "simulate line --gains -10,-0.07 --plot {}",
            "scan --frames 5 --record {}",
            "run --headless --record {}",
            "calibrate threshold --method otsu --out {}",
        ] {
            let args = template
                .split(' ')
                .map(|a| a.replace("{}", shown))
                .collect();
            rows.push((args, shown.to_owned()));
        }
    }
    for (line, flag) in NOT_APPLICABLE {
        rows.push((
            line.split(' ').map(str::to_owned).collect(),
            (*flag).to_owned(),
        ));
    }
    // Settings files with a bad value: the message names the key.
    for (i, (text, key)) in BAD_SETTINGS.iter().enumerate() {
        let path = dir.join(format!("settings_{i}.toml"));
        std::fs::write(&path, text).expect("write settings");
        let args = [
            "run",
            "--headless",
            "--config",
            path.to_str().expect("utf-8"),
        ]
        .map(str::to_owned)
        .to_vec();
        rows.push((args, (*key).to_owned()));
    }
    rows
}

/// What is wrong with one row's run, if anything.
fn check(args: &[String], needle: &str) -> Option<String> {
    let line = args.join(" ");
    let began = std::time::Instant::now();
    let output = match reorient_within(&args.iter().map(String::as_str).collect::<Vec<_>>(), LIMIT)
    {
        Ok(output) => output,
        Err(killed) => return Some(killed),
    };
    if began.elapsed() > Duration::from_secs(2) {
        println!(
            "slow row ({:.1} s): `{line}`",
            began.elapsed().as_secs_f64()
        );
    }
    let stderr = String::from_utf8_lossy(&output.stderr);
    if stderr.contains("panicked") {
        return Some(format!("`{line}` panicked: {stderr}"));
    }
    if output.status.code() != Some(2) {
        return Some(format!(
            "`{line}`: exit {:?}, expected 2: {stderr}",
            output.status.code()
        ));
    }
    if !stderr.contains(needle) {
        return Some(format!("`{line}`: `{needle}` not named in: {stderr}"));
    }
    None
}

#[test]
fn every_bad_input_is_refused_naming_it_within_ten_seconds() {
    let dir = tempfile::tempdir().expect("temp dir");
    let rows = rows(dir.path());
    println!("bad-input table: {} rows", rows.len());
    assert!(rows.len() >= 300, "only {} rows", rows.len());
    // Two workers: the machine's cores are shared.
    let failures: Vec<String> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..2)
            .map(|w| {
                let rows = &rows;
                scope.spawn(move || {
                    rows.iter()
                        .skip(w)
                        .step_by(2)
                        .filter_map(|(args, needle)| check(args, needle))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().expect("worker"))
            .collect()
    });
    assert!(
        failures.is_empty(),
        "{} of {} rows failed:\n{}",
        failures.len(),
        rows.len(),
        failures.join("\n")
    );
}
