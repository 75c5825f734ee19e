//! Procedures that drive a scanner for calibration (`reorient calibrate`): reading
//! frames past the other events, a threshold sweep (step the comparator's level through
//! SetThreshold and measure the contact area at each), and the creep hold tests (raw
//! levels, or the comparator's areas under a cycle of levels). The calibration maths
//! itself is `tactile::calibration`'s; this only moves the device and collects.

use super::{Frame, LifecycleState, ScanError, ScanEvent, Scanner};
use crate::tactile::calibration::creep_area::AreaSample;
use crate::tactile::calibration::{HoldRecorder, SweepPoint};

/// Why a hold test stopped short.
#[derive(Debug, thiserror::Error)]
pub enum HoldTestError {
    #[error(transparent)]
    Scan(#[from] ScanError),
    #[error("its frames carry no raw levels (a comparator-only device, or a bit-mode recording)")]
    NoRawLevels,
}

/// The hold test on raw levels, with scanning active: every frame's levels into
/// `recorder` (appendix 2.2: each loaded taxel's level against its time under load) until
/// `duration_s` of device time has passed since the first frame, or the source ends.
pub fn record_hold_levels<S: Scanner + ?Sized>(
    scanner: &mut S,
    duration_s: f64,
    recorder: &mut HoldRecorder,
) -> Result<(), HoldTestError> {
    let mut first_s = None;
    while let Some(frame) = next_frame(scanner)? {
        let t0 = *first_s.get_or_insert(frame.device_time_s);
        let levels = frame.raw.as_deref().ok_or(HoldTestError::NoRawLevels)?;
        recorder.note(frame.device_time_s, levels);
        if frame.device_time_s - t0 >= duration_s {
            break;
        }
    }
    Ok(())
}

/// The comparator-only hold test's samples, with scanning active: the threshold set to
/// each of `levels` in turn, one frame each, until `duration_s` under load (device time
/// since `onset_s`) or the source ends. Only frames scanned at the level asked for count.
pub fn record_hold_areas<S: Scanner + ?Sized>(
    scanner: &mut S,
    levels: &[u8],
    onset_s: f64,
    duration_s: f64,
) -> Result<Vec<AreaSample>, ScanError> {
    let mut hold = Vec::new();
    for &level in levels.iter().cycle() {
        scanner.set_threshold(level)?;
        let Some(frame) = next_frame(scanner)? else {
            break;
        };
        let loaded_s = frame.device_time_s - onset_s;
        if frame.threshold == level {
            hold.push(AreaSample {
                loaded_s,
                level,
                area: frame.on_count() as f64,
            });
        }
        if loaded_s >= duration_s {
            break;
        }
    }
    Ok(hold)
}

/// After SetThreshold, at most this many frames may still carry the old level (frames
/// already in flight on a link) before the sweep gives up on the device.
pub const MAX_FRAMES_TO_TAKE_EFFECT: usize = 64;

/// The next frame, passing over connection, statistics and error events; from the error
/// state it recovers (with the backend's backoff). `Ok(None)`: the source has ended.
pub fn next_frame<S: Scanner + ?Sized>(scanner: &mut S) -> Result<Option<Frame>, ScanError> {
    loop {
        match scanner.next_event()? {
            None => return Ok(None),
            Some(ScanEvent::Frame(frame)) => return Ok(Some(frame)),
            Some(_) if scanner.state() == LifecycleState::Error => scanner.recover()?,
            Some(_) => {}
        }
    }
}

/// The mean number of taxels on over `frames_per_level` frames at each of `levels`.
/// Only frames scanned at the level asked for count.
pub fn sweep_areas<S: Scanner + ?Sized>(
    scanner: &mut S,
    levels: &[u8],
    frames_per_level: usize,
) -> Result<Vec<SweepPoint>, ScanError> {
    let frames_per_level = frames_per_level.max(1);
    let mut out = Vec::with_capacity(levels.len());
    for &level in levels {
        scanner.set_threshold(level)?;
        let (mut counted, mut stale, mut on) = (0usize, 0usize, 0usize);
        while counted < frames_per_level {
            let frame = next_frame(scanner)?.ok_or_else(|| {
                ScanError::Unsupported("the sensor's frames ended during the sweep".into())
            })?;
            if frame.threshold == level {
                counted += 1;
                on += frame.on_count();
            } else {
                stale += 1;
                if stale > MAX_FRAMES_TO_TAKE_EFFECT {
                    return Err(ScanError::Unsupported(format!(
                        "the threshold stayed at {} after asking for {level}: this sensor's threshold cannot be swept (a recording cannot be re-thresholded)",
                        frame.threshold
                    )));
                }
            }
        }
        out.push(SweepPoint {
            level,
            area: on as f64 / counted as f64,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scan::ScanSettings;
    use crate::scan::VirtualClock;
    use crate::scan::sim::{SimConfig, SimScanner, default_scene};
    use crate::tactile::calibration::onset::DEFAULT_TOUCHED_LEVEL;
    use reorient_sensor::protocol::FrameMode;

    fn scanning(mode: FrameMode) -> SimScanner<VirtualClock> {
        let config = SimConfig::seeded(1);
        let mut scanner = SimScanner::new(
            config,
            Box::new(default_scene(config.layout)),
            VirtualClock::new(),
        )
        .unwrap();
        scanner.configure().unwrap();
        scanner
            .activate(ScanSettings {
                rate_hz: 100,
                threshold: 27,
                mode,
            })
            .unwrap();
        scanner
    }

    #[test]
    fn a_raw_hold_records_every_frame_for_its_duration_and_bits_are_refused() {
        let mut recorder = HoldRecorder::new(44 * 44, DEFAULT_TOUCHED_LEVEL);
        record_hold_levels(&mut scanning(FrameMode::Raw), 0.5, &mut recorder).unwrap();
        // 100 frames/s from the first frame's time to 0.5 s past it, both counted.
        assert_eq!(recorder.frames(), 51);
        assert!(
            recorder.loaded_taxels() > 100,
            "{}",
            recorder.loaded_taxels()
        );
        let refused = record_hold_levels(&mut scanning(FrameMode::Bits), 0.5, &mut recorder);
        assert!(
            matches!(refused, Err(HoldTestError::NoRawLevels)),
            "{refused:?}"
        );
    }

    #[test]
    fn an_area_hold_keeps_only_frames_at_the_level_asked() {
        let mut scanner = scanning(FrameMode::Bits);
        let hold = record_hold_areas(&mut scanner, &[20, 30], 0.0, 0.3).unwrap();
        assert!(!hold.is_empty());
        assert!(
            hold.iter().all(|s| s.level == 20 || s.level == 30),
            "{hold:?}"
        );
        assert!(hold.windows(2).all(|w| w[0].loaded_s < w[1].loaded_s));
        assert!(hold.last().unwrap().loaded_s >= 0.3);
    }
}
