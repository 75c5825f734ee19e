//! The bodies of the fuzz targets (fuzz/fuzz_targets/, docs/fuzzing.md), one per parser
//! the program runs on outside data. Each takes arbitrary bytes, hands them to the
//! library's public entry point that the program uses (never a copy of it), and panics
//! when a stated property fails; "never panics" is the first property of each. The same
//! functions are driven by `cargo fuzz` (libFuzzer) and, where no nightly toolchain is
//! present, by the proptest properties of tests/integration/fuzz_equivalent.rs, so both
//! check the same thing.
//!
//! Targets whose parser takes a stream read the chunk size the parser is fed in from the
//! first byte: the stream decoders must give the same answers however the bytes arrive.

use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};

use reorient_sensor::capture::decode_capture;
use reorient_sensor::firmware::{Firmware, FirmwareConfig, Matrix};
use reorient_sensor::protocol::raw::{RawPacket, RawStreamDecoder};

use crate::arm::board::emulator::{BoardEmulator, BoardEmulatorConfig};
use crate::arm::board::protocol::{Reply, Request};
use crate::record::read_session_bytes;
use crate::record::replay::read_recording_bytes;
use crate::record::reprocess::reprocess;
use crate::runtime::scenario::Scenario;
use crate::runtime::settings::RunSettings;
use crate::scan::wire::WireReceiver;
use crate::tactile::TAXEL_COUNT;
use crate::tactile::calibration::Calibration;
use crate::tactile::image_file::{RawThreshold, decode_contact_image};
use crate::tui::replay::Replay;

/// A target's body: arbitrary bytes in, a panic when a property fails.
pub type Check = fn(&[u8]);

/// The fuzz targets by name, as fuzz/Cargo.toml names them.
pub const TARGETS: [(&str, Check); 7] = [
    ("link_decoder", link_decoder),
    ("board_protocol", board_protocol),
    ("board_emulator", board_emulator),
    ("mcap_reader", mcap_reader),
    ("contact_file", contact_file),
    ("settings", settings),
    ("calibration", calibration),
];

/// The first byte as a chunk size (at least 1) and the rest.
fn chunk_and_stream(data: &[u8]) -> Option<(usize, &[u8])> {
    let (&chunk, stream) = data.split_first()?;
    Some((usize::from(chunk).max(1), stream))
}

/// An 8×8 matrix that reads a fixed pattern: the firmware's answers need a matrix; the
/// decoder under test does not care what it reads.
struct Pattern {
    row: u8,
    col: u8,
    threshold: u8,
}

impl Matrix for Pattern {
    fn rows(&self) -> u8 {
        8
    }
    fn cols(&self) -> u8 {
        8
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
        self.row
            .wrapping_mul(29)
            .wrapping_add(self.col.wrapping_mul(7))
    }
    fn set_threshold(&mut self, level: u8) {
        self.threshold = level;
    }
}

/// The tactile link decoder, both directions (docs/protocol.md): the host's receiver
/// ([`WireReceiver`], which the serial and parallel backends feed), the capture decoder
/// of `reorient decode FILE`, and the scanner firmware's command side
/// (`Firmware::receive`), all given the same bytes.
///
/// Beyond "no panic": the receivers count every byte pushed, and everything the firmware
/// sends in answer to any bytes is a stream the host accepts whole (no drops, no gaps).
pub fn link_decoder(data: &[u8]) {
    let Some((chunk, stream)) = chunk_and_stream(data) else {
        return;
    };
    let mut host = WireReceiver::new();
    for (k, piece) in stream.chunks(chunk).enumerate() {
        let _ = host.push(piece, k as f64 * 1e-3);
    }
    assert_eq!(host.stats().bytes, stream.len() as u64);
    assert_eq!(decode_capture(stream).stats.bytes, stream.len() as u64);

    let matrix = Pattern {
        row: 0,
        col: 0,
        threshold: 0,
    };
    let mut firmware = Firmware::new::<std::convert::Infallible>(matrix, FirmwareConfig::default())
        .expect("an 8×8 matrix fits a frame");
    let mut sent: Vec<u8> = Vec::new();
    firmware.boot(0, &mut sent).expect("a Vec link never fails");
    for (k, piece) in stream.chunks(chunk).enumerate() {
        let now_us = k as u64 * 1000;
        firmware
            .receive(piece, now_us, &mut sent)
            .expect("a Vec link never fails");
        firmware
            .poll(now_us, &mut sent)
            .expect("a Vec link never fails");
    }
    let mut answers = WireReceiver::new();
    let _ = answers.push(&sent, 0.0);
    let stats = answers.stats();
    assert_eq!(
        stats.dropped(),
        0,
        "the firmware sent a damaged message: {stats:?}"
    );
    assert_eq!(stats.lost, 0, "the firmware skipped a seq: {stats:?}");
}

/// The board link's payload parsers (src/arm/board/protocol.rs, docs/protocol.md "Board
/// link"), `Request::decode` (the board's side) and `Reply::decode` (the host's
/// `SerialBoard`), behind the framing ([`RawStreamDecoder`]) and, since the framing lets
/// through only bodies with a valid CRC, straight on the bytes as well (the first byte
/// after the chunk size as the type).
///
/// Beyond "no panic": whatever either parser accepts encodes back to a payload that parses
/// to the same value.
pub fn board_protocol(data: &[u8]) {
    let Some((chunk, stream)) = chunk_and_stream(data) else {
        return;
    };
    let round_trip = |packet: &RawPacket<'_>| {
        if let Ok(request) = Request::decode(packet) {
            let (kind, payload) = request.encode();
            let again = Request::decode(&RawPacket {
                kind,
                seq: packet.seq,
                t_us: packet.t_us,
                payload: &payload,
            });
            assert_eq!(again, Ok(request), "a request does not round-trip");
        }
        if let Ok(reply) = Reply::decode(packet) {
            let (kind, payload) = reply.encode();
            let again = Reply::decode(&RawPacket {
                kind,
                seq: packet.seq,
                t_us: packet.t_us,
                payload: &payload,
            });
            assert_eq!(again, Ok(reply), "a reply does not round-trip");
        }
    };
    let mut decoder = RawStreamDecoder::new();
    for piece in stream.chunks(chunk) {
        decoder.push(piece, |packet| round_trip(&packet));
    }
    if let Some((&kind, payload)) = stream.split_first() {
        round_trip(&RawPacket {
            kind,
            seq: 0,
            t_us: 0,
            payload,
        });
    }
}

/// The host end of the emulated board's port: scripted reads, collected writes. Out of
/// input, it asks the emulator to stop (the emulator checks the flag before each read).
struct ScriptedPort<'a> {
    input: std::slice::Chunks<'a, u8>,
    written: Vec<u8>,
    stop: &'a AtomicBool,
}

impl Read for ScriptedPort<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        match self.input.next() {
            Some(chunk) => {
                let n = chunk.len().min(buf.len());
                buf[..n].copy_from_slice(&chunk[..n]);
                Ok(n)
            }
            None => {
                self.stop.store(true, Ordering::Relaxed);
                Ok(0)
            }
        }
    }
}

impl Write for ScriptedPort<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.written.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The board emulator's command side (`reorient emulate board`): [`BoardEmulator::serve`],
/// the loop the program runs, on a port that hands it the bytes in chunks and stops it
/// when they are used up; every request the framing passes is parsed and executed on the
/// simulated LM628 board.
///
/// Beyond "no panic": with no faults injected, everything the emulator sends is well
/// framed and parses as a reply: the Hello, one answer per request and the telemetry.
pub fn board_emulator(data: &[u8]) {
    let Some((chunk, stream)) = chunk_and_stream(data) else {
        return;
    };
    let stop = AtomicBool::new(false);
    let mut port = ScriptedPort {
        // At most the emulator's read buffer (512 bytes), so no input is cut off.
        input: stream.chunks(chunk.min(255)),
        written: Vec::new(),
        stop: &stop,
    };
    let mut emulator =
        BoardEmulator::new(BoardEmulatorConfig::default()).expect("the default board builds");
    let report = emulator
        .serve(&mut port, &stop)
        .expect("an in-memory port never fails");
    let mut decoder = RawStreamDecoder::new();
    let mut replies = 0u64;
    decoder.push(&port.written, |packet| {
        if let Err(e) = Reply::decode(&packet) {
            panic!("the emulator sent a reply that does not parse: {e}");
        }
        replies += 1;
    });
    let stats = decoder.stats();
    assert_eq!(
        stats.cobs_errors + stats.length_errors + stats.crc_errors + stats.unsupported,
        0,
        "the emulator sent a damaged message: {stats:?}"
    );
    assert_eq!(replies, 1 + report.requests + report.telemetry_sent);
}

/// The recording reader and replay (src/record/, docs/recording.md): what `reorient
/// replay` does with a file — [`read_session_bytes`] (the crash-safe MCAP walk),
/// [`reprocess`] (`--reprocess`), the replay view's cursor over the records
/// ([`Replay`]) — and [`read_recording_bytes`] (the frames `--sensor replay:FILE`
/// plays).
///
/// Beyond "no panic": a truncation's byte counts add up to the input's length, and a
/// recording the replay scanner takes has frames whose host times never decrease.
pub fn mcap_reader(data: &[u8]) {
    if let Ok(session) = read_session_bytes(data, "fuzz.mcap") {
        if let Some(t) = &session.truncation {
            assert_eq!(t.valid_bytes + t.lost_bytes, data.len() as u64);
        }
        let _ = reprocess(&session);
        let mut replay = Replay::new(session.records);
        let (first, last) = replay.span();
        replay.seek(last);
        replay.step(-3);
        replay.seek(first);
        let _ = replay.advance(0.5);
    }
    if let Ok(recording) = read_recording_bytes(data, "fuzz.mcap") {
        assert!(!recording.frames.is_empty());
        assert!(
            recording
                .frames
                .windows(2)
                .all(|w| w[0].host_time_s <= w[1].host_time_s),
            "replay frames go back in time"
        );
    }
}

/// The contact-image loader of `reorient pose FILE` (PBM, PGM, PNG:
/// [`decode_contact_image`]) with Otsu's threshold and with the first byte as a fixed
/// level.
///
/// Beyond "no panic": an accepted image has at most 44×44 contacts, and a threshold is
/// reported exactly when the image was a raw (grey-level) one.
pub fn contact_file(data: &[u8]) {
    let Some((&level, bytes)) = data.split_first() else {
        return;
    };
    for threshold in [RawThreshold::Otsu, RawThreshold::Level(level)] {
        if let Ok(frame) = decode_contact_image(bytes, threshold) {
            assert!(frame.image.contact_count() <= TAXEL_COUNT);
            assert_eq!(frame.image.raw().is_some(), frame.raw_threshold.is_some());
        }
    }
}

/// The settings file of `reorient run --config FILE` (src/runtime/settings.rs): the text
/// parsed by [`RunSettings::parse`] and laid over the default scenario by `apply`, as
/// `reorient run` does.
///
/// Beyond "no panic": a scenario the settings accept has a push speed in range, a
/// saturation in (0, 90°), a positive finite control period, a peg narrower than long and
/// a finite target.
pub fn settings(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(settings) = RunSettings::parse(text) else {
        return;
    };
    if let Ok(scenario) = settings.apply(Scenario::default()) {
        let r = &scenario.reorient;
        assert!((1e-3..=1e3).contains(&r.v0), "v0 {}", r.v0);
        assert!(r.saturation > 0.0 && r.saturation < std::f64::consts::FRAC_PI_2);
        assert!(scenario.control_dt.is_finite() && scenario.control_dt > 0.0);
        assert!(scenario.peg.width_mm < scenario.peg.length_mm);
        let t = scenario.target;
        assert!(t.position.x.is_finite() && t.position.y.is_finite() && t.angle.is_finite());
    }
}

/// The calibration file (`--calibration FILE`, the default under `$XDG_CONFIG_HOME`):
/// [`Calibration::from_toml`], the parser and check `load_calibration` runs on a file's
/// text.
///
/// Beyond "no panic": a calibration the parser accepts writes back (`to_toml`, what
/// `reorient calibrate` and the dashboard's `w` write) to text that parses to the same
/// calibration.
pub fn calibration(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(calibration) = Calibration::from_toml(text) {
        let written = calibration
            .to_toml()
            .expect("an accepted calibration writes");
        let again = Calibration::from_toml(&written).expect("a written calibration reads");
        assert_eq!(again, calibration);
    }
}
