//! The `sim` backend: the array model of `reorient-sensor` (thesis appendix A2: exact
//! taxel coverage, the force–resistance curve of Fig. A2.1, creep, gain spread, read
//! noise, the ADC and the comparator of Fig. A2.2) rendering the contact regions a caller
//! supplies (the world, later), in process, at a set rate, on a real or virtual clock.
//!
//! Frames are scheduled as the firmware core schedules them: the first at activation,
//! then every `1_000_000 / rate` µs of device time (a late frame moves the schedule, no
//! catching up). The device clock starts at configure. The array is sensed once per
//! frame at the frame's device time, so the same scene, seed and settings give the same
//! frames as the `parallel` backend over its simulated port.

use std::collections::VecDeque;

use reorient_sensor::array::{ArrayModel, ArrayParams, SensedFrame, TaxelLayout};
use reorient_sensor::emulator::{ContactSource, Scene, SceneSource};
use reorient_sensor::firmware::FirmwareConfig;
use reorient_sensor::protocol::FrameMode;

use super::frame::packed;
use super::lifecycle::{ScannerLifecycle, frame_period_us};
use super::rate::{RateMeter, StatsTick};
use super::{
    Clock, Frame, Hello, LifecycleState, ScanError, ScanEvent, ScanSettings, ScanStats, Scanner,
    accept_hello,
};

/// The highest rate the simulated device accepts, Hz.
pub const SIM_MAX_RATE_HZ: u16 = 20_000;

/// What the simulated array is.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SimConfig {
    pub layout: TaxelLayout,
    /// The array's response, creep, spread and noise, with their seed.
    pub array: ArrayParams,
}

impl SimConfig {
    /// The default array with its random parts seeded by `seed`.
    pub fn seeded(seed: u64) -> Self {
        Self {
            array: ArrayParams {
                seed,
                ..ArrayParams::default()
            },
            ..Self::default()
        }
    }

    /// The Hello a simulated device of this layout sends.
    pub fn hello(&self) -> Hello {
        FirmwareConfig {
            max_rate_hz: SIM_MAX_RATE_HZ,
            pitch_um: (self.layout.pitch_mm * 1000.0).round() as u16,
            ..FirmwareConfig::default()
        }
        .hello(self.layout.rows, self.layout.cols)
    }
}

/// The default scene: the ¼"×3" peg (6.35 × 76.2 mm) centred across the pad at 30°, at
/// 10 psi, as the sensor emulator's `static` scene.
pub fn default_scene(layout: TaxelLayout) -> SceneSource {
    SceneSource {
        scene: Scene::default_static(&layout),
        layout,
    }
}

/// The simulated scanner.
pub struct SimScanner<C: Clock> {
    config: SimConfig,
    model: ArrayModel,
    source: Box<dyn ContactSource>,
    clock: C,
    life: ScannerLifecycle,
    settings: ScanSettings,
    /// Host time of the device's boot (configure), s.
    boot_s: f64,
    next_frame_us: u64,
    seq: u64,
    stats: ScanStats,
    meter: RateMeter,
    tick: StatsTick,
    pending: VecDeque<ScanEvent>,
}

impl<C: Clock> SimScanner<C> {
    /// A simulated scanner rendering `source` on `clock`.
    pub fn new(
        config: SimConfig,
        source: Box<dyn ContactSource>,
        clock: C,
    ) -> Result<Self, ScanError> {
        let model = ArrayModel::new(config.layout, config.array)?;
        Ok(Self {
            config,
            model,
            source,
            clock,
            life: ScannerLifecycle::default(),
            settings: ScanSettings::default(),
            boot_s: 0.0,
            next_frame_us: 0,
            seq: 0,
            stats: ScanStats::default(),
            meter: RateMeter::default(),
            tick: StatsTick::default(),
            pending: VecDeque::new(),
        })
    }

    /// The device time now, µs since configure.
    fn device_us(&self) -> u64 {
        ((self.clock.now_s() - self.boot_s).max(0.0) * 1e6).round() as u64
    }

    /// Sense the scene at the next frame time and make the frame.
    fn scan_frame(&mut self) -> Result<Frame, ScanError> {
        let frame_us = self.next_frame_us;
        self.clock
            .sleep_until_s(self.boot_s + frame_us as f64 / 1e6);
        let t_s = frame_us as f64 / 1e6;
        let contacts = self.source.contacts(t_s);
        let sensed = self.model.sense(t_s, &contacts)?;
        let now_us = self.device_us();
        self.next_frame_us = (frame_us + frame_period_us(self.settings.rate_hz)).max(now_us);
        let frame = image(
            &sensed,
            self.settings,
            self.seq,
            frame_us,
            self.clock.now_s(),
        );
        self.seq += 1;
        Ok(frame)
    }
}

/// The frame a device scanning `sensed` with `settings` would send.
fn image(
    sensed: &SensedFrame,
    settings: ScanSettings,
    seq: u64,
    frame_us: u64,
    host_time_s: f64,
) -> Frame {
    let taxels = sensed.volts.len();
    let level = settings.threshold;
    let (bits, raw) = match settings.mode {
        FrameMode::Bits => (
            packed((0..taxels).map(|k| sensed.comparator(k, level))),
            None,
        ),
        FrameMode::Raw => {
            let raw: Vec<u8> = (0..taxels).map(|k| sensed.adc_level(k)).collect();
            (packed(raw.iter().map(|&l| l >= level)), Some(raw))
        }
    };
    Frame {
        seq,
        device_seq: seq as u16,
        device_time_s: frame_us as f64 / 1e6,
        host_time_s,
        rows: sensed.layout.rows,
        cols: sensed.layout.cols,
        threshold: level,
        bits,
        raw,
    }
}

impl<C: Clock> Scanner for SimScanner<C> {
    fn configure(&mut self) -> Result<Hello, ScanError> {
        self.life
            .require("configure", &[LifecycleState::Unconfigured])?;
        let hello = accept_hello(self.config.hello(), &mut self.life, &mut self.pending)?;
        self.boot_s = self.clock.now_s();
        Ok(hello)
    }

    fn activate(&mut self, settings: ScanSettings) -> Result<(), ScanError> {
        self.life.require("activate", &[LifecycleState::Inactive])?;
        settings.check_rate(SIM_MAX_RATE_HZ)?;
        self.settings = settings;
        self.next_frame_us = self.device_us();
        self.life.set(LifecycleState::Active);
        Ok(())
    }

    fn deactivate(&mut self) -> Result<(), ScanError> {
        self.life.deactivate()
    }

    fn set_threshold(&mut self, level: u8) -> Result<(), ScanError> {
        self.life.require_configured("set the threshold")?;
        self.settings.threshold = level;
        Ok(())
    }

    fn next_event(&mut self) -> Result<Option<ScanEvent>, ScanError> {
        if let Some(event) = self.pending.pop_front() {
            return Ok(Some(event));
        }
        self.life
            .require("read frames", &[LifecycleState::Active])?;
        let frame = self.scan_frame()?;
        self.meter.note(frame.host_time_s);
        self.stats.frames += 1;
        self.stats.achieved_rate_hz = self.meter.rate_hz();
        if self.tick.due(frame.host_time_s - self.boot_s) {
            self.pending.push_back(ScanEvent::Stats(self.stats));
        }
        Ok(Some(ScanEvent::Frame(frame)))
    }

    fn recover(&mut self) -> Result<(), ScanError> {
        // the simulation has no link to lose
        self.life.require("recover", &[LifecycleState::Error])
    }

    fn state(&self) -> LifecycleState {
        self.life.state()
    }

    fn stats(&self) -> ScanStats {
        self.stats
    }
}
