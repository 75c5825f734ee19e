//! Live telemetry over Foxglove's WebSocket protocol (`reorient … --live [ADDR]`,
//! docs/live.md): the same channels, schemas and messages as a recording, to Foxglove or
//! any client of the protocol, and — with `--live-commands` — the operator's commands
//! back on the protocol's client-publish channel.
//!
//! - [`server`]: the server's thread (tokio lives only there), publishing from a
//!   telemetry subscription;
//! - [`commands`]: client messages to [`crate::telemetry::records::LoopCommand`]s.

pub mod commands;
pub mod server;

pub use commands::{COMMAND_TOPIC, CommandError, parse_command};
pub use server::{DEFAULT_ADDR, LiveConfig, LiveHandle, LiveSummary, start};

/// What went wrong with the live server.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LiveError {
    #[error("--live {addr}: cannot listen: {reason}")]
    Bind { addr: String, reason: String },
    #[error("live server: {0}")]
    Thread(String),
}
