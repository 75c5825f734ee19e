//! Write the seed corpora of the fuzz targets (fuzz/, docs/fuzzing.md): a few valid inputs
//! per target, made by the library's own encoders and writers and the repository's
//! fixtures, so that the fuzzer starts from inputs that reach deep into each parser.
//!
//! Usage: cargo run --example fuzz_seeds -- fuzz/seeds
//!
//! Every file is written byte for byte the same on every run (no clocks, fixed seeds).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use reorient::arm::board::BoardSetup;
use reorient::arm::board::lifecycle::BoardLifecycle;
use reorient::arm::board::protocol::{Reply, Request};
use reorient::arm::board::types::{Axis, AxisSet, PidFilter, StopKind, Trajectory};
use reorient::geometry::Vec2;
use reorient::tactile::calibration::Calibration;
use reorient::tactile::calibration::file::CreepCalibration;
use reorient::testkit::synthetic_frames::{PEGS, PegPose, pbm_text, render_frame};
use reorient_sensor::firmware::{Firmware, FirmwareConfig, Matrix};
use reorient_sensor::protocol::raw::{RawPacket, encode_raw_packet};
use reorient_sensor::protocol::{Encoder, MAX_WIRE_LEN, Message, Ping, Start};

fn main() -> Result<()> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .context("usage: fuzz_seeds OUT_DIR (the fuzz/seeds directory)")?,
    );
    link_decoder(&out.join("link_decoder"))?;
    let (requests, replies) = board_streams()?;
    write(
        &out.join("board_protocol"),
        "requests",
        &chunked(64, &requests),
    )?;
    write(
        &out.join("board_protocol"),
        "replies",
        &chunked(7, &replies),
    )?;
    write(
        &out.join("board_emulator"),
        "session",
        &chunked(255, &requests),
    )?;
    write(
        &out.join("board_emulator"),
        "bytewise",
        &chunked(1, &requests),
    )?;
    mcap_reader(&out.join("mcap_reader"))?;
    contact_file(&out.join("contact_file"))?;
    settings(&out.join("settings"))?;
    calibration(&out.join("calibration"))?;
    Ok(())
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let path = dir.join(name);
    std::fs::write(&path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// The input of the targets that take a chunk size in their first byte.
fn chunked(chunk: u8, stream: &[u8]) -> Vec<u8> {
    let mut bytes = vec![chunk];
    bytes.extend_from_slice(stream);
    bytes
}

/// A 4×4 matrix with a diagonal contact, for the firmware's real output.
struct Diagonal {
    row: u8,
    col: u8,
    threshold: u8,
}

impl Matrix for Diagonal {
    fn rows(&self) -> u8 {
        4
    }
    fn cols(&self) -> u8 {
        4
    }
    fn select_row(&mut self, row: u8) {
        self.row = row;
    }
    fn select_column(&mut self, col: u8) {
        self.col = col;
    }
    fn read_comparator(&mut self) -> bool {
        self.read_adc() >= self.threshold
    }
    fn read_adc(&mut self) -> u8 {
        if self.row == self.col { 200 } else { 10 }
    }
    fn set_threshold(&mut self, level: u8) {
        self.threshold = level;
    }
}

/// The device's stream (Hello, frames in both modes, Status) as the firmware core sends
/// it, and the host's commands as the host's encoder sends them.
fn link_decoder(dir: &Path) -> Result<()> {
    let mut host = Encoder::new();
    let mut commands = Vec::new();
    for message in [
        Message::Start(Start {
            rate_hz: 100,
            mode: 0,
        }),
        Message::Ping(Ping { token: 0x0102_0304 }),
        Message::SetThreshold(40),
        Message::Start(Start {
            rate_hz: 50,
            mode: 1,
        }),
        Message::Stop,
    ] {
        commands.extend(host.encode_to_vec(0, message)?);
    }
    let matrix = Diagonal {
        row: 0,
        col: 0,
        threshold: 0,
    };
    let mut firmware = Firmware::new::<std::convert::Infallible>(matrix, FirmwareConfig::default())
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut device: Vec<u8> = Vec::new();
    let infallible = |e| anyhow::anyhow!("{e}");
    firmware.boot(0, &mut device).map_err(infallible)?;
    // The commands one at a time, 30 ms apart, polling between them: frames of both modes.
    let mut now_us = 0;
    let mut one = Encoder::new();
    for message in [
        Message::Start(Start {
            rate_hz: 100,
            mode: 0,
        }),
        Message::Start(Start {
            rate_hz: 100,
            mode: 1,
        }),
        Message::Stop,
    ] {
        let bytes = one.encode_to_vec(0, message)?;
        firmware
            .receive(&bytes, now_us, &mut device)
            .map_err(infallible)?;
        for _ in 0..3 {
            now_us += 10_000;
            firmware.poll(now_us, &mut device).map_err(infallible)?;
        }
    }
    write(dir, "device-stream", &chunked(255, &device))?;
    write(
        dir,
        "device-bytewise",
        &chunked(1, &device[..device.len().min(120)]),
    )?;
    write(dir, "host-commands", &chunked(16, &commands))?;
    Ok(())
}

fn raw_wire(seq: u16, t_us: u32, (kind, payload): (u8, Vec<u8>)) -> Result<Vec<u8>> {
    let mut out = [0u8; MAX_WIRE_LEN];
    let packet = RawPacket {
        kind,
        seq,
        t_us,
        payload: &payload,
    };
    let n = encode_raw_packet(&packet, &mut out)?;
    Ok(out[..n].to_vec())
}

/// A host's session with the board (configure, activate, move, read, stop) and the board's
/// kinds of answer.
fn board_streams() -> Result<(Vec<u8>, Vec<u8>)> {
    let requests = [
        Request::Ping,
        Request::Configure(BoardSetup::default()),
        Request::LoadFilter {
            axis: Axis::Revolute,
            filter: PidFilter::default(),
        },
        Request::UpdateFilter(AxisSet::BOTH),
        Request::Activate,
        Request::LoadTrajectory {
            axis: Axis::Prismatic,
            trajectory: Trajectory::velocity(66_052, true),
        },
        Request::Start(AxisSet::only(Axis::Prismatic)),
        Request::ReadPosition(Axis::Prismatic),
        Request::ReadStatus(Axis::Revolute),
        Request::ResetInterrupts {
            axis: Axis::Prismatic,
            mask: 0x7E,
        },
        Request::Stop {
            axes: AxisSet::BOTH,
            kind: StopKind::Smooth,
        },
        Request::DefineHome(Axis::Revolute),
        Request::Deactivate,
        Request::Recover,
    ];
    let mut request_bytes = Vec::new();
    for (seq, request) in requests.iter().enumerate() {
        request_bytes.extend(raw_wire(seq as u16, seq as u32 * 1000, request.encode())?);
    }
    let replies = [
        Reply::Hello {
            boot_count: 1,
            sample_period_ns: 256_000,
        },
        Reply::Ack {
            echo_seq: 1,
            lifecycle: BoardLifecycle::Inactive,
        },
        Reply::Position {
            echo_seq: 7,
            lifecycle: BoardLifecycle::Active,
            axis: Axis::Prismatic,
            position: -1234,
        },
        Reply::Telemetry {
            lifecycle: BoardLifecycle::Active,
            last_host_seq: 7,
            positions: [10, -20],
            statuses: [0x04, 0x00],
        },
    ];
    let mut reply_bytes = Vec::new();
    for (seq, reply) in replies.iter().enumerate() {
        reply_bytes.extend(raw_wire(seq as u16, seq as u32 * 500, reply.encode())?);
    }
    Ok((request_bytes, reply_bytes))
}

/// The smallest fixture recording whole, and cut off in its first chunk and after it.
fn mcap_reader(dir: &Path) -> Result<()> {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/peg-3step.mcap");
    let bytes =
        std::fs::read(&fixture).with_context(|| format!("cannot read {}", fixture.display()))?;
    write(dir, "peg-3step.mcap", &bytes)?;
    write(dir, "peg-3step-cut.mcap", &bytes[..bytes.len() / 2])?;
    write(dir, "peg-3step-head.mcap", &bytes[..bytes.len().min(600)])?;
    Ok(())
}

/// A rendered peg frame as PBM (text and binary), PGM (bit and raw) and PNG. The targets'
/// first byte is the fixed threshold level.
fn contact_file(dir: &Path) -> Result<()> {
    let pose = PegPose {
        centre: Vec2::new(27.94, 27.94),
        angle: 0.3,
    };
    let image = render_frame(&PEGS[1], &pose);
    let bits = image.bits();
    write(dir, "peg.pbm", &chunked(27, pbm_text(&image).as_bytes()))?;

    let mut p4 = b"P4\n44 44\n".to_vec();
    for row in bits.chunks(44) {
        for byte in row.chunks(8) {
            let mut b = 0u8;
            for (k, &on) in byte.iter().enumerate() {
                b |= u8::from(on) << (7 - k);
            }
            p4.push(b);
        }
    }
    write(dir, "peg-binary.pbm", &chunked(27, &p4))?;

    let mut bit_pgm = b"P5\n44 44\n255\n".to_vec();
    bit_pgm.extend(bits.iter().map(|&on| if on { 255 } else { 0 }));
    write(dir, "peg-bits.pgm", &chunked(27, &bit_pgm))?;

    let levels: Vec<u8> = bits
        .iter()
        .enumerate()
        .map(|(k, &on)| {
            if on {
                120 + (k % 60) as u8
            } else {
                (k % 9) as u8
            }
        })
        .collect();
    let mut raw_pgm = b"P5\n44 44\n255\n".to_vec();
    raw_pgm.extend(&levels);
    write(dir, "peg-raw.pgm", &chunked(60, &raw_pgm))?;

    let mut png = Vec::new();
    image::GrayImage::from_raw(44, 44, levels)
        .context("a 44×44 grey image")?
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)?;
    write(dir, "peg-raw.png", &chunked(60, &png))?;
    Ok(())
}

/// The documented example of src/runtime/settings.rs, and a few keys alone.
fn settings(dir: &Path) -> Result<()> {
    let documented: String = include_str!("../src/runtime/settings.rs")
        .lines()
        .skip_while(|l| !l.contains("```toml"))
        .skip(1)
        .take_while(|l| !l.contains("```"))
        .map(|l| l.trim_start_matches("//!").trim_start())
        .collect::<Vec<_>>()
        .join("\n");
    write(dir, "documented.toml", documented.as_bytes())?;
    write(
        dir,
        "supervisor.toml",
        b"[supervisor]\ntime_limit_s = 30.0\nsensor_timeout_s = 0.5\n[control]\nphysics_substeps = 4\n",
    )?;
    write(
        dir,
        "peg.toml",
        b"seed = 3\n[peg]\nwidth_mm = 4.0\nlength_mm = 40.0\n[start]\nx_mm = 27.0\ny_mm = 27.0\nangle_deg = -5.0\n",
    )?;
    Ok(())
}

/// A default calibration and a full one, as `reorient calibrate` writes them.
fn calibration(dir: &Path) -> Result<()> {
    write(
        dir,
        "default.toml",
        Calibration::default().to_toml()?.as_bytes(),
    )?;
    let mut full = Calibration {
        created: "2026-12-18T03:00:00Z".into(),
        ..Calibration::default()
    };
    full.threshold.level = 34;
    full.threshold.plateau = Some([33, 36]);
    full.creep = Some(CreepCalibration {
        coefficient: 0.04,
        time_constant_s: 30.0,
        residual_rms: 0.5,
        hold_s: 120.0,
        taxels: vec![(0, 0.03), (1935, 0.05)],
        ..CreepCalibration::default()
    });
    write(dir, "full.toml", full.to_toml()?.as_bytes())?;
    Ok(())
}
