//! `reorient decode`: a capture built with the protocol encoder, damaged in known ways,
//! decodes to exactly its intact frames, and the statistics count the damage.

use crate::common;

use reorient_sensor::protocol::{Encoder, Frame, FrameMode, Message, frame::pack_bits};

fn capture_path(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("reorient-decode-{}-{name}", std::process::id()))
}

fn reorient(args: &[&str]) -> std::process::Output {
    common::reorient_command()
        .args(args)
        .output()
        .expect("run reorient")
}

#[test]
fn decodes_frames_and_counts_the_damage() {
    // 44x44 frames with taxel k on where k % (i + 3) == 0
    let mut encoder = Encoder::new();
    let mut capture = Vec::new();
    let mut expected = Vec::new();
    for i in 0..6u32 {
        let on = |k: usize| k.is_multiple_of(i as usize + 3);
        let mut data = [0u8; 242];
        pack_bits((0..1936).map(on), &mut data);
        let frame = Frame::new(44, 44, FrameMode::Bits, 77, &data).expect("frame");
        let mut bytes = encoder
            .encode_to_vec(i * 25_000, Message::Frame(frame))
            .expect("encode");
        match i {
            1 => bytes[100] ^= 0x01, // a bit flip
            3 => continue,           // lost on the way
            _ => expected.push((
                i,
                (0..1936)
                    .filter(|&k| on(k))
                    .map(|k| [k / 44, k % 44])
                    .collect::<Vec<_>>(),
            )),
        }
        capture.extend(bytes);
        if i == 4 {
            capture.extend([0x13, 0x37, 0x00, 0xFF, 0xFE]); // garbage
        }
    }
    let path = capture_path("ok.bin");
    std::fs::write(&path, &capture).expect("write capture");
    let out = reorient(&["decode", path.to_str().expect("utf-8 path"), "--json"]);
    let _ = std::fs::remove_file(&path);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON document");
    let frames = doc["frames"].as_array().expect("frames");
    assert_eq!(frames.len(), expected.len());
    for (frame, (seq, on)) in frames.iter().zip(&expected) {
        assert_eq!(frame["seq"], *seq);
        assert_eq!(frame["t_us"], seq * 25_000);
        assert_eq!(frame["mode"], 0);
        assert_eq!(frame["threshold"], 77);
        let got: Vec<[usize; 2]> = serde_json::from_value(frame["on"].clone()).expect("on pairs");
        assert_eq!(&got, on);
    }
    let stats = &doc["stats"];
    // the flipped bit lands in frame data: a CRC error
    assert_eq!(stats["crc_errors"], 1, "{stats}");
    // the garbage makes two pieces, `13 37` before its 0x00 and `ff fe` up to the next
    // frame's opening delimiter; both are invalid COBS (their code bytes point past the end)
    assert_eq!(stats["cobs_errors"], 2, "{stats}");
    assert_eq!(stats["length_errors"], 0, "{stats}");
    assert_eq!(stats["lost"], 2, "{stats}");
}

#[test]
fn a_missing_capture_is_a_clear_error() {
    let out = reorient(&["decode", "/nonexistent/capture.bin"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("error: reading capture /nonexistent/capture.bin"),
        "{err}"
    );
}
