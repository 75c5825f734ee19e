//! Channel messages back to telemetry records: the one decoding of the stream, for a
//! recording read back ([`super::reader`]) and for a live stream (`crate::live::attach`).
//!
//! Every record channel's message is one record ([`decode_record`]). A frame comes as up
//! to three messages ([`super::encode`]): its stamp on `/tactile/frame`, its bits on
//! `/tactile/bits` and, when the stamp says `has_raw`, its raw levels on `/tactile/raw`,
//! all with the same log time — and, in a recording, the same MCAP sequence number (the
//! live protocol carries none, so there the log time alone ties them). The [`Decoder`]
//! holds the parts of each frame until the last one comes, in whatever order they come,
//! then gives the frame; a frame still missing parts is incomplete.

use std::collections::BTreeMap;

use super::channels::Channel;
use super::encode::{FrameStamp, decode_image, decode_record};
use crate::telemetry::Telemetry;
use crate::telemetry::records::FrameRecord;

/// A message that does not decode, with its channel.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {reason}", channel.topic())]
pub struct DecodeError {
    pub channel: Channel,
    pub reason: String,
}

/// What ties a frame's parts together: their log time (ns) and, in a recording, their
/// MCAP sequence number.
pub type PartKey = (u64, Option<u32>);

/// The parts of one frame received so far.
#[derive(Debug, Clone, Default)]
struct FrameParts {
    stamp: Option<FrameStamp>,
    bits: Option<Vec<u8>>,
    raw: Option<Vec<u8>>,
}

/// Messages in, records out.
#[derive(Debug, Clone)]
pub struct Decoder {
    pending: BTreeMap<PartKey, FrameParts>,
    /// Frames that may wait for their parts at once; beyond it the oldest is given up.
    limit: usize,
    /// Frames given up with their stamp but not all their parts.
    given_up: u64,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    /// A decoder that waits for any frame's parts as long as it takes (a recording, read
    /// whole).
    pub fn new() -> Self {
        Self::bounded(usize::MAX)
    }

    /// A decoder that keeps at most `limit` (≥ 1) frames waiting for their parts, giving
    /// up the oldest (a live stream, where a part lost in a slow client's queue never
    /// comes).
    pub fn bounded(limit: usize) -> Self {
        Self {
            pending: BTreeMap::new(),
            limit: limit.max(1),
            given_up: 0,
        }
    }

    /// The record a message completes, if any: a record channel's message at once, a
    /// frame once its last part has come. `None` for the scene's and the overlay's
    /// messages, which are drawn from records and not read back.
    pub fn message(
        &mut self,
        channel: Channel,
        key: PartKey,
        data: &[u8],
    ) -> Result<Option<Telemetry>, DecodeError> {
        let bad = |channel: Channel| move |reason: String| DecodeError { channel, reason };
        match channel {
            Channel::Frame => {
                let stamp: FrameStamp =
                    serde_json::from_slice(data).map_err(|e| bad(channel)(e.to_string()))?;
                self.parts(key).stamp = Some(stamp);
            }
            Channel::Bits => self.parts(key).bits = Some(data.to_vec()),
            Channel::Raw => self.parts(key).raw = Some(data.to_vec()),
            _ => return decode_record(channel, data).map_err(bad(channel)),
        }
        self.complete(key)
    }

    /// Frames that came with their stamp but not all their parts: given up, or still
    /// waiting.
    pub fn incomplete(&self) -> u64 {
        let waiting = self.pending.values().filter(|p| p.stamp.is_some()).count();
        self.given_up + waiting as u64
    }

    fn parts(&mut self, key: PartKey) -> &mut FrameParts {
        if !self.pending.contains_key(&key)
            && self.pending.len() >= self.limit
            && let Some((_, oldest)) = self.pending.pop_first()
            && oldest.stamp.is_some()
        {
            self.given_up += 1;
        }
        self.pending.entry(key).or_default()
    }

    /// The frame of `key` when all its parts are in.
    fn complete(&mut self, key: PartKey) -> Result<Option<Telemetry>, DecodeError> {
        let ready = self.pending.get(&key).is_some_and(|p| {
            p.bits.is_some()
                && p.stamp
                    .as_ref()
                    .is_some_and(|s| !s.has_raw || p.raw.is_some())
        });
        if !ready {
            return Ok(None);
        }
        let Some(FrameParts {
            stamp: Some(stamp),
            bits: Some(bits),
            raw,
        }) = self.pending.remove(&key)
        else {
            return Ok(None);
        };
        let image = |data: &[u8], channel: Channel| {
            decode_image(data, stamp.rows, stamp.cols)
                .map_err(|reason| DecodeError { channel, reason })
        };
        let bits = image(&bits, Channel::Bits)?
            .into_iter()
            .map(|v| u8::from(v != 0))
            .collect();
        let raw = match (&raw, stamp.has_raw) {
            (Some(raw), true) => Some(image(raw, Channel::Raw)?),
            _ => None,
        };
        Ok(Some(Telemetry::Frame(FrameRecord {
            t: stamp.t,
            seq: stamp.seq,
            rows: stamp.rows,
            cols: stamp.cols,
            threshold: stamp.threshold,
            bits,
            raw,
        })))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::encode::encode;

    fn frame(t: f64, seq: u64, raw: bool) -> FrameRecord {
        FrameRecord {
            t,
            seq,
            rows: 2,
            cols: 2,
            threshold: 27,
            bits: vec![1, 0, 0, 1],
            raw: raw.then(|| vec![90, 3, 4, 80]),
        }
    }

    #[test]
    fn a_frame_is_given_once_its_last_part_comes_in_any_order() {
        for raw in [false, true] {
            let record = Telemetry::Frame(frame(0.5, 3, raw));
            let mut messages = encode(&record).unwrap();
            messages.reverse();
            let mut decoder = Decoder::new();
            let mut out = Vec::new();
            for m in &messages {
                let key = (m.log_time_ns, Some(m.sequence));
                out.extend(decoder.message(m.channel, key, &m.data).unwrap());
            }
            assert_eq!(out, [record]);
            assert_eq!(decoder.incomplete(), 0);
        }
    }

    #[test]
    fn a_bounded_decoder_gives_up_the_oldest_frame_missing_a_part() {
        let mut decoder = Decoder::bounded(1);
        let first = encode(&Telemetry::Frame(frame(0.1, 1, true))).unwrap();
        let second = encode(&Telemetry::Frame(frame(0.2, 2, false))).unwrap();
        // The first frame's raw levels never come.
        for m in first.iter().filter(|m| m.channel != Channel::Raw) {
            assert_eq!(
                decoder.message(m.channel, (m.log_time_ns, None), &m.data),
                Ok(None)
            );
        }
        let mut out = Vec::new();
        for m in &second {
            out.extend(
                decoder
                    .message(m.channel, (m.log_time_ns, None), &m.data)
                    .unwrap(),
            );
        }
        assert_eq!(out, [Telemetry::Frame(frame(0.2, 2, false))]);
        assert_eq!(decoder.incomplete(), 1);
    }

    #[test]
    fn a_part_that_does_not_decode_names_its_channel() {
        let mut decoder = Decoder::new();
        let stamp = encode(&Telemetry::Frame(frame(0.1, 1, false))).unwrap();
        let key = (stamp[0].log_time_ns, None);
        assert_eq!(
            decoder.message(Channel::Frame, key, &stamp[0].data),
            Ok(None)
        );
        let err = decoder
            .message(Channel::Bits, key, b"{}")
            .expect_err("not an image");
        assert_eq!(err.channel, Channel::Bits);
        assert_eq!(
            decoder
                .message(Channel::Cycle, key, b"garbage")
                .expect_err("not a cycle")
                .channel,
            Channel::Cycle
        );
    }
}
