//! `reorient emulate sensor`: the command prints a device path; a host that opens it
//! receives Hello and frames of the static peg scene whose taxels lie between the fully
//! covered and the touched taxels of the peg's footprint, computed here from its geometry.

use crate::common;
use std::io::{BufRead, BufReader, Read};
use std::process::Stdio;

use reorient_sensor::array::TaxelLayout;
use reorient_sensor::emulator::Scene;
use reorient_sensor::protocol::{Message, StreamDecoder};

#[test]
fn emulated_sensor_serves_the_static_peg() {
    let mut child = common::reorient_command()
        .args([
            "emulate",
            "sensor",
            "--pty",
            "--baud",
            "1000000",
            "--autostart",
            "50",
        ])
        .args(["--threshold", "40", "--duration", "3", "--seed", "5"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start reorient");
    let mut path = String::new();
    let stdout = child.stdout.take().expect("stdout");
    BufReader::new(stdout)
        .read_line(&mut path)
        .expect("the device path line");
    let path = path.trim().to_string();
    assert!(path.starts_with("/dev/"), "printed `{path}`");

    // the pty is raw already; a plain file read is what `cat` does
    let mut device = std::fs::File::open(&path).expect("open the device path");
    let mut decoder = StreamDecoder::new();
    let (mut hellos, mut frames) = (0, Vec::new());
    let mut buf = [0u8; 4096];
    while frames.len() < 20 {
        let n = match device.read(&mut buf) {
            Ok(0) | Err(_) => break, // the emulator ended (its --duration bounds the test)
            Ok(n) => n,
        };
        decoder.push(&buf[..n], |p| match p.message {
            Message::Hello(h) => {
                assert_eq!((h.rows, h.cols, h.pitch_um), (44, 44, 1270));
                hellos += 1;
            }
            Message::Frame(f) => frames.push(f.on_taxels().collect::<Vec<_>>()),
            _ => {}
        });
    }
    // done reading: end the emulator we started rather than wait out its --duration
    let _ = child.kill();
    let _ = child.wait();
    assert_eq!(hellos, 1);
    assert_eq!(frames.len(), 20, "frames received");

    // the scene's footprint, taxel by taxel, from the geometry alone
    let layout = TaxelLayout::default();
    let pose = Scene::default_static(&layout).pose_at(0.0);
    let footprint = reorient_sensor::array::Polygon::rectangle(
        pose.centre,
        reorient_sensor::emulator::scene::PEG_LENGTH_MM,
        reorient_sensor::emulator::scene::PEG_WIDTH_MM,
        pose.angle,
    )
    .expect("footprint");
    let coverage = layout.coverage(&footprint);
    let full = layout.taxel_area_mm2() - 1e-9;
    for on in &frames {
        for t in coverage.iter().filter(|t| t.area_mm2 >= full) {
            assert!(
                on.contains(&(t.row, t.col)),
                "fully covered taxel ({},{}) is off",
                t.row,
                t.col
            );
        }
        for (r, c) in on {
            assert!(
                coverage.iter().any(|t| (t.row, t.col) == (*r, *c)),
                "untouched taxel ({r},{c}) is on"
            );
        }
    }
}
