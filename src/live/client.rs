//! A client of Foxglove's WebSocket protocol (subprotocol `foxglove.sdk.v1`, the one the
//! `foxglove` crate's server speaks with channel schemas inline), on `tungstenite`'s
//! synchronous client: the connection and its handshake, the server's messages parsed,
//! and what a client sends (subscribe, advertise a client channel, client message data).
//!
//! The protocol (github.com/foxglove/ws-protocol, docs/spec.md): the server's JSON text
//! messages carry an `op` — `serverInfo` (name, capabilities, metadata), `advertise`
//! (channels: id, topic, encoding, schemaName, schema), `unadvertise`, `status`, and
//! others this client does not use. Its binary messages start with an opcode byte; `0x01`
//! is message data: the subscription id (u32 LE), the log time (u64 LE, ns), the message.
//! A client subscribes with `{"op":"subscribe","subscriptions":[{id, channelId}]}`,
//! advertises its own channels with `{"op":"advertise","channels":[{id, topic,
//! encoding, schemaName}]}` (when the server has the `clientPublish` capability), and
//! publishes on one with a binary message: opcode `0x01`, the channel id (u32 LE), the
//! message.
//!
//! Nothing here panics on what a server sends: every message is parsed into a
//! [`ServerMessage`] or a reason it is not one.

use std::collections::HashMap;
use std::io::ErrorKind;
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

use serde::Deserialize;
use serde_json::{Value, json};
use tungstenite::client::IntoClientRequest;
use tungstenite::handshake::HandshakeError;
use tungstenite::http::HeaderValue;
use tungstenite::protocol::frame::CloseFrame;
use tungstenite::{Message, WebSocket};

/// The subprotocol asked for.
pub const SUBPROTOCOL: &str = "foxglove.sdk.v1";
/// The server's binary opcode of message data, and the client's.
pub const MESSAGE_DATA: u8 = 0x01;
/// The capability a server needs for a client to publish.
pub const CLIENT_PUBLISH: &str = "clientPublish";

/// Why there is no connection (any more).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClientError {
    #[error("`{url}` is not a ws://HOST:PORT address: {reason}")]
    BadUrl { url: String, reason: String },
    #[error("cannot reach {addr}: {reason}")]
    Unreachable { addr: String, reason: String },
    #[error("{addr} is not a Foxglove WebSocket server: {reason}")]
    NotFoxglove { addr: String, reason: String },
    #[error("{addr} does not speak the subprotocol {SUBPROTOCOL}: {reason}")]
    Subprotocol { addr: String, reason: String },
    #[error("the server at {addr} closed the connection{reason}")]
    Closed { addr: String, reason: String },
    #[error("the connection to {addr} failed: {reason}")]
    Broken { addr: String, reason: String },
}

/// A channel the server advertised.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct AdvertisedChannel {
    pub id: u32,
    pub topic: String,
    pub encoding: String,
    pub schema_name: String,
}

/// The server's `serverInfo`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ServerInfo {
    pub name: String,
    #[serde(default)]
    pub capabilities: Vec<String>,
    #[serde(default)]
    pub metadata: HashMap<String, String>,
}

/// A message from the server.
#[derive(Debug, Clone, PartialEq)]
pub enum ServerMessage {
    Info(ServerInfo),
    Advertise(Vec<AdvertisedChannel>),
    Unadvertise(Vec<u32>),
    /// A status message (level 0 info, 1 warning, 2 error).
    Status {
        level: u8,
        message: String,
    },
    /// Message data on a subscription.
    Data {
        subscription: u32,
        log_time_ns: u64,
        payload: Vec<u8>,
    },
    /// An operation of the protocol this client does not use (`time`,
    /// `advertiseServices`, a binary opcode other than message data...).
    Unused(String),
}

#[derive(Deserialize)]
struct Op {
    op: String,
}

#[derive(Deserialize)]
struct Channels {
    channels: Vec<AdvertisedChannel>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct ChannelIds {
    channel_ids: Vec<u32>,
}

#[derive(Deserialize)]
struct Status {
    level: u8,
    message: String,
}

fn field<T: serde::de::DeserializeOwned>(text: &str, op: &str) -> Result<T, String> {
    serde_json::from_str(text).map_err(|e| format!("`{op}`: {e}"))
}

/// A text message of the server.
pub fn parse_text(text: &str) -> Result<ServerMessage, String> {
    let Op { op } =
        serde_json::from_str(text).map_err(|e| format!("not a message of the protocol: {e}"))?;
    Ok(match op.as_str() {
        "serverInfo" => ServerMessage::Info(field(text, &op)?),
        "advertise" => ServerMessage::Advertise(field::<Channels>(text, &op)?.channels),
        "unadvertise" => ServerMessage::Unadvertise(field::<ChannelIds>(text, &op)?.channel_ids),
        "status" => {
            let Status { level, message } = field(text, &op)?;
            ServerMessage::Status { level, message }
        }
        _ => ServerMessage::Unused(op),
    })
}

/// A binary message of the server.
pub fn parse_binary(bytes: &[u8]) -> Result<ServerMessage, String> {
    let Some((&opcode, rest)) = bytes.split_first() else {
        return Err("an empty binary message".into());
    };
    if opcode != MESSAGE_DATA {
        return Ok(ServerMessage::Unused(format!(
            "binary opcode 0x{opcode:02x}"
        )));
    }
    let Some((id, rest)) = rest.split_first_chunk::<4>() else {
        return Err("message data cut off before its subscription id".into());
    };
    let Some((time, payload)) = rest.split_first_chunk::<8>() else {
        return Err("message data cut off before its log time".into());
    };
    Ok(ServerMessage::Data {
        subscription: u32::from_le_bytes(*id),
        log_time_ns: u64::from_le_bytes(*time),
        payload: payload.to_vec(),
    })
}

/// The `subscribe` message for `(subscription id, channel id)` pairs.
pub fn subscribe(pairs: &[(u32, u32)]) -> Value {
    let subscriptions: Vec<Value> = pairs
        .iter()
        .map(|(id, channel)| json!({"id": id, "channelId": channel}))
        .collect();
    json!({"op": "subscribe", "subscriptions": subscriptions})
}

/// The client `advertise` message of one JSON channel.
pub fn advertise(id: u32, topic: &str, schema_name: &str) -> Value {
    json!({"op": "advertise", "channels": [
        {"id": id, "topic": topic, "encoding": "json", "schemaName": schema_name}
    ]})
}

/// The binary client message data of `payload` on client channel `id`.
pub fn client_message(id: u32, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(5 + payload.len());
    out.push(MESSAGE_DATA);
    out.extend_from_slice(&id.to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// An open connection.
pub struct Connection {
    socket: WebSocket<TcpStream>,
    /// HOST:PORT, as errors name it.
    addr: String,
}

/// How long reading waits before [`Connection::receive`] says there is nothing yet.
pub const POLL: Duration = Duration::from_millis(50);

impl Connection {
    /// Connect to `url` (`ws://HOST:PORT`) and complete the WebSocket handshake asking for
    /// [`SUBPROTOCOL`], each within `timeout`.
    pub fn open(url: &str, timeout: Duration) -> Result<Self, ClientError> {
        let bad = |reason: String| ClientError::BadUrl {
            url: url.to_owned(),
            reason,
        };
        let mut request = url.into_client_request().map_err(|e| bad(e.to_string()))?;
        let uri = request.uri().clone();
        match uri.scheme_str() {
            Some("ws") => {}
            Some("wss") => return Err(bad("wss (TLS) is not supported; use ws://".into())),
            other => {
                return Err(bad(format!(
                    "the scheme must be ws, got {}",
                    other.unwrap_or("none")
                )));
            }
        }
        let host = uri.host().ok_or_else(|| bad("no host".into()))?;
        let port = uri.port_u16().ok_or_else(|| bad("no port".into()))?;
        let addr = format!("{host}:{port}");
        request.headers_mut().insert(
            "Sec-WebSocket-Protocol",
            HeaderValue::from_static(SUBPROTOCOL),
        );
        let unreachable = |reason: String| ClientError::Unreachable {
            addr: addr.clone(),
            reason,
        };
        let host = host.trim_start_matches('[').trim_end_matches(']');
        let targets: Vec<_> = (host, port)
            .to_socket_addrs()
            .map_err(|e| unreachable(e.to_string()))?
            .collect();
        let mut last = "the name has no address".to_owned();
        let mut stream = None;
        for target in targets {
            match TcpStream::connect_timeout(&target, timeout) {
                Ok(s) => {
                    stream = Some(s);
                    break;
                }
                Err(e) if e.kind() == ErrorKind::ConnectionRefused => {
                    last = "connection refused (is a `reorient … --live` running there?)".into();
                }
                Err(e) => last = e.to_string(),
            }
        }
        let stream = stream.ok_or_else(|| unreachable(last))?;
        let io = |e: std::io::Error| unreachable(e.to_string());
        stream.set_read_timeout(Some(timeout)).map_err(io)?;
        stream.set_write_timeout(Some(timeout)).map_err(io)?;
        stream.set_nodelay(true).map_err(io)?;
        let (socket, _response) =
            tungstenite::client(request, stream).map_err(|e| handshake_error(&addr, e))?;
        socket.get_ref().set_read_timeout(Some(POLL)).map_err(io)?;
        Ok(Self { socket, addr })
    }

    /// HOST:PORT of the server.
    pub fn addr(&self) -> &str {
        &self.addr
    }

    /// The next message; `Ok(None)` when none came within [`POLL`]. A message that is not
    /// one of the protocol is `Ok(Some(Err(why)))`: the connection goes on.
    pub fn receive(&mut self) -> Result<Option<Result<ServerMessage, String>>, ClientError> {
        match self.socket.read() {
            Ok(Message::Text(text)) => Ok(Some(parse_text(text.as_str()))),
            Ok(Message::Binary(bytes)) => Ok(Some(parse_binary(&bytes))),
            Ok(Message::Close(frame)) => Err(self.closed(frame.as_ref())),
            // Pings are answered by tungstenite; frames are not given by read.
            Ok(Message::Ping(_) | Message::Pong(_) | Message::Frame(_)) => Ok(None),
            Err(tungstenite::Error::Io(e))
                if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) =>
            {
                Ok(None)
            }
            Err(e) => Err(self.failed(e)),
        }
    }

    /// Send a JSON text message.
    pub fn send_json(&mut self, value: &Value) -> Result<(), ClientError> {
        let text = value.to_string();
        self.socket
            .send(Message::text(text))
            .map_err(|e| self.failed(e))
    }

    /// Send a binary message.
    pub fn send_binary(&mut self, bytes: Vec<u8>) -> Result<(), ClientError> {
        self.socket
            .send(Message::binary(bytes))
            .map_err(|e| self.failed(e))
    }

    /// Close the connection (a courtesy: errors are of no interest when leaving).
    pub fn close(&mut self) {
        let _ = self.socket.close(None);
        let _ = self.socket.flush();
    }

    fn closed(&self, frame: Option<&CloseFrame>) -> ClientError {
        let reason = match frame {
            Some(f) if !f.reason.is_empty() => format!(" ({})", f.reason),
            _ => String::new(),
        };
        ClientError::Closed {
            addr: self.addr.clone(),
            reason,
        }
    }

    fn failed(&self, e: tungstenite::Error) -> ClientError {
        match e {
            tungstenite::Error::ConnectionClosed | tungstenite::Error::AlreadyClosed => {
                ClientError::Closed {
                    addr: self.addr.clone(),
                    reason: String::new(),
                }
            }
            tungstenite::Error::Io(e)
                if matches!(
                    e.kind(),
                    ErrorKind::ConnectionReset | ErrorKind::BrokenPipe | ErrorKind::UnexpectedEof
                ) =>
            {
                ClientError::Closed {
                    addr: self.addr.clone(),
                    reason: format!(" ({e})"),
                }
            }
            other => ClientError::Broken {
                addr: self.addr.clone(),
                reason: other.to_string(),
            },
        }
    }
}

/// The handshake's failure in words: the crate's server answers HTTP 400 to a client that
/// offers none of its subprotocols; anything that is not a WebSocket answer is not a
/// Foxglove server.
fn handshake_error(
    addr: &str,
    e: HandshakeError<tungstenite::ClientHandshake<TcpStream>>,
) -> ClientError {
    use tungstenite::error::ProtocolError;
    let addr = addr.to_owned();
    let e = match e {
        HandshakeError::Failure(e) => e,
        HandshakeError::Interrupted(_) => {
            return ClientError::NotFoxglove {
                addr,
                reason: "no answer to the WebSocket handshake in time".into(),
            };
        }
    };
    match e {
        tungstenite::Error::Http(response) if response.status().as_u16() == 400 => {
            let body = response
                .body()
                .as_deref()
                .map(|b| String::from_utf8_lossy(b).trim().to_owned())
                .filter(|b| !b.is_empty())
                .unwrap_or_else(|| "no reason given".into());
            ClientError::Subprotocol {
                addr,
                reason: format!("the server answered HTTP 400 ({body})"),
            }
        }
        tungstenite::Error::Http(response) => ClientError::NotFoxglove {
            addr,
            reason: format!(
                "it answered the WebSocket handshake with HTTP {}",
                response.status()
            ),
        },
        tungstenite::Error::Protocol(ProtocolError::SecWebSocketSubProtocolError(why)) => {
            ClientError::Subprotocol {
                addr,
                reason: why.to_string(),
            }
        }
        tungstenite::Error::Io(e)
            if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) =>
        {
            ClientError::NotFoxglove {
                addr,
                reason: "no answer to the WebSocket handshake in time".into(),
            }
        }
        tungstenite::Error::Io(e) => ClientError::NotFoxglove {
            addr,
            reason: format!("the connection ended during the WebSocket handshake ({e})"),
        },
        other => ClientError::NotFoxglove {
            addr,
            reason: format!("its answer is not a WebSocket handshake ({other})"),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_data_is_split_as_the_spec_lays_it_out() {
        let mut bytes = vec![0x01];
        bytes.extend_from_slice(&7u32.to_le_bytes());
        bytes.extend_from_slice(&1_234_567_890_123u64.to_le_bytes());
        bytes.extend_from_slice(b"{}");
        assert_eq!(
            parse_binary(&bytes),
            Ok(ServerMessage::Data {
                subscription: 7,
                log_time_ns: 1_234_567_890_123,
                payload: b"{}".to_vec(),
            })
        );
        assert!(parse_binary(&bytes[..9]).is_err());
        assert!(parse_binary(&[]).is_err());
        assert_eq!(
            parse_binary(&[0x02, 0, 0]),
            Ok(ServerMessage::Unused("binary opcode 0x02".into()))
        );
    }

    #[test]
    fn text_messages_are_parsed_or_said_why_not() {
        let info = r#"{"op":"serverInfo","name":"s","capabilities":["clientPublish"],
            "supportedEncodings":["json"],"metadata":{"k":"v"},"sessionId":"1"}"#;
        let Ok(ServerMessage::Info(info)) = parse_text(info) else {
            panic!("a serverInfo");
        };
        assert_eq!(info.capabilities, [CLIENT_PUBLISH]);
        assert_eq!(info.metadata.get("k").map(String::as_str), Some("v"));
        let advertise = r#"{"op":"advertise","channels":[{"id":3,"topic":"/t","encoding":"json",
            "schemaName":"s.T","schemaEncoding":"jsonschema","schema":"{}"}]}"#;
        assert_eq!(
            parse_text(advertise),
            Ok(ServerMessage::Advertise(vec![AdvertisedChannel {
                id: 3,
                topic: "/t".into(),
                encoding: "json".into(),
                schema_name: "s.T".into(),
            }]))
        );
        assert_eq!(
            parse_text(r#"{"op":"unadvertise","channelIds":[3]}"#),
            Ok(ServerMessage::Unadvertise(vec![3]))
        );
        assert_eq!(
            parse_text(r#"{"op":"time","timestamp":1}"#),
            Ok(ServerMessage::Unused("time".into()))
        );
        for bad in ["garbage", "{}", r#"{"op":"advertise"}"#] {
            assert!(parse_text(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_client_message_is_the_opcode_the_channel_and_the_payload() {
        assert_eq!(client_message(2, b"{}"), [0x01, 2, 0, 0, 0, b'{', b'}']);
        assert_eq!(
            subscribe(&[(1, 10)]),
            json!({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 10}]})
        );
    }
}
