//! The telemetry of the closed loop: the records every stage publishes and the operator's
//! commands ([`records`]), why a run stopped ([`stop`]), and the bus that hands records to
//! observers without ever blocking the loop ([`bus`]: a lagging observer loses its oldest
//! records, and counts them).
//!
//! These are the contract between the loop and its observers — the dashboard, the
//! recorder, the live server — so this room sits below all of them and above the rooms
//! whose outputs it carries (estimation, the sequencer, scanning, the arm).

pub mod bus;
pub mod records;
pub mod stop;

pub use bus::{TelemetryBus, TelemetrySubscriber};
pub use records::{LoopCommand, Telemetry};
pub use stop::StopReason;
