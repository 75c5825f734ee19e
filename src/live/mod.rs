//! Live telemetry over Foxglove's WebSocket protocol (`reorient … --live [ADDR]`,
//! docs/live.md): the same channels, schemas and messages as a recording, to Foxglove or
//! any client of the protocol, and — with `--live-commands` — the operator's commands
//! back on the protocol's client-publish channel.
//!
//! - [`server`]: the server's thread (tokio lives only there), publishing from a
//!   telemetry subscription;
//! - [`commands`]: client messages to [`crate::telemetry::records::LoopCommand`]s, and
//!   back;
//! - [`client`]: a client of the protocol (`tungstenite`'s synchronous client);
//!   [`attach`]: its thread for `reorient dashboard --attach`, decoding the stream back
//!   to telemetry records on a bus of its own.

pub mod attach;
pub mod client;
pub mod commands;
pub mod server;

pub use attach::{AttachHandle, Link, attach};
pub use client::ClientError;
pub use commands::{COMMAND_TOPIC, CommandError, command_json, parse_command};
pub use server::{DEFAULT_ADDR, LiveConfig, LiveHandle, LiveSummary, start};

/// What went wrong with the live server.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LiveError {
    #[error("--live {addr}: cannot listen: {reason}")]
    Bind { addr: String, reason: String },
    #[error("live server: {0}")]
    Thread(String),
}
