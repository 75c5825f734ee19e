//! The telemetry stream: every stage publishes its output; observers (the dashboard, the
//! recorder) subscribe. The loop never blocks on an observer: a subscriber that falls
//! behind loses its oldest records, and counts them (ARCHITECTURE.md, data flow).
//!
//! Each subscription is a bounded crossbeam channel. The publisher also holds a receiving
//! end of it (crossbeam channels are multi-consumer), so when the channel is full it can
//! take out the oldest record itself and put the new one in.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use crossbeam_channel::{Receiver, Sender, TrySendError, bounded};

/// The publishing side.
#[derive(Debug)]
pub struct TelemetryBus<T> {
    subscribers: Vec<Subscription<T>>,
}

#[derive(Debug)]
struct Subscription<T> {
    sender: Sender<T>,
    oldest: Receiver<T>,
    dropped: Arc<AtomicU64>,
}

/// The observing side: records in order, and how many were dropped because it fell behind.
#[derive(Debug, Clone)]
pub struct TelemetrySubscriber<T> {
    pub receiver: Receiver<T>,
    dropped: Arc<AtomicU64>,
}

impl<T> TelemetrySubscriber<T> {
    /// Records this subscriber lost by falling behind.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

impl<T: Clone> Default for TelemetryBus<T> {
    fn default() -> Self {
        Self {
            subscribers: Vec::new(),
        }
    }
}

impl<T: Clone> TelemetryBus<T> {
    pub fn new() -> Self {
        Self::default()
    }

    /// A new subscriber that keeps up to `capacity` (≥ 1) records waiting.
    pub fn subscribe(&mut self, capacity: usize) -> TelemetrySubscriber<T> {
        let (sender, receiver) = bounded(capacity.max(1));
        let dropped = Arc::new(AtomicU64::new(0));
        self.subscribers.push(Subscription {
            sender,
            oldest: receiver.clone(),
            dropped: dropped.clone(),
        });
        TelemetrySubscriber { receiver, dropped }
    }

    /// Hand `record` to every subscriber without waiting; a full subscriber loses its
    /// oldest record. Subscribers that have gone away (every clone dropped: only the bus
    /// still holds their drop counter) are forgotten.
    pub fn publish(&mut self, record: &T) {
        self.subscribers.retain(|sub| {
            if Arc::strong_count(&sub.dropped) == 1 {
                return false;
            }
            let mut item = record.clone();
            loop {
                match sub.sender.try_send(item) {
                    Ok(()) => return true,
                    Err(TrySendError::Disconnected(_)) => return false,
                    Err(TrySendError::Full(back)) => {
                        if sub.oldest.try_recv().is_ok() {
                            sub.dropped.fetch_add(1, Ordering::Relaxed);
                        }
                        item = back;
                    }
                }
            }
        });
    }

    /// Records every subscriber lost by falling behind, in all.
    pub fn dropped_total(&self) -> u64 {
        self.subscribers
            .iter()
            .map(|sub| sub.dropped.load(Ordering::Relaxed))
            .sum()
    }

    /// How many subscribers are listening.
    pub fn subscribers(&self) -> usize {
        self.subscribers.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slow_subscriber_loses_the_oldest_and_counts_them() {
        let mut bus = TelemetryBus::new();
        let slow = bus.subscribe(3);
        let fast = bus.subscribe(100);
        for i in 0..10 {
            bus.publish(&i);
        }
        let got: Vec<i32> = slow.receiver.try_iter().collect();
        assert_eq!(got, vec![7, 8, 9]);
        assert_eq!(slow.dropped(), 7);
        assert_eq!(fast.receiver.try_iter().count(), 10);
        assert_eq!(fast.dropped(), 0);
    }

    #[test]
    fn departed_subscribers_are_forgotten() {
        let mut bus = TelemetryBus::new();
        let keep = bus.subscribe(4);
        drop(bus.subscribe(4));
        bus.publish(&1u8);
        assert_eq!(bus.subscribers(), 1);
        assert_eq!(keep.receiver.try_recv(), Ok(1));
    }
}
