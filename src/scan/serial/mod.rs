//! The `serial` backend: the tactile wire protocol (docs/protocol.md) over a serial device
//! opened by path at a baud rate (`serialport`, default features off).
//!
//! - configure: open (refusing a missing path or a busy port), wait for the Hello the
//!   device sends at boot, check it is 44×44;
//! - activate: SetThreshold then Start; frames follow; the decoder drops damaged messages
//!   (COBS, length, CRC-32C) and counts them with the `seq` gaps, so a frame handed on is
//!   always intact;
//! - a Hello mid-session is a reboot: reported as [`ScanEvent::Connected`] with
//!   `reboot`, and the settings are sent again (a rebooted device is idle);
//! - a read error or end of stream is a hang-up, and no frame for the stall timeout is a
//!   stall: both are reported and leave the scanner in the error state; `recover` reopens
//!   the path with backoff (a device that comes back at the same path, e.g. a udev
//!   symlink, is found again), pings it, and restores the settings.

pub mod port;

use std::collections::VecDeque;
use std::time::Duration;

use reorient_sensor::protocol::{LinkStats, Message, Ping};

use self::port::{ReadOutcome, SerialLink};
use super::lifecycle::ScannerLifecycle;
use super::rate::{RateMeter, StatsTick};
use super::wire::{CommandEncoder, Incoming, WireReceiver};
use super::{
    Backoff, Clock, Hello, LifecycleState, RealClock, ScanError, ScanEvent, ScanSettings,
    ScanStats, Scanner, check_dimensions,
};

/// Where and how to reach the device.
#[derive(Debug, Clone, PartialEq)]
pub struct SerialConfig {
    pub path: String,
    pub baud: u32,
    /// How long one read waits for bytes.
    pub read_timeout: Duration,
    /// How long configure (and a reconnect) waits for the device to speak, s.
    pub hello_timeout_s: f64,
    /// No frame for this long while active is a stall, s; `None`: 25 frame periods, at
    /// least 0.25 s.
    pub stall_timeout_s: Option<f64>,
    pub backoff: Backoff,
}

impl SerialConfig {
    /// The defaults for `path` at `baud`.
    pub fn new(path: &str, baud: u32) -> Self {
        Self {
            path: path.into(),
            baud,
            read_timeout: Duration::from_millis(10),
            hello_timeout_s: 1.0,
            stall_timeout_s: None,
            backoff: Backoff::default(),
        }
    }

    fn stall_timeout(&self, rate_hz: u16) -> f64 {
        self.stall_timeout_s
            .unwrap_or_else(|| (25.0 / f64::from(rate_hz.max(1))).max(0.25))
    }
}

/// What a stretch of received bytes showed.
#[derive(Debug, Clone, Copy, Default)]
struct Heard {
    hello: bool,
    anything: bool,
}

/// The serial scanner.
pub struct SerialScanner {
    config: SerialConfig,
    link: Option<SerialLink>,
    receiver: WireReceiver,
    commands: CommandEncoder,
    clock: RealClock,
    /// The device's latest Hello.
    hello: Option<Hello>,
    life: ScannerLifecycle,
    settings: ScanSettings,
    /// Whether scanning should resume after a reconnect.
    scanning: bool,
    seq: u64,
    last_frame_s: f64,
    stats: ScanStats,
    reported_link: LinkStats,
    meter: RateMeter,
    tick: StatsTick,
    pending: VecDeque<ScanEvent>,
    buf: Vec<u8>,
}

impl SerialScanner {
    pub fn new(config: SerialConfig) -> Self {
        Self {
            config,
            link: None,
            receiver: WireReceiver::new(),
            commands: CommandEncoder::default(),
            clock: RealClock::start(),
            hello: None,
            life: ScannerLifecycle::default(),
            settings: ScanSettings::default(),
            scanning: false,
            seq: 0,
            last_frame_s: 0.0,
            stats: ScanStats::default(),
            reported_link: LinkStats::default(),
            meter: RateMeter::default(),
            tick: StatsTick::default(),
            pending: VecDeque::new(),
            buf: vec![0; 4096],
        }
    }

    fn open(&mut self) -> Result<(), ScanError> {
        let link = SerialLink::open(
            &self.config.path,
            self.config.baud,
            self.config.read_timeout,
        )?;
        self.link = Some(link);
        self.receiver.reset_partial();
        Ok(())
    }

    fn send(&mut self, bytes: &[u8]) -> Result<(), ScanError> {
        match self.link.as_mut() {
            Some(link) => link.write_all(bytes),
            None => Err(ScanError::HungUp {
                path: self.config.path.clone(),
                reason: "not open".into(),
            }),
        }
    }

    /// One read: decode what came and handle it.
    fn pump(&mut self) -> Result<Heard, ScanError> {
        let Some(link) = self.link.as_mut() else {
            return Err(ScanError::HungUp {
                path: self.config.path.clone(),
                reason: "not open".into(),
            });
        };
        let n = match link.read(&mut self.buf)? {
            ReadOutcome::Bytes(n) => n,
            ReadOutcome::Nothing => return Ok(Heard::default()),
        };
        let now = self.clock.now_s();
        let incoming = self.receiver.push(&self.buf[..n], now);
        let mut heard = Heard::default();
        for message in incoming {
            heard.anything = true;
            heard.hello |= matches!(message, Incoming::Hello(_));
            self.handle(message, now)?;
        }
        Ok(heard)
    }

    fn handle(&mut self, message: Incoming, now: f64) -> Result<(), ScanError> {
        match message {
            Incoming::Hello(hello) => {
                check_dimensions(&hello)?;
                self.hello = Some(hello);
                let reboot = self.life.state() != LifecycleState::Unconfigured;
                self.pending
                    .push_back(ScanEvent::Connected { hello, reboot });
                if reboot && self.scanning {
                    // a rebooted device is idle: tell it again
                    let bytes = self.commands.start(self.settings, now)?;
                    self.send(&bytes)?;
                    self.last_frame_s = now;
                }
            }
            Incoming::Frame(mut frame) => {
                if (frame.rows, frame.cols) != (super::ARRAY_ROWS, super::ARRAY_COLS) {
                    self.stats.discarded += 1;
                    return Ok(());
                }
                frame.seq = self.seq;
                self.seq += 1;
                self.stats.frames += 1;
                self.last_frame_s = now;
                self.meter.note(now);
                self.stats.achieved_rate_hz = self.meter.rate_hz();
                self.pending.push_back(ScanEvent::Frame(frame));
            }
            Incoming::Refused(error) => {
                self.pending
                    .push_back(ScanEvent::Error(ScanError::DeviceRefused(format!(
                        "{:?} of message type {:#04x} seq {}",
                        error.code, error.rejected_type, error.rejected_seq
                    ))));
            }
            Incoming::Status(_) => {}
        }
        Ok(())
    }

    /// Read until the device has spoken (a Hello when `need_hello`) or `timeout_s` passed.
    fn await_device(&mut self, timeout_s: f64, need_hello: bool) -> Result<Heard, ScanError> {
        let until = self.clock.now_s() + timeout_s;
        let mut heard = Heard::default();
        while self.clock.now_s() < until {
            let h = self.pump()?;
            heard.hello |= h.hello;
            heard.anything |= h.anything;
            if heard.hello || (heard.anything && !need_hello) {
                break;
            }
        }
        Ok(heard)
    }

    /// The link failed: drop it, report, go to the error state.
    fn fail(&mut self, error: ScanError) -> ScanEvent {
        self.link = None;
        self.life.set(LifecycleState::Error);
        match error {
            ScanError::HungUp { reason, .. } => ScanEvent::Disconnected { reason },
            other => ScanEvent::Error(other),
        }
    }

    fn link_stats_changed(&mut self) -> bool {
        let now = self.receiver.stats();
        let old = self.reported_link;
        let changed =
            (now.dropped(), now.lost, now.restarts) != (old.dropped(), old.lost, old.restarts);
        self.stats.link = now;
        changed
    }

    /// One reconnect attempt: open, ping, hear the device, restore the settings.
    fn reconnect_once(&mut self) -> Result<(), ScanError> {
        self.open()?;
        let ping = self.commands.encode(
            Message::Ping(Ping {
                token: self.stats.reconnects as u32 + 1,
            }),
            self.clock.now_s(),
        )?;
        self.send(&ping)?;
        let heard = self.await_device(self.config.hello_timeout_s, false)?;
        if !heard.anything {
            self.link = None;
            return Err(ScanError::NoHello {
                path: self.config.path.clone(),
                waited_s: self.config.hello_timeout_s,
            });
        }
        if self.scanning {
            let bytes = self.commands.start(self.settings, self.clock.now_s())?;
            self.send(&bytes)?;
        }
        Ok(())
    }
}

impl Scanner for SerialScanner {
    fn configure(&mut self) -> Result<Hello, ScanError> {
        self.life
            .require("configure", &[LifecycleState::Unconfigured])?;
        self.open()?;
        let waited = self.config.hello_timeout_s;
        let heard = self.await_device(waited, true);
        match (heard, self.hello) {
            (Ok(h), Some(hello)) if h.hello => {
                self.life.set(LifecycleState::Inactive);
                Ok(hello)
            }
            (Err(e), _) => {
                self.link = None;
                Err(e)
            }
            _ => {
                self.link = None;
                self.pending.clear();
                Err(ScanError::NoHello {
                    path: self.config.path.clone(),
                    waited_s: waited,
                })
            }
        }
    }

    fn activate(&mut self, settings: ScanSettings) -> Result<(), ScanError> {
        self.life.require("activate", &[LifecycleState::Inactive])?;
        if let Some(hello) = self.hello {
            settings.check_rate(hello.max_rate_hz)?;
        }
        let bytes = self.commands.start(settings, self.clock.now_s())?;
        self.send(&bytes)?;
        self.settings = settings;
        self.scanning = true;
        self.last_frame_s = self.clock.now_s();
        self.life.set(LifecycleState::Active);
        Ok(())
    }

    fn deactivate(&mut self) -> Result<(), ScanError> {
        self.life.deactivate()?;
        self.scanning = false;
        let bytes = self.commands.encode(Message::Stop, self.clock.now_s())?;
        self.send(&bytes)
    }

    fn set_threshold(&mut self, level: u8) -> Result<(), ScanError> {
        self.life.require_configured("set the threshold")?;
        self.settings.threshold = level;
        let bytes = self
            .commands
            .encode(Message::SetThreshold(level), self.clock.now_s())?;
        self.send(&bytes)
    }

    fn next_event(&mut self) -> Result<Option<ScanEvent>, ScanError> {
        loop {
            if let Some(event) = self.pending.pop_front() {
                return Ok(Some(event));
            }
            self.life.require_configured("read events")?;
            if let Err(e) = self.pump() {
                return Ok(Some(self.fail(e)));
            }
            let now = self.clock.now_s();
            let silent = now - self.last_frame_s;
            if self.life.state() == LifecycleState::Active
                && silent > self.config.stall_timeout(self.settings.rate_hz)
            {
                return Ok(Some(self.fail(ScanError::Stalled { seconds: silent })));
            }
            if self.link_stats_changed() || self.tick.due(now) {
                self.reported_link = self.stats.link;
                self.pending.push_back(ScanEvent::Stats(self.stats));
            }
        }
    }

    fn recover(&mut self) -> Result<(), ScanError> {
        self.life.require("recover", &[LifecycleState::Error])?;
        self.link = None;
        let backoff = self.config.backoff;
        let clock = self.clock;
        let reconnected = backoff.retry(
            &clock,
            || {
                self.link = None;
                self.reconnect_once()
            },
            |e| !e.is_recoverable() && !matches!(e, ScanError::NoHello { .. }),
        );
        if reconnected.is_err() {
            self.link = None;
        }
        reconnected?;
        self.stats.reconnects += 1;
        self.last_frame_s = self.clock.now_s();
        self.life.resume(self.scanning);
        Ok(())
    }

    fn state(&self) -> LifecycleState {
        self.life.state()
    }

    fn stats(&self) -> ScanStats {
        ScanStats {
            link: self.receiver.stats(),
            ..self.stats
        }
    }
}

impl Drop for SerialScanner {
    /// Leave the device idle: a scanner dropped while active sends Stop (best effort).
    fn drop(&mut self) {
        if self.life.state() == LifecycleState::Active
            && let Ok(bytes) = self.commands.encode(Message::Stop, self.clock.now_s())
        {
            let _ = self.send(&bytes);
        }
    }
}
