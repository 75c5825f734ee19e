//! Attaching to a live server (`reorient dashboard --attach ws://HOST:PORT`): a client
//! thread that subscribes to every channel of ours the server advertises, decodes each
//! message back to a telemetry record with the recording reader's decoding
//! ([`crate::record::decode::Decoder`]), and publishes the records on a
//! [`TelemetryBus`] of its own — so the dashboard subscribes to it exactly as it does to
//! a local loop's bus, with the same drop-oldest queue and count.
//!
//! The operator's commands go back as the JSON of [`super::commands`] on the
//! client-publish channel [`COMMAND_TOPIC`], and only to a server that obeys them: one
//! with the `clientPublish` capability whose `serverInfo` metadata says
//! [`COMMANDS_ACCEPTED`] (`--live-commands`). Otherwise they are refused here, with the
//! reason, and nothing is sent.
//!
//! The thread owns the connection: it reads with a short timeout and
//! sends the commands waiting between reads (`live::client::POLL`). Server messages that are not of the
//! protocol, or that do not decode, are counted ([`AttachCounters::ignored`]) and
//! skipped. When the connection ends the link says why ([`Link::Disconnected`]) and the
//! bus goes away with the thread, which ends the dashboard's stream.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender, unbounded};

use super::client::{
    CLIENT_PUBLISH, ClientError, Connection, ServerInfo, ServerMessage, advertise, client_message,
    subscribe,
};
use super::commands::{COMMAND_TOPIC, command_json};
use super::server::{COMMANDS_ACCEPTED, COMMANDS_KEY};
use crate::record::channels::{Channel, MESSAGE_ENCODING};
use crate::record::decode::Decoder;
use crate::telemetry::records::LoopCommand;
use crate::telemetry::{Telemetry, TelemetryBus, TelemetrySubscriber};

/// How long connecting, the handshake and the server's first message may take.
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);
/// Frames that may wait for their parts at once: a part lost in the server's queue for
/// a slow client never comes, and its frame is given up.
const PENDING_FRAMES: usize = 64;
/// The id of the client channel of commands.
const COMMAND_CHANNEL_ID: u32 = 1;
/// The schema name the command channel is advertised with.
const COMMAND_SCHEMA: &str = "reorient.OperatorCommand";

/// The link to the server as the dashboard shows it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Link {
    Attached {
        /// The server's name (its `serverInfo`).
        server: String,
        /// Whether it obeys commands (`--live-commands`).
        commands: bool,
    },
    /// The connection ended: why.
    Disconnected(String),
}

/// What came from the server, as counts (read while attached).
#[derive(Debug, Default)]
pub struct AttachCounters {
    /// Binary messages on a subscription of ours.
    pub messages: AtomicU64,
    /// Telemetry records decoded and published.
    pub records: AtomicU64,
    /// Server messages not of the protocol, of an operation not used here, on an
    /// unknown subscription, or that do not decode: skipped.
    pub ignored: AtomicU64,
    /// Frames given up because a part never came.
    pub incomplete_frames: AtomicU64,
}

/// The attached client's thread.
pub struct AttachHandle {
    url: String,
    outbox: Sender<Vec<u8>>,
    link: Arc<Mutex<Link>>,
    counters: Arc<AttachCounters>,
    stop: Arc<AtomicBool>,
    join: Option<JoinHandle<()>>,
}

/// Connect to `url`, wait for the server's `serverInfo`, and start the client's thread;
/// the handle and the dashboard's subscription (`capacity` records) to the decoded
/// records.
pub fn attach(
    url: &str,
    capacity: usize,
) -> Result<(AttachHandle, TelemetrySubscriber<Telemetry>), ClientError> {
    let mut connection = Connection::open(url, CONNECT_TIMEOUT)?;
    let info = first_info(&mut connection)?;
    let mut bus = TelemetryBus::new();
    let telemetry = bus.subscribe(capacity);
    let link = Arc::new(Mutex::new(Link::Attached {
        server: info.name.clone(),
        commands: obeys_commands(&info),
    }));
    let counters = Arc::new(AttachCounters::default());
    let stop = Arc::new(AtomicBool::new(false));
    let (outbox, commands) = unbounded();
    let mut client = Client {
        connection,
        bus,
        decoder: Decoder::bounded(PENDING_FRAMES),
        subscriptions: HashMap::new(),
        next_subscription: 1,
        advertised: false,
        link: link.clone(),
        counters: counters.clone(),
    };
    let thread_stop = stop.clone();
    let join = std::thread::Builder::new()
        .name("reorient-attach".into())
        .spawn(move || client.run(info, &commands, &thread_stop))
        .map_err(|e| ClientError::Broken {
            addr: url.to_owned(),
            reason: format!("cannot start the client's thread: {e}"),
        })?;
    Ok((
        AttachHandle {
            url: url.to_owned(),
            outbox,
            link,
            counters,
            stop,
            join: Some(join),
        },
        telemetry,
    ))
}

/// Whether a server with `info` obeys commands.
fn obeys_commands(info: &ServerInfo) -> bool {
    info.capabilities.iter().any(|c| c == CLIENT_PUBLISH)
        && info.metadata.get(COMMANDS_KEY).map(String::as_str) == Some(COMMANDS_ACCEPTED)
}

/// The server's first message, which the protocol makes its `serverInfo`.
fn first_info(connection: &mut Connection) -> Result<ServerInfo, ClientError> {
    let until = Instant::now() + CONNECT_TIMEOUT;
    let addr = connection.addr().to_owned();
    let not_foxglove = |reason: String| ClientError::NotFoxglove {
        addr: addr.clone(),
        reason,
    };
    while Instant::now() < until {
        match connection.receive()? {
            None => continue,
            Some(Ok(ServerMessage::Info(info))) => return Ok(info),
            Some(Ok(other)) => {
                return Err(not_foxglove(format!(
                    "its first message is not serverInfo but {}",
                    message_kind(&other)
                )));
            }
            Some(Err(why)) => return Err(not_foxglove(format!("its first message: {why}"))),
        }
    }
    Err(not_foxglove(format!(
        "no serverInfo within {} s",
        CONNECT_TIMEOUT.as_secs()
    )))
}

fn message_kind(message: &ServerMessage) -> String {
    match message {
        ServerMessage::Info(_) => "serverInfo".into(),
        ServerMessage::Advertise(_) => "advertise".into(),
        ServerMessage::Unadvertise(_) => "unadvertise".into(),
        ServerMessage::Status { .. } => "status".into(),
        ServerMessage::Data { .. } => "message data".into(),
        ServerMessage::Unused(op) => op.clone(),
    }
}

impl AttachHandle {
    /// The server's address as given.
    pub fn url(&self) -> &str {
        &self.url
    }

    pub fn link(&self) -> Link {
        self.link
            .lock()
            .map(|l| l.clone())
            .unwrap_or_else(|_| Link::Disconnected("the client's thread failed".into()))
    }

    pub fn counters(&self) -> &AttachCounters {
        &self.counters
    }

    /// Send `command` to the server's loop; why not, when it cannot be.
    pub fn send(&self, command: &LoopCommand) -> Result<(), String> {
        match self.link() {
            Link::Disconnected(why) => {
                return Err(format!("disconnected: {why}: the command was not sent"));
            }
            Link::Attached {
                commands: false, ..
            } => {
                return Err(format!(
                    "the server at {} does not accept commands: start it with --live-commands",
                    self.url
                ));
            }
            Link::Attached { .. } => {}
        }
        let json = command_json(command).map_err(|e| e.to_string())?;
        self.outbox
            .send(json)
            .map_err(|_| "disconnected: the command was not sent".to_owned())
    }
}

impl Drop for AttachHandle {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(join) = self.join.take() {
            let _ = join.join();
        }
    }
}

/// The client's thread state.
struct Client {
    connection: Connection,
    bus: TelemetryBus<Telemetry>,
    decoder: Decoder,
    /// Our subscription ids to the channels they carry.
    subscriptions: HashMap<u32, (u32, Channel)>,
    next_subscription: u32,
    /// Whether the command channel has been advertised.
    advertised: bool,
    link: Arc<Mutex<Link>>,
    counters: Arc<AttachCounters>,
}

impl Client {
    fn run(&mut self, info: ServerInfo, commands: &Receiver<Vec<u8>>, stop: &AtomicBool) {
        let ended = self.serve(info, commands, stop);
        if let Ok(mut link) = self.link.lock() {
            *link = Link::Disconnected(match ended {
                Ok(()) => "detached".into(),
                Err(e) => e.to_string(),
            });
        }
    }

    fn serve(
        &mut self,
        info: ServerInfo,
        commands: &Receiver<Vec<u8>>,
        stop: &AtomicBool,
    ) -> Result<(), ClientError> {
        self.take_info(info)?;
        while !stop.load(Ordering::Relaxed) {
            for json in commands.try_iter() {
                if self.advertised {
                    self.connection
                        .send_binary(client_message(COMMAND_CHANNEL_ID, &json))?;
                }
            }
            match self.connection.receive()? {
                None => {}
                Some(Ok(message)) => self.take(message)?,
                Some(Err(_)) => self.count(&self.counters.ignored),
            }
        }
        self.connection.close();
        Ok(())
    }

    fn count(&self, counter: &AtomicU64) {
        counter.fetch_add(1, Ordering::Relaxed);
    }

    fn take_info(&mut self, info: ServerInfo) -> Result<(), ClientError> {
        let commands = obeys_commands(&info);
        if let Ok(mut link) = self.link.lock() {
            *link = Link::Attached {
                server: info.name,
                commands,
            };
        }
        if commands && !self.advertised {
            self.connection.send_json(&advertise(
                COMMAND_CHANNEL_ID,
                COMMAND_TOPIC,
                COMMAND_SCHEMA,
            ))?;
            self.advertised = true;
        }
        Ok(())
    }

    fn take(&mut self, message: ServerMessage) -> Result<(), ClientError> {
        match message {
            ServerMessage::Info(info) => self.take_info(info)?,
            ServerMessage::Advertise(channels) => {
                let mut pairs = Vec::new();
                for c in channels {
                    let Some(ours) = Channel::of(&c.topic, &c.schema_name) else {
                        continue;
                    };
                    if c.encoding != MESSAGE_ENCODING
                        || self.subscriptions.values().any(|(id, _)| *id == c.id)
                    {
                        continue;
                    }
                    let id = self.next_subscription;
                    self.next_subscription += 1;
                    self.subscriptions.insert(id, (c.id, ours));
                    pairs.push((id, c.id));
                }
                if !pairs.is_empty() {
                    self.connection.send_json(&subscribe(&pairs))?;
                }
            }
            ServerMessage::Unadvertise(ids) => {
                self.subscriptions
                    .retain(|_, (channel, _)| !ids.contains(channel));
            }
            ServerMessage::Data {
                subscription,
                log_time_ns,
                payload,
            } => self.take_data(subscription, log_time_ns, &payload),
            ServerMessage::Status { .. } => {}
            ServerMessage::Unused(_) => self.count(&self.counters.ignored),
        }
        Ok(())
    }

    fn take_data(&mut self, subscription: u32, log_time_ns: u64, payload: &[u8]) {
        let Some(&(_, channel)) = self.subscriptions.get(&subscription) else {
            self.count(&self.counters.ignored);
            return;
        };
        self.count(&self.counters.messages);
        // The live protocol carries no sequence number: the log time ties a frame's parts.
        match self.decoder.message(channel, (log_time_ns, None), payload) {
            Ok(Some(record)) => {
                self.bus.publish(&record);
                self.count(&self.counters.records);
            }
            Ok(None) => {}
            Err(_) => self.count(&self.counters.ignored),
        }
        self.counters
            .incomplete_frames
            .store(self.decoder.incomplete(), Ordering::Relaxed);
    }
}
