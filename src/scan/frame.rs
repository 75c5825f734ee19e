//! One tactile frame as the host hands it on, whatever backend it came from.
//!
//! The bit image is packed as the wire's mode 0 (docs/protocol.md, "Frame"): taxel
//! `k = row·cols + col` is bit `k % 8` (LSB first) of byte `k / 8`; a set bit means the
//! comparator fired (the taxel's level reached the threshold). A raw frame (mode 1) keeps
//! its 8-bit levels too, and its bit image is "level ≥ threshold", the protocol's rule.

use reorient_sensor::protocol::frame::pack_bits;
use reorient_sensor::protocol::{Frame as WireFrame, FrameMode};

/// A frame with its sequence numbers and timestamps.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Frames this scanner has handed on before this one, from 0 at configure.
    pub seq: u64,
    /// The device's own `seq` of the message (wire seq; a Frame shares the count with the
    /// device's other messages, so it is not dense).
    pub device_seq: u16,
    /// When the scan of the frame began on the device's clock, s since the device booted
    /// (the wire's `t_us`, unwrapped across its 2^32 µs wrap).
    pub device_time_s: f64,
    /// When the host received the frame, s since the scanner started.
    pub host_time_s: f64,
    pub rows: u8,
    pub cols: u8,
    /// The comparator threshold level in force when the frame was scanned.
    pub threshold: u8,
    /// The bit image, packed as mode 0.
    pub bits: Vec<u8>,
    /// The raw 8-bit levels, row-major, when the device sent them (mode 1).
    pub raw: Option<Vec<u8>>,
}

/// Where a frame sits in time and sequence: everything but the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameStamp {
    pub seq: u64,
    pub device_seq: u16,
    pub device_time_s: f64,
    pub host_time_s: f64,
}

impl Frame {
    /// The contact image of this frame, for the pose estimator: with the raw levels
    /// when the device sent them (the pose is then fitted to the levels, see
    /// `tactile::grey_pose`), its bits "level ≥ threshold" as on the wire.
    pub fn contact_image(
        &self,
    ) -> Result<crate::tactile::ContactImage, crate::tactile::ImageError> {
        match &self.raw {
            Some(raw) if self.threshold > 0 => {
                crate::tactile::ContactImage::from_raw(raw.clone(), self.threshold)
            }
            _ => {
                let bits = (0..self.taxel_count()).map(|k| self.is_on(k)).collect();
                crate::tactile::ContactImage::from_bits(bits)
            }
        }
    }

    /// A frame from a decoded wire frame: the bit image as sent (mode 0) or computed from
    /// the levels against the frame's threshold (mode 1).
    pub fn from_wire(stamp: FrameStamp, wire: &WireFrame<'_>) -> Self {
        let raw = match wire.mode() {
            FrameMode::Bits => None,
            FrameMode::Raw => Some(wire.data().to_vec()),
        };
        let bits = match wire.mode() {
            FrameMode::Bits => wire.data().to_vec(),
            FrameMode::Raw => packed((0..wire.taxel_count()).map(|k| wire.is_on(k))),
        };
        Self {
            seq: stamp.seq,
            device_seq: stamp.device_seq,
            device_time_s: stamp.device_time_s,
            host_time_s: stamp.host_time_s,
            rows: wire.rows(),
            cols: wire.cols(),
            threshold: wire.threshold(),
            bits,
            raw,
        }
    }

    /// Number of taxels, `rows·cols`.
    pub fn taxel_count(&self) -> usize {
        usize::from(self.rows) * usize::from(self.cols)
    }

    /// Whether taxel `k` (row-major) is on; `false` past the last taxel.
    pub fn is_on(&self, k: usize) -> bool {
        k < self.taxel_count() && self.bits.get(k / 8).is_some_and(|b| b >> (k % 8) & 1 == 1)
    }

    /// Taxels on.
    pub fn on_count(&self) -> usize {
        (0..self.taxel_count()).filter(|&k| self.is_on(k)).count()
    }

    /// The `(row, col)` of every taxel on, row-major.
    pub fn on_taxels(&self) -> Vec<(u8, u8)> {
        let cols = usize::from(self.cols.max(1));
        (0..self.taxel_count())
            .filter(|&k| self.is_on(k))
            .map(|k| ((k / cols) as u8, (k % cols) as u8))
            .collect()
    }

    /// The bit image of the levels against another threshold (raw frames only).
    pub fn rethresholded(&self, level: u8) -> Option<Frame> {
        let raw = self.raw.as_ref()?;
        Some(Frame {
            threshold: level,
            bits: packed(raw.iter().map(|&l| l >= level)),
            ..self.clone()
        })
    }

    /// Everything but the timestamps and the device's own seq: what two backends looking
    /// at the same scene must agree on.
    pub fn same_image(&self, other: &Frame) -> bool {
        (self.rows, self.cols, self.threshold, &self.bits, &self.raw)
            == (
                other.rows,
                other.cols,
                other.threshold,
                &other.bits,
                &other.raw,
            )
    }
}

/// Bits packed as mode 0.
pub fn packed(bits: impl ExactSizeIterator<Item = bool>) -> Vec<u8> {
    let mut out = vec![0u8; bits.len().div_ceil(8)];
    pack_bits(bits, &mut out);
    out
}

/// Unwraps the wire's 32-bit µs device clock into seconds; a reboot starts it again.
#[derive(Debug, Clone, Copy, Default)]
pub struct DeviceClock {
    last_us: Option<u32>,
    wraps: u64,
}

impl DeviceClock {
    /// The device time of `t_us`, s, assuming messages come in order and less than one
    /// wrap (71.6 min) apart.
    pub fn seconds(&mut self, t_us: u32) -> f64 {
        if self.last_us.is_some_and(|last| t_us < last) {
            self.wraps += 1;
        }
        self.last_us = Some(t_us);
        ((self.wraps << 32) + u64::from(t_us)) as f64 / 1e6
    }

    /// The device rebooted: its clock starts from 0 again.
    pub fn restart(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_frames_get_the_protocols_bit_image() {
        let levels = [10u8, 200, 128, 127];
        let wire = WireFrame::new(2, 2, FrameMode::Raw, 128, &levels).unwrap();
        let stamp = FrameStamp {
            seq: 0,
            device_seq: 3,
            device_time_s: 0.0,
            host_time_s: 0.0,
        };
        let frame = Frame::from_wire(stamp, &wire);
        assert_eq!(frame.on_taxels(), vec![(0, 1), (1, 0)]);
        assert_eq!(frame.bits, vec![0b0110]);
        let lower = frame.rethresholded(11).unwrap();
        assert_eq!(lower.on_count(), 3);
    }

    #[test]
    fn device_clock_unwraps() {
        let mut clock = DeviceClock::default();
        assert_eq!(clock.seconds(u32::MAX - 999_999), 4_293_967_296.0 / 1e6);
        let after = clock.seconds(1_000);
        assert!((after - (4294.967296 + 0.001)).abs() < 1e-9, "{after}");
        clock.restart();
        assert_eq!(clock.seconds(2_000_000), 2.0);
    }
}
