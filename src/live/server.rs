//! The live server: a thread that owns a tokio runtime and a Foxglove WebSocket server
//! (the `foxglove` crate), subscribes to the telemetry bus like the recorder does, and
//! publishes each record as the recording would write it: the same channels, schemas and
//! bytes ([`crate::record::channels`], [`Encoder::encode`]).
//!
//! The control path never meets tokio: the loop publishes to the bus, which never waits
//! (a live server that falls behind loses the oldest records, counted in
//! [`LiveSummary::dropped`]); this thread takes them off its subscription and hands them
//! to the server, whose per-client queues ([`LiveConfig::backlog`] messages) drop their
//! oldest when a client is slow. Commands come back on a crossbeam channel the caller
//! forwards to the loop ([`LiveHandle::commands`]).
//!
//! Every channel of [`Channel::ALL`] is advertised from the start (a client must subscribe
//! before the first message to see it), so a channel with no data is advertised and stays
//! empty, where a recording leaves it out.

use std::collections::{HashMap, HashSet};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender, bounded, select, unbounded};
use foxglove::websocket::{Capability, ChannelView, Client, ClientChannel, ServerListener};
use foxglove::{ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer};
use serde::Serialize;

use super::LiveError;
use super::commands::{COMMAND_TOPIC, CommandError, parse_command};
use crate::record::channels::{Channel, MESSAGE_ENCODING, SCHEMA_ENCODING};
use crate::record::encode::{Encoder, LogClock};
use crate::telemetry::records::LoopCommand;
use crate::telemetry::{Telemetry, TelemetrySubscriber};

/// The default address: loopback only.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";
/// The key of the server's `serverInfo` metadata that says whether it obeys commands
/// ([`COMMANDS_ACCEPTED`] with `--live-commands`, [`COMMANDS_REFUSED`] without): the
/// `clientPublish` capability is always on (so that every client message is seen and
/// counted), so a client learns from this whether its commands would be obeyed.
pub const COMMANDS_KEY: &str = "reorient.commands";
pub const COMMANDS_ACCEPTED: &str = "accepted";
pub const COMMANDS_REFUSED: &str = "refused";

/// How the server runs.
#[derive(Debug, Clone)]
pub struct LiveConfig {
    pub addr: SocketAddr,
    /// Obey operator commands from clients; without it every command is refused.
    pub accept_commands: bool,
    /// Messages each client may fall behind by before its oldest are dropped.
    pub backlog: usize,
    /// After the stream ends, how long connected clients get to take what was sent.
    pub linger: Duration,
    /// The log times' clock: the recording's of the same run, so the messages are equal.
    pub clock: LogClock,
}

impl LiveConfig {
    pub fn new(addr: SocketAddr) -> Self {
        Self {
            addr,
            accept_commands: false,
            backlog: 8192,
            linger: Duration::from_secs(10),
            clock: LogClock::Loop,
        }
    }
}

/// What clients sent, as counts (read while the server runs).
#[derive(Debug, Default)]
pub struct ClientCounters {
    pub commands_obeyed: AtomicU64,
    /// Well-formed commands refused because the server runs without `--live-commands`.
    pub commands_refused: AtomicU64,
    pub malformed: AtomicU64,
    pub oversized: AtomicU64,
    /// Messages on a client channel other than [`COMMAND_TOPIC`].
    pub unknown: AtomicU64,
}

/// What the server did.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct LiveSummary {
    pub addr: String,
    /// Telemetry records published.
    pub records: u64,
    /// Messages published, by topic.
    pub messages: std::collections::BTreeMap<String, u64>,
    /// Records the server lost by falling behind the loop.
    pub dropped: u64,
    pub commands_obeyed: u64,
    pub commands_refused: u64,
    pub malformed: u64,
    pub oversized: u64,
    pub unknown: u64,
}

/// The running server.
pub struct LiveHandle {
    addr: SocketAddr,
    stop: Sender<()>,
    commands: Receiver<LoopCommand>,
    counters: Arc<ClientCounters>,
    listener: Arc<Listener>,
    join: JoinHandle<Result<LiveSummary, LiveError>>,
}

impl LiveHandle {
    /// The address it listens on (the port the system gave, for port 0).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The commands clients sent that the loop should obey (only with
    /// [`LiveConfig::accept_commands`]).
    pub fn commands(&self) -> &Receiver<LoopCommand> {
        &self.commands
    }

    pub fn counters(&self) -> &ClientCounters {
        &self.counters
    }

    /// Wait until one client has subscribed to every advertised channel, or `timeout`
    /// passes; whether one did.
    pub fn wait_for_client(&self, timeout: Duration) -> bool {
        let until = Instant::now() + timeout;
        while Instant::now() < until {
            if self.listener.fully_subscribed() {
                return true;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        false
    }

    /// Publish until the stream ends (the loop and its bus are gone), give the clients
    /// the linger time to disconnect, and stop.
    pub fn wait(self) -> Result<LiveSummary, LiveError> {
        let Self { stop, join, .. } = self;
        let result = join
            .join()
            .map_err(|_| LiveError::Thread("the live server thread panicked".into()))?;
        drop(stop);
        result
    }

    /// Stop now: what is waiting is published, then the server closes.
    pub fn finish(self) -> Result<LiveSummary, LiveError> {
        let _ = self.stop.send(());
        self.join
            .join()
            .map_err(|_| LiveError::Thread("the live server thread panicked".into()))?
    }
}

/// Start a server publishing what `subscriber` receives.
pub fn start(
    config: LiveConfig,
    subscriber: TelemetrySubscriber<Telemetry>,
) -> Result<LiveHandle, LiveError> {
    let counters = Arc::new(ClientCounters::default());
    let (command_tx, commands) = unbounded();
    let listener = Arc::new(Listener {
        accept_commands: config.accept_commands,
        counters: counters.clone(),
        commands: command_tx,
        subscriptions: Mutex::new(HashMap::new()),
        advertised: Channel::ALL.len(),
    });
    let (stop, stopped) = bounded(1);
    let (bound_tx, bound_rx) = bounded(1);
    let thread_listener = listener.clone();
    let join = std::thread::Builder::new()
        .name("reorient-live".into())
        .spawn(move || serve(config, thread_listener, &subscriber, &stopped, &bound_tx))
        .map_err(|e| LiveError::Thread(format!("cannot start the live server: {e}")))?;
    match bound_rx.recv() {
        Ok(addr) => Ok(LiveHandle {
            addr,
            stop,
            commands,
            counters,
            listener,
            join,
        }),
        // The thread ended before binding: its error says why.
        Err(_) => Err(join
            .join()
            .map_err(|_| LiveError::Thread("the live server thread panicked".into()))?
            .err()
            .unwrap_or_else(|| LiveError::Thread("the live server did not start".into()))),
    }
}

/// The live server's thread: the runtime, the server, and the publishing loop.
fn serve(
    config: LiveConfig,
    listener: Arc<Listener>,
    subscriber: &TelemetrySubscriber<Telemetry>,
    stop: &Receiver<()>,
    bound: &Sender<SocketAddr>,
) -> Result<LiveSummary, LiveError> {
    let shown = config.addr.to_string();
    // One I/O worker: the server is light, and the machine's cores belong to the loop.
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .thread_name("reorient-live-io")
        .enable_all()
        .build()
        .map_err(|e| LiveError::Thread(format!("cannot start the live server's runtime: {e}")))?;
    let context = Context::new();
    // Clients may always advertise and publish, so that a command sent to a server without
    // --live-commands is received, counted as refused, and dropped (rather than rejected
    // by the protocol, unseen).
    let capabilities = [Capability::ClientPublish];
    let commands = if config.accept_commands {
        COMMANDS_ACCEPTED
    } else {
        COMMANDS_REFUSED
    };
    let server = WebSocketServer::new()
        .name(format!("reorient {}", env!("CARGO_PKG_VERSION")))
        .server_info(HashMap::from([(
            COMMANDS_KEY.to_owned(),
            commands.to_owned(),
        )]))
        .bind(config.addr.ip().to_string(), config.addr.port())
        .context(&context)
        .capabilities(capabilities)
        .supported_encodings([MESSAGE_ENCODING])
        .message_backlog_size(config.backlog.max(1))
        .listener(listener.clone());
    let handle = runtime
        .block_on(server.start())
        .map_err(|e| LiveError::Bind {
            addr: shown.clone(),
            reason: e.to_string(),
        })?;
    let addr = SocketAddr::new(config.addr.ip(), handle.port());
    let mut channels = HashMap::new();
    for channel in Channel::ALL {
        let schema = serde_json::to_vec(&channel.schema())
            .map_err(|e| LiveError::Thread(format!("{}: {e}", channel.topic())))?;
        let raw = ChannelBuilder::new(channel.topic())
            .message_encoding(MESSAGE_ENCODING)
            .schema(Schema::new(channel.schema_name(), SCHEMA_ENCODING, schema))
            .context(&context)
            .build_raw()
            .map_err(|e| LiveError::Thread(format!("{}: {e}", channel.topic())))?;
        channels.insert(channel, raw);
    }
    let _ = bound.send(addr);

    let mut summary = LiveSummary {
        addr: addr.to_string(),
        ..LiveSummary::default()
    };
    let dropped_before = subscriber.dropped();
    // The same encoding as the recorder's.
    let mut encoder = Encoder::new(config.clock);
    let mut publish = |record: &Telemetry, summary: &mut LiveSummary| {
        publish_record(&mut encoder, &channels, record, summary);
    };
    let ended_by_stream = loop {
        select! {
            recv(subscriber.receiver) -> record => match record {
                Ok(r) => publish(&r, &mut summary),
                Err(_) => break true,
            },
            recv(stop) -> _ => {
                for r in subscriber.receiver.try_iter() {
                    publish(&r, &mut summary);
                }
                break false;
            }
        }
    };
    if ended_by_stream {
        // Give connected clients the linger time to take what is queued and leave.
        let until = Instant::now() + config.linger;
        while handle.client_count() > 0 && Instant::now() < until {
            if stop.recv_timeout(Duration::from_millis(20)).is_ok() {
                break;
            }
        }
    }
    summary.dropped = subscriber.dropped() - dropped_before;
    let counters = &listener.counters;
    summary.commands_obeyed = counters.commands_obeyed.load(Ordering::Relaxed);
    summary.commands_refused = counters.commands_refused.load(Ordering::Relaxed);
    summary.malformed = counters.malformed.load(Ordering::Relaxed);
    summary.oversized = counters.oversized.load(Ordering::Relaxed);
    summary.unknown = counters.unknown.load(Ordering::Relaxed);
    let shutdown = handle.stop();
    runtime.block_on(shutdown.wait());
    drop(channels);
    runtime.shutdown_timeout(Duration::from_secs(1));
    Ok(summary)
}

/// Encode `record` and log its messages on their channels at their log times.
fn publish_record(
    encoder: &mut Encoder,
    channels: &HashMap<Channel, Arc<RawChannel>>,
    record: &Telemetry,
    summary: &mut LiveSummary,
) {
    // A record that does not encode is skipped here; the recorder reports the same one.
    let Ok(messages) = encoder.encode(record) else {
        return;
    };
    for message in messages {
        let Some(channel) = channels.get(&message.channel) else {
            continue;
        };
        channel.log_with_meta(
            &message.data,
            PartialMetadata {
                log_time: Some(message.log_time_ns),
            },
        );
        *summary
            .messages
            .entry(message.channel.topic().to_owned())
            .or_insert(0) += 1;
    }
    summary.records += 1;
}

/// The server's callbacks: client messages, and who subscribed to what.
struct Listener {
    accept_commands: bool,
    counters: Arc<ClientCounters>,
    commands: Sender<LoopCommand>,
    /// The topics each client is subscribed to.
    subscriptions: Mutex<HashMap<foxglove::websocket::ClientId, HashSet<String>>>,
    advertised: usize,
}

impl Listener {
    fn fully_subscribed(&self) -> bool {
        self.subscriptions
            .lock()
            .map(|s| s.values().any(|topics| topics.len() >= self.advertised))
            .unwrap_or(false)
    }

    fn count(&self, counter: &AtomicU64) {
        counter.fetch_add(1, Ordering::Relaxed);
    }
}

impl ServerListener for Listener {
    fn on_message_data(&self, _client: Client, channel: &ClientChannel, payload: &[u8]) {
        let c = &self.counters;
        if channel.topic != COMMAND_TOPIC {
            self.count(&c.unknown);
            return;
        }
        match parse_command(payload) {
            Ok(_) if !self.accept_commands => self.count(&c.commands_refused),
            Ok(command) => {
                // The loop's inbox is unbounded and never blocks this thread.
                if self.commands.send(command).is_ok() {
                    self.count(&c.commands_obeyed);
                }
            }
            Err(CommandError::Oversized(_)) => self.count(&c.oversized),
            Err(_) => self.count(&c.malformed),
        }
    }

    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        if let Ok(mut s) = self.subscriptions.lock() {
            s.entry(client.id())
                .or_default()
                .insert(channel.topic().to_owned());
        }
    }

    fn on_unsubscribe(&self, client: Client, channel: ChannelView) {
        if let Ok(mut s) = self.subscriptions.lock()
            && let Some(topics) = s.get_mut(&client.id())
        {
            topics.remove(channel.topic());
        }
    }
}
