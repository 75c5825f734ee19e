//! `--live [ADDR]`, `--live-commands`, `--live-wait-client`: the live server's flags, the
//! same on `run`, `dashboard`, `scan` and `replay` (docs/live.md).

use std::net::SocketAddr;
use std::time::Duration;

use anyhow::{Context, anyhow, bail};
use clap::Args;
use crossbeam_channel::Receiver;
use reorient::live::{DEFAULT_ADDR, LiveConfig, LiveHandle, LiveSummary, start};
use reorient::telemetry::records::LoopCommand;
use reorient::telemetry::{Telemetry, TelemetrySubscriber};

/// How long `--live-wait-client` waits for its client.
pub const WAIT_CLIENT: Duration = Duration::from_secs(30);

#[derive(Debug, Clone, Default, Args)]
pub struct LiveArgs {
    /// Serve the telemetry live over Foxglove's WebSocket protocol (the recording's
    /// channels and messages) on ADDR, default 127.0.0.1:8765. An address other than
    /// loopback is reachable from the network: a warning names it.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = DEFAULT_ADDR)]
    pub live: Option<String>,
    /// Obey the operator's commands (pause, target, gains, threshold, emergency stop) sent
    /// by live clients on /operator/command; without it they are refused and counted.
    #[arg(long, requires = "live")]
    pub live_commands: bool,
    /// Start only once a live client has subscribed to every channel (up to 30 s), so it
    /// sees the whole run; after the run the server waits up to 10 s for clients to leave.
    #[arg(long, requires = "live")]
    pub live_wait_client: bool,
}

/// `ADDR` of `--live`.
pub fn live_addr(text: &str) -> anyhow::Result<SocketAddr> {
    text.parse::<SocketAddr>().map_err(|e| {
        anyhow!("--live `{text}`: not an address HOST:PORT with HOST an IP address ({e})")
    })
}

impl LiveArgs {
    /// Start the server on `subscriber` when `--live` was given; it says where on stderr
    /// (unless `quiet`), with a warning for an address other than loopback.
    pub fn start(
        &self,
        subscriber: TelemetrySubscriber<Telemetry>,
        quiet: bool,
    ) -> anyhow::Result<Option<LiveHandle>> {
        let Some(text) = &self.live else {
            return Ok(None);
        };
        let addr = live_addr(text)?;
        if !addr.ip().is_loopback() {
            eprintln!(
                "warning: --live {addr} listens beyond this machine: anyone who can reach \
                 {} can watch{}",
                addr.ip(),
                if self.live_commands {
                    " and command the loop (--live-commands)"
                } else {
                    ""
                }
            );
        }
        let config = LiveConfig {
            accept_commands: self.live_commands,
            clock: super::session_recording::log_clock(),
            ..LiveConfig::new(addr)
        };
        let handle = start(config, subscriber).with_context(|| format!("--live {text}"))?;
        // Always said (on stderr), --json or not: with port 0 it is the only way to know.
        eprintln!("live on ws://{}", handle.addr());
        if self.live_wait_client {
            if !quiet {
                eprintln!("waiting for a client to subscribe to every channel…");
            }
            if !handle.wait_for_client(WAIT_CLIENT) {
                bail!(
                    "--live-wait-client: no client subscribed to every channel within {} s",
                    WAIT_CLIENT.as_secs()
                );
            }
        }
        Ok(Some(handle))
    }
}

/// The commands `live` received, when there is a server.
pub fn live_commands(live: &Option<LiveHandle>) -> Option<Receiver<LoopCommand>> {
    live.as_ref().map(|h| h.commands().clone())
}

/// End the server after the stream ended, and say what it did on stderr (always: stdout
/// is the run's).
pub fn finish(live: Option<LiveHandle>) -> anyhow::Result<Option<LiveSummary>> {
    let Some(handle) = live else {
        return Ok(None);
    };
    let summary = handle.wait()?;
    {
        let sent: u64 = summary.messages.values().sum();
        eprintln!(
            "live: {} records, {sent} messages ({} dropped); client messages: {} commands \
             obeyed, {} refused, {} malformed, {} oversized, {} unknown",
            summary.records,
            summary.dropped,
            summary.commands_obeyed,
            summary.commands_refused,
            summary.malformed,
            summary.oversized,
            summary.unknown
        );
    }
    Ok(Some(summary))
}

/// Hand the live clients' `commands` to the loop with `send` until `finished`.
pub fn forward_commands(
    commands: Option<Receiver<LoopCommand>>,
    send: impl Fn(LoopCommand) -> bool,
    finished: impl Fn() -> bool,
) {
    let Some(commands) = commands else {
        return;
    };
    while !finished() {
        if let Ok(command) = commands.recv_timeout(Duration::from_millis(20)) {
            send(command);
        }
    }
}
