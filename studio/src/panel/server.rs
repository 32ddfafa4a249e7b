//! The panel's server: one TCP port serves the embedded page (`GET /`, `/panel.js`,
//! `/panel.css`) and the websocket (`GET /ws`, tungstenite), one thread per connection.
//!
//! Invariants:
//! - binds where it is told (the CLI defaults to 127.0.0.1);
//! - a websocket upgrade is accepted only when its `Origin` is one of the server's own page
//!   origins, so no other page open in the browser can drive the session;
//! - nothing a client sends can crash the server: a request header over 8 KiB, a message over
//!   [`protocol::MAX_CLIENT_MESSAGE`], a binary frame, a malformed message or a broken
//!   connection drops that client with one `panel:` log line; the others go on;
//! - every client sees the same state: the hub keeps the latest message of each kind and
//!   replays them to a client that joins late, then broadcasts each new one to all;
//! - a client that stops reading is dropped (bounded queue), never blocks the watch loop.

use super::protocol::{self, ClientMessage, ProtocolError, ServerMessage};
use std::collections::BTreeMap;
use std::io::{Cursor, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, Sender, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tungstenite::protocol::WebSocketConfig;
use tungstenite::{HandshakeError, Message, WebSocket};

const INDEX_HTML: &str = include_str!("web/index.html");
const PANEL_JS: &str = include_str!("web/panel.js");
const PANEL_CSS: &str = include_str!("web/panel.css");

/// Largest HTTP request header read.
const MAX_REQUEST_HEAD: usize = 8 * 1024;
/// Connections served at once (each is a thread).
const MAX_CONNECTIONS: usize = 64;
/// Messages queued for one client before it counts as stalled and is dropped.
const CLIENT_QUEUE: usize = 1024;
/// How often a connection thread looks for messages to send.
const POLL: Duration = Duration::from_millis(25);

/// The latest message of each kind (replayed to late joiners) and the clients' queues.
#[derive(Default)]
pub struct Hub {
    inner: Mutex<HubState>,
}

#[derive(Default)]
struct HubState {
    /// By replay order (see [`replay_rank`]).
    latest: BTreeMap<u8, Arc<str>>,
    clients: Vec<(u64, SyncSender<Arc<str>>)>,
    next_id: u64,
}

/// The order a late joiner receives the state in; `None`: one-off messages, not kept.
fn replay_rank(m: &ServerMessage) -> Option<u8> {
    Some(match m {
        ServerMessage::Hello { .. } => 0,
        ServerMessage::Variants { .. } => 1,
        ServerMessage::Tunables { .. } => 2,
        ServerMessage::Diagnostics { .. } => 3,
        ServerMessage::Plan(_) => 4,
        ServerMessage::Progress { .. } => 5,
        ServerMessage::Status { .. } => 6,
        ServerMessage::Seek { .. } => 7,
        ServerMessage::Notice { .. } => return None,
    })
}

impl Hub {
    /// Keeps `m` as the latest of its kind and sends it to every client.
    pub fn publish(&self, m: &ServerMessage) {
        let text: Arc<str> = m.to_json().into();
        let Ok(mut s) = self.inner.lock() else {
            return;
        };
        if let Some(rank) = replay_rank(m) {
            s.latest.insert(rank, text.clone());
        }
        s.clients
            .retain(|(id, tx)| match tx.try_send(text.clone()) {
                Ok(()) => true,
                Err(TrySendError::Full(_)) => {
                    eprintln!("panel: client {id} stopped reading; dropping it");
                    false
                }
                Err(TrySendError::Disconnected(_)) => false,
            });
    }

    /// A new client's id, its queue, and the state to send it first.
    fn join(&self) -> (u64, Receiver<Arc<str>>, Vec<Arc<str>>) {
        let (tx, rx) = mpsc::sync_channel(CLIENT_QUEUE);
        let mut s = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        s.next_id += 1;
        let id = s.next_id;
        s.clients.push((id, tx));
        (id, rx, s.latest.values().cloned().collect())
    }

    fn leave(&self, id: u64) {
        if let Ok(mut s) = self.inner.lock() {
            s.clients.retain(|(c, _)| *c != id);
        }
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.inner.lock().map_or(0, |s| s.clients.len())
    }
}

/// A running panel server; stops accepting when dropped.
pub struct Server {
    addr: SocketAddr,
    hub: Arc<Hub>,
    commands: Receiver<ClientMessage>,
    stop: Arc<AtomicBool>,
}

impl Server {
    /// Binds `addr` (port 0: any free port) and serves in background threads.
    pub fn start(addr: SocketAddr) -> Result<Server, String> {
        let listener =
            TcpListener::bind(addr).map_err(|e| format!("panel: cannot listen on {addr}: {e}"))?;
        let addr = listener
            .local_addr()
            .map_err(|e| format!("panel: {addr}: {e}"))?;
        listener
            .set_nonblocking(true)
            .map_err(|e| format!("panel: {addr}: {e}"))?;
        let hub = Arc::new(Hub::default());
        let (tx, commands) = mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        let origins = Arc::new(own_origins(addr));
        let (h, s) = (hub.clone(), stop.clone());
        std::thread::spawn(move || accept_loop(listener, h, tx, origins, s));
        Ok(Server {
            addr,
            hub,
            commands,
            stop,
        })
    }

    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's URL.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    pub fn hub(&self) -> &Arc<Hub> {
        &self.hub
    }

    /// Commands from the browsers, checked, in arrival order.
    pub fn commands(&self) -> &Receiver<ClientMessage> {
        &self.commands
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// The origins of the server's own page: `http://ADDR:PORT`, plus `localhost` when bound to a
/// loopback address (browsers send the host the user typed).
fn own_origins(addr: SocketAddr) -> Vec<String> {
    let mut v = vec![format!("http://{addr}")];
    if addr.ip().is_loopback() {
        v.push(format!("http://localhost:{}", addr.port()));
    }
    v
}

fn accept_loop(
    listener: TcpListener,
    hub: Arc<Hub>,
    commands: Sender<ClientMessage>,
    origins: Arc<Vec<String>>,
    stop: Arc<AtomicBool>,
) {
    let live = Arc::new(AtomicUsize::new(0));
    while !stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((stream, peer)) => {
                if live.load(Ordering::Relaxed) >= MAX_CONNECTIONS {
                    eprintln!("panel: {peer}: too many connections; refused");
                    continue;
                }
                live.fetch_add(1, Ordering::Relaxed);
                let (h, c, o, l) = (hub.clone(), commands.clone(), origins.clone(), live.clone());
                std::thread::spawn(move || {
                    // A panic in one connection (there should be none) ends only that one.
                    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        if let Err(e) = connection(stream, &h, &c, &o) {
                            eprintln!("panel: {peer}: {e}");
                        }
                    }));
                    l.fetch_sub(1, Ordering::Relaxed);
                });
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(20));
            }
            Err(e) => {
                eprintln!("panel: accept: {e}");
                std::thread::sleep(Duration::from_millis(100));
            }
        }
    }
}

/// A request head: method, path, lower-cased headers; and the bytes read past it.
struct Head {
    method: String,
    path: String,
    headers: Vec<(String, String)>,
}

impl Head {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// Reads up to the blank line ending the head (bounded); returns it and all bytes read.
fn read_head(stream: &mut TcpStream) -> Result<(Head, Vec<u8>), String> {
    let mut buf = Vec::with_capacity(1024);
    let mut chunk = [0u8; 1024];
    let end = loop {
        if let Some(i) = buf.windows(4).position(|w| w == b"\r\n\r\n") {
            break i;
        }
        if buf.len() > MAX_REQUEST_HEAD {
            return Err(format!(
                "request head over {MAX_REQUEST_HEAD} bytes; dropped"
            ));
        }
        let n = stream
            .read(&mut chunk)
            .map_err(|e| format!("reading the request: {e}"))?;
        if n == 0 {
            return Err("closed before sending a request".into());
        }
        buf.extend_from_slice(&chunk[..n]);
    };
    let text = std::str::from_utf8(&buf[..end]).map_err(|_| "request head is not UTF-8")?;
    let mut lines = text.split("\r\n");
    let mut first = lines.next().unwrap_or("").split(' ');
    let (method, path) = (
        first.next().unwrap_or("").to_string(),
        first.next().unwrap_or("").to_string(),
    );
    let headers = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(n, v)| (n.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect();
    Ok((
        Head {
            method,
            path,
            headers,
        },
        buf,
    ))
}

fn respond(stream: &mut TcpStream, status: &str, kind: &str, body: &[u8]) -> std::io::Result<()> {
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    stream.write_all(body)?;
    stream.flush()
}

fn connection(
    mut stream: TcpStream,
    hub: &Hub,
    commands: &Sender<ClientMessage>,
    origins: &[String],
) -> Result<(), String> {
    let io = |e: std::io::Error| e.to_string();
    stream.set_nonblocking(false).map_err(io)?;
    stream
        .set_read_timeout(Some(Duration::from_secs(10)))
        .map_err(io)?;
    stream
        .set_write_timeout(Some(Duration::from_secs(10)))
        .map_err(io)?;
    let (head, bytes) = read_head(&mut stream)?;
    if head.method != "GET" {
        respond(
            &mut stream,
            "405 Method Not Allowed",
            "text/plain",
            b"GET only\n",
        )
        .map_err(io)?;
        return Ok(());
    }
    let path = head.path.split('?').next().unwrap_or("");
    let (kind, body) = match path {
        "/ws" => return websocket(stream, &head, bytes, hub, commands, origins),
        "/" | "/index.html" => ("text/html; charset=utf-8", INDEX_HTML),
        "/panel.js" => ("text/javascript; charset=utf-8", PANEL_JS),
        "/panel.css" => ("text/css; charset=utf-8", PANEL_CSS),
        _ => {
            respond(&mut stream, "404 Not Found", "text/plain", b"not found\n").map_err(io)?;
            return Ok(());
        }
    };
    respond(&mut stream, "200 OK", kind, body.as_bytes()).map_err(io)
}

/// The bytes already read, then the socket.
struct Replay {
    read: Cursor<Vec<u8>>,
    stream: TcpStream,
}

impl Read for Replay {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.read.read(buf)?;
        if n > 0 {
            return Ok(n);
        }
        self.stream.read(buf)
    }
}

impl Write for Replay {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.stream.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.stream.flush()
    }
}

fn websocket(
    mut stream: TcpStream,
    head: &Head,
    bytes: Vec<u8>,
    hub: &Hub,
    commands: &Sender<ClientMessage>,
    origins: &[String],
) -> Result<(), String> {
    let origin = head.header("origin").unwrap_or("");
    if !origins.iter().any(|o| o == origin) {
        let _ = respond(
            &mut stream,
            "403 Forbidden",
            "text/plain",
            b"websocket connections are accepted from the panel's own page only\n",
        );
        return Err(format!(
            "refused a websocket from origin `{origin}` (only {})",
            origins.join(", ")
        ));
    }
    let config = WebSocketConfig::default()
        .max_message_size(Some(protocol::MAX_CLIENT_MESSAGE))
        .max_frame_size(Some(protocol::MAX_CLIENT_MESSAGE));
    let replay = Replay {
        read: Cursor::new(bytes),
        stream,
    };
    let mut ws = match tungstenite::accept_with_config(replay, Some(config)) {
        Ok(ws) => ws,
        Err(HandshakeError::Interrupted(_)) => return Err("websocket handshake timed out".into()),
        Err(HandshakeError::Failure(e)) => return Err(format!("websocket handshake: {e}")),
    };
    ws.get_mut()
        .stream
        .set_read_timeout(Some(POLL))
        .map_err(|e| e.to_string())?;
    let (id, rx, state) = hub.join();
    let r = serve(&mut ws, id, &rx, state, hub, commands);
    hub.leave(id);
    match &r {
        Ok(()) => eprintln!("panel: client {id} left"),
        Err(e) => {
            // Best effort: tell the client why, then drop it.
            let _ = ws.close(Some(tungstenite::protocol::CloseFrame {
                code: tungstenite::protocol::frame::coding::CloseCode::Policy,
                reason: e.chars().take(100).collect::<String>().into(),
            }));
            let _ = ws.flush();
        }
    }
    r.map_err(|e| format!("client {id} dropped: {e}"))
}

/// Sends the state, then alternates reading (with a short timeout) and sending.
fn serve(
    ws: &mut WebSocket<Replay>,
    id: u64,
    rx: &Receiver<Arc<str>>,
    state: Vec<Arc<str>>,
    hub: &Hub,
    commands: &Sender<ClientMessage>,
) -> Result<(), String> {
    eprintln!("panel: client {id} joined");
    for m in state {
        send(ws, &m)?;
    }
    loop {
        match ws.read() {
            Ok(Message::Text(t)) => match ClientMessage::parse(t.as_str()) {
                Ok(ClientMessage::Seek { t }) => hub.publish(&ServerMessage::Seek { t }),
                Ok(m) => {
                    if commands.send(m).is_err() {
                        return Ok(()); // the session ended
                    }
                }
                Err(e) => return Err(e.to_string()),
            },
            Ok(Message::Binary(_)) => return Err(ProtocolError::Binary.to_string()),
            Ok(Message::Close(_)) => {
                // Answer the close handshake, then stop.
                let _ = ws.flush();
                return Ok(());
            }
            Ok(_) => {} // ping, pong (answered by tungstenite), raw frames
            Err(tungstenite::Error::Io(e))
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(tungstenite::Error::ConnectionClosed | tungstenite::Error::AlreadyClosed) => {
                return Ok(());
            }
            Err(e) => return Err(e.to_string()),
        }
        loop {
            match rx.try_recv() {
                Ok(m) => send(ws, &m)?,
                Err(mpsc::TryRecvError::Empty) => break,
                Err(mpsc::TryRecvError::Disconnected) => return Ok(()),
            }
        }
    }
}

fn send(ws: &mut WebSocket<Replay>, text: &str) -> Result<(), String> {
    ws.send(Message::text(text)).map_err(|e| e.to_string())
}
