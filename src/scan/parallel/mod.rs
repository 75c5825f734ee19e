//! The `parallel` backend: the thesis's scanning electronics driven directly from the host
//! (appendix A2.3: "the electronics are driven by a PC through a parallel I/O interface").
//! The firmware core of `reorient-sensor` runs on the host over a [`PortMatrix`] that
//! writes row and column addresses and reads the comparator bit through a
//! [`DigitalPort`]; its messages are decoded on the host like a serial link's, so the
//! frames come out exactly as from the scanner's microcontroller.
//!
//! Ports: [`SimulatedPort`] (the array model behind the lines, for tests and `--sensor
//! parallel:sim`), the Linux GPIO character device (feature `gpio`, [`gpio`]) and the
//! Linux parallel port through ppdev (feature `ppdev`, [`ppdev`]).
//!
//! Bit mode only: the digital interface has no ADC (the thesis's reason for thresholding
//! in hardware: "the sensor output does not need to be sent through an A/D converter").
//! On a port without threshold DAC lines the comparator level is set in hardware, and the
//! settings' threshold only labels the frames. Each frame's scan time is measured:
//! [`super::ScanStats::max_scan_rate_hz`] is the rate the port allows back to back.

#[cfg(feature = "gpio")]
pub mod gpio;
pub mod port;
#[cfg(feature = "ppdev")]
pub mod ppdev;
pub mod simulated;

use std::collections::VecDeque;
use std::convert::Infallible;
use std::time::Instant;

use reorient_sensor::firmware::{Firmware, FirmwareConfig, FirmwareError};
use reorient_sensor::protocol::{FrameMode, Message};

pub use self::port::{DigitalPort, PortError, PortMatrix};
pub use self::simulated::SimulatedPort;
use super::lifecycle::{DEFAULT_THRESHOLD, ScannerLifecycle};
use super::rate::{RateMeter, StatsTick};
use super::wire::{CommandEncoder, Incoming, WireReceiver};
use super::{
    ARRAY_COLS, ARRAY_ROWS, Backoff, Clock, Hello, LifecycleState, ScanError, ScanEvent,
    ScanSettings, ScanStats, Scanner, accept_hello, check_dimensions,
};

/// The highest rate the host-run firmware accepts, Hz.
pub const PARALLEL_MAX_RATE_HZ: u16 = 20_000;

/// Opens the port (at configure, and again at each reconnect).
pub type PortOpener<P> = Box<dyn FnMut() -> Result<P, PortError> + Send>;

/// The scanner over a digital port.
pub struct ParallelScanner<P: DigitalPort, C: Clock> {
    open: PortOpener<P>,
    backoff: Backoff,
    firmware: Option<Firmware<PortMatrix<P>>>,
    boots: u32,
    receiver: WireReceiver,
    commands: CommandEncoder,
    wire: Vec<u8>,
    clock: C,
    life: ScannerLifecycle,
    settings: ScanSettings,
    scanning: bool,
    boot_s: f64,
    seq: u64,
    stats: ScanStats,
    meter: RateMeter,
    tick: StatsTick,
    scans: u64,
    scan_seconds: f64,
    pending: VecDeque<ScanEvent>,
}

fn firmware_error(e: FirmwareError<Infallible>) -> ScanError {
    ScanError::Firmware(e.to_string())
}

impl<P: DigitalPort, C: Clock> ParallelScanner<P, C> {
    /// A scanner that opens its port with `open` at configure.
    pub fn new(open: PortOpener<P>, clock: C) -> Self {
        Self {
            open,
            backoff: Backoff::default(),
            firmware: None,
            boots: 0,
            receiver: WireReceiver::new(),
            commands: CommandEncoder::default(),
            wire: Vec::new(),
            clock,
            life: ScannerLifecycle::default(),
            settings: ScanSettings::default(),
            scanning: false,
            boot_s: 0.0,
            seq: 0,
            stats: ScanStats::default(),
            meter: RateMeter::default(),
            tick: StatsTick::default(),
            scans: 0,
            scan_seconds: 0.0,
            pending: VecDeque::new(),
        }
    }

    fn device_us(&self) -> u64 {
        ((self.clock.now_s() - self.boot_s).max(0.0) * 1e6).round() as u64
    }

    /// Open the port and boot the firmware on it: its Hello comes back decoded.
    fn boot(&mut self) -> Result<Hello, ScanError> {
        let port = (self.open)()?;
        let matrix = PortMatrix::new(port, ARRAY_ROWS, ARRAY_COLS);
        self.boots += 1;
        let config = FirmwareConfig {
            max_rate_hz: PARALLEL_MAX_RATE_HZ,
            boot_count: self.boots,
            boot_threshold: DEFAULT_THRESHOLD,
            ..FirmwareConfig::default()
        };
        let mut firmware = Firmware::new(matrix, config).map_err(firmware_error)?;
        self.boot_s = self.clock.now_s();
        self.wire.clear();
        firmware.boot(0, &mut self.wire).map_err(firmware_error)?;
        if let Some(e) = firmware.matrix_mut().take_error() {
            return Err(e.into());
        }
        self.firmware = Some(firmware);
        let mut hello = None;
        for message in self.decode() {
            if let Incoming::Hello(h) = message {
                hello = Some(h);
            }
        }
        let hello = hello.ok_or_else(|| ScanError::Firmware("booted without a Hello".into()))?;
        check_dimensions(&hello)?;
        Ok(hello)
    }

    /// Decode what the firmware sent since the last call.
    fn decode(&mut self) -> Vec<Incoming> {
        let messages = self.receiver.push(&self.wire, self.clock.now_s());
        self.wire.clear();
        messages
    }

    /// Hand `bytes` (host commands) to the firmware and take in its answers.
    fn command(&mut self, bytes: &[u8]) -> Result<(), ScanError> {
        let now_us = self.device_us();
        let Some(firmware) = self.firmware.as_mut() else {
            return Err(ScanError::Lifecycle {
                action: "send a command",
                state: self.life.state(),
            });
        };
        firmware
            .receive(bytes, now_us, &mut self.wire)
            .map_err(firmware_error)?;
        if let Some(e) = firmware.matrix_mut().take_error() {
            return Err(e.into());
        }
        for message in self.decode() {
            if let Incoming::Refused(e) = message {
                return Err(ScanError::DeviceRefused(format!("{:?}", e.code)));
            }
        }
        Ok(())
    }

    /// Boot afresh on a reopened port and resume scanning if it was.
    fn restart(&mut self) -> Result<Hello, ScanError> {
        let hello = self.boot()?;
        if self.scanning {
            let bytes = self.commands.start(self.settings, self.clock.now_s())?;
            self.command(&bytes)?;
        }
        Ok(hello)
    }

    fn has_threshold_dac(&self) -> bool {
        self.firmware
            .as_ref()
            .is_some_and(|f| f.matrix().port().has_threshold_dac())
    }

    /// Wait for the firmware's next deadline and poll it: a frame, a Status, or nothing.
    fn step(&mut self) -> Result<(), ScanError> {
        let Some(due_us) = self.firmware.as_ref().map(|f| f.next_deadline_us()) else {
            return Err(ScanError::Firmware("no firmware running".into()));
        };
        self.clock.sleep_until_s(self.boot_s + due_us as f64 / 1e6);
        let now_us = self.device_us().max(due_us);
        let Some(firmware) = self.firmware.as_mut() else {
            return Err(ScanError::Firmware("no firmware running".into()));
        };
        let frame_due = firmware.next_frame_us().filter(|&f| f <= now_us);
        if let Some(frame_us) = frame_due {
            firmware
                .matrix_mut()
                .port_mut()
                .begin_frame(frame_us as f64 / 1e6)?;
        }
        let before = firmware.frames_sent();
        let started = Instant::now();
        firmware
            .poll(now_us, &mut self.wire)
            .map_err(firmware_error)?;
        if firmware.frames_sent() != before {
            self.scans += 1;
            self.scan_seconds += started.elapsed().as_secs_f64();
        }
        if let Some(e) = firmware.matrix_mut().take_error() {
            // the scan met a port error: whatever it produced is not handed on
            self.wire.clear();
            self.stats.discarded += 1;
            return Err(e.into());
        }
        let now = self.clock.now_s();
        for message in self.decode() {
            match message {
                Incoming::Frame(mut frame) => {
                    frame.seq = self.seq;
                    self.seq += 1;
                    self.stats.frames += 1;
                    self.meter.note(now);
                    self.pending.push_back(ScanEvent::Frame(frame));
                }
                Incoming::Refused(e) => {
                    self.pending
                        .push_back(ScanEvent::Error(ScanError::DeviceRefused(format!(
                            "{:?}",
                            e.code
                        ))))
                }
                Incoming::Hello(_) | Incoming::Status(_) => {}
            }
        }
        self.stats.achieved_rate_hz = self.meter.rate_hz();
        if self.scans > 0 && self.scan_seconds > 0.0 {
            self.stats.max_scan_rate_hz = self.scans as f64 / self.scan_seconds;
        }
        if self.tick.due(now - self.boot_s) {
            self.pending.push_back(ScanEvent::Stats(self.stats()));
        }
        Ok(())
    }
}

impl<P: DigitalPort, C: Clock> Scanner for ParallelScanner<P, C> {
    fn configure(&mut self) -> Result<Hello, ScanError> {
        self.life
            .require("configure", &[LifecycleState::Unconfigured])?;
        let hello = self.boot().inspect_err(|_| self.firmware = None)?;
        accept_hello(hello, &mut self.life, &mut self.pending)
    }

    fn activate(&mut self, settings: ScanSettings) -> Result<(), ScanError> {
        self.life.require("activate", &[LifecycleState::Inactive])?;
        settings.check_rate(PARALLEL_MAX_RATE_HZ)?;
        if settings.mode == FrameMode::Raw {
            return Err(ScanError::Unsupported(
                "the parallel interface reads the comparator only (no ADC): use bit mode".into(),
            ));
        }
        let bytes = self.commands.start(settings, self.clock.now_s())?;
        self.command(&bytes)?;
        self.settings = settings;
        self.scanning = true;
        self.life.set(LifecycleState::Active);
        Ok(())
    }

    fn deactivate(&mut self) -> Result<(), ScanError> {
        self.life.require("deactivate", &[LifecycleState::Active])?;
        let bytes = self.commands.encode(Message::Stop, self.clock.now_s())?;
        self.command(&bytes)?;
        self.scanning = false;
        self.life.deactivate()
    }

    fn set_threshold(&mut self, level: u8) -> Result<(), ScanError> {
        self.life.require_configured("set the threshold")?;
        if !self.has_threshold_dac() {
            return Err(ScanError::Unsupported(
                "this port has no threshold DAC lines: the comparator level is set in hardware"
                    .into(),
            ));
        }
        let bytes = self
            .commands
            .encode(Message::SetThreshold(level), self.clock.now_s())?;
        self.command(&bytes)?;
        self.settings.threshold = level;
        Ok(())
    }

    fn next_event(&mut self) -> Result<Option<ScanEvent>, ScanError> {
        loop {
            if let Some(event) = self.pending.pop_front() {
                return Ok(Some(event));
            }
            self.life
                .require("read frames", &[LifecycleState::Active])?;
            if let Err(e) = self.step() {
                self.life.set(LifecycleState::Error);
                self.firmware = None;
                return Ok(Some(ScanEvent::Error(e)));
            }
        }
    }

    fn recover(&mut self) -> Result<(), ScanError> {
        self.life.require("recover", &[LifecycleState::Error])?;
        let (backoff, clock) = (self.backoff, self.clock.clone());
        let hello = backoff.retry(
            &clock,
            || {
                self.firmware = None;
                self.restart()
            },
            |e| !e.is_recoverable() && !matches!(e, ScanError::Port { .. }),
        );
        if hello.is_err() {
            self.firmware = None;
        }
        let hello = hello?;
        self.stats.reconnects += 1;
        self.pending.push_back(ScanEvent::Connected {
            hello,
            reboot: true,
        });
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
