//! The panel server against hostile and broken clients (issue 8): a bad or missing `Origin`
//! is refused; oversized, binary, malformed, unknown, random and truncated frames, garbage
//! before the handshake and an endless request head each drop only their own client; through
//! all of it the server keeps serving the page, a well-behaved client stays connected and
//! receives broadcasts, and a late joiner receives the latest state.

use locoman_studio::panel::Server;
use locoman_studio::panel::protocol::{
    ClientMessage, Level, MAX_CLIENT_MESSAGE, ServerMessage, State,
};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket};

type Ws = WebSocket<TcpStream>;

fn start() -> Server {
    let s = Server::start("127.0.0.1:0".parse().unwrap()).expect("server starts");
    s.hub().publish(&ServerMessage::Hello {
        file: "/tmp/walk.loco".into(),
        task: "walk.loco".into(),
        rerun_url: None,
        can_save: true,
    });
    s
}

fn origin(addr: SocketAddr) -> String {
    format!("http://{addr}")
}

/// A websocket client with the given `Origin` (None: no header).
fn connect(addr: SocketAddr, origin: Option<&str>) -> Result<Ws, String> {
    let stream = TcpStream::connect(addr).map_err(|e| e.to_string())?;
    stream
        .set_read_timeout(Some(Duration::from_secs(10)))
        .unwrap();
    let mut req = format!("ws://{addr}/ws").into_client_request().unwrap();
    if let Some(o) = origin {
        req.headers_mut().insert("Origin", o.parse().unwrap());
    }
    tungstenite::client(req, stream)
        .map(|(ws, _)| ws)
        .map_err(|e| e.to_string())
}

/// Reads text messages until one satisfies `want` (or panics after 10 s).
fn expect(ws: &mut Ws, what: &str, want: impl Fn(&ServerMessage) -> bool) -> ServerMessage {
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(10) {
        match ws.read() {
            Ok(Message::Text(t)) => {
                let m = ServerMessage::parse(t.as_str()).expect("the server speaks the protocol");
                if want(&m) {
                    return m;
                }
            }
            Ok(_) => {}
            Err(e) => panic!("waiting for {what}: {e}"),
        }
    }
    panic!("no {what} within 10 s");
}

/// Whether the server closes `ws` (a close frame or EOF) within 5 s.
fn is_dropped(ws: &mut Ws) -> bool {
    ws.get_mut()
        .set_read_timeout(Some(Duration::from_secs(5)))
        .unwrap();
    loop {
        match ws.read() {
            Ok(Message::Close(_)) => return true,
            Ok(_) => {}
            Err(tungstenite::Error::Io(e))
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                return false;
            }
            Err(_) => return true,
        }
    }
}

/// A raw HTTP exchange: sends `request`, returns what came back before the server closed.
fn raw(addr: SocketAddr, request: &[u8]) -> String {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let _ = s.write_all(request);
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    String::from_utf8_lossy(&out).into_owned()
}

fn page_is_served(addr: SocketAddr) {
    let r = raw(
        addr,
        format!("GET / HTTP/1.1\r\nHost: {addr}\r\n\r\n").as_bytes(),
    );
    assert!(r.starts_with("HTTP/1.1 200"), "{r}");
    assert!(r.contains("/panel.js"), "the page loads its script: {r}");
}

/// A masked client frame (RFC 6455 §5.2).
fn frame(opcode: u8, fin: bool, payload: &[u8], claimed_len: Option<u64>) -> Vec<u8> {
    let mut f = vec![if fin { 0x80 } else { 0 } | opcode];
    let len = claimed_len.unwrap_or(payload.len() as u64);
    if len < 126 {
        f.push(0x80 | len as u8);
    } else if len <= u16::MAX as u64 {
        f.push(0x80 | 126);
        f.extend_from_slice(&(len as u16).to_be_bytes());
    } else {
        f.push(0x80 | 127);
        f.extend_from_slice(&len.to_be_bytes());
    }
    let mask = [0x37, 0xfa, 0x21, 0x3d];
    f.extend_from_slice(&mask);
    f.extend(payload.iter().enumerate().map(|(i, b)| b ^ mask[i % 4]));
    f
}

/// Deterministic pseudo-random bytes (xorshift), so a failure reproduces.
fn noise(seed: u64, n: usize) -> Vec<u8> {
    let mut x = seed.max(1);
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x as u8
        })
        .collect()
}

#[test]
fn origin_check_refuses_other_pages() {
    let s = start();
    let addr = s.addr();
    for bad in [
        Some("http://evil.example"),
        Some(&*format!("http://evil.example:{}", addr.port())),
        Some(&*format!("https://{addr}")),
        Some("null"),
        None,
    ] {
        let e = connect(addr, bad).expect_err("a foreign origin is refused");
        assert!(e.contains("403"), "{bad:?}: {e}");
    }
    let mut ok = connect(addr, Some(&origin(addr))).expect("the page's own origin is accepted");
    expect(&mut ok, "hello", |m| {
        matches!(m, ServerMessage::Hello { .. })
    });
    let mut local = connect(addr, Some(&format!("http://localhost:{}", addr.port())))
        .expect("localhost is the same page on a loopback bind");
    expect(&mut local, "hello", |m| {
        matches!(m, ServerMessage::Hello { .. })
    });
}

#[test]
fn hostile_clients_are_dropped_and_the_server_keeps_serving() {
    let s = start();
    let addr = s.addr();
    let o = origin(addr);
    let mut good = connect(addr, Some(&o)).unwrap();
    expect(&mut good, "hello", |m| {
        matches!(m, ServerMessage::Hello { .. })
    });

    // A valid command reaches the watch loop.
    let mut c = connect(addr, Some(&o)).unwrap();
    c.send(Message::text(ClientMessage::Replan {}.to_json()))
        .unwrap();
    let got = s
        .commands()
        .recv_timeout(Duration::from_secs(10))
        .expect("the command arrives");
    assert_eq!(got, ClientMessage::Replan {});

    // Oversized, binary, malformed, unknown-type and wrong-version messages: each dropped.
    let oversized = format!(
        r#"{{"version":1,"type":"save_parameter","name":"{}"}}"#,
        "x".repeat(MAX_CLIENT_MESSAGE + 1)
    );
    let bad: Vec<Message> = vec![
        Message::text(oversized),
        Message::binary(vec![1u8, 2, 3]),
        Message::text("{not json"),
        Message::text(r#"{"version":1,"type":"rm_rf"}"#),
        Message::text(r#"{"version":9,"type":"replan"}"#),
        Message::text(r#"{"version":1,"type":"save_parameter","name":"x","path":"/etc/passwd"}"#),
    ];
    for m in bad {
        let what = format!("{m:?}").chars().take(60).collect::<String>();
        let mut c = connect(addr, Some(&o)).unwrap();
        // A send may already fail when the server cut an oversized frame short.
        let _ = c.send(m);
        assert!(is_dropped(&mut c), "{what}: the client is dropped");
    }

    // Raw, broken websocket traffic after a real handshake.
    let raw_cases: Vec<(&str, Vec<u8>)> = vec![
        ("random bytes", noise(7, 4096)),
        (
            "a frame claiming 1 TiB",
            frame(0x1, true, b"{}", Some(1 << 40)),
        ),
        ("reserved opcode", frame(0x3, true, b"x", None)),
        ("continuation without start", frame(0x0, true, b"abc", None)),
        (
            "invalid UTF-8 text",
            frame(0x1, true, &[0xff, 0xfe, 0xfd], None),
        ),
        ("fragmented past the limit", {
            let mut v = frame(0x1, false, &vec![b'a'; MAX_CLIENT_MESSAGE / 2 + 10], None);
            v.extend(frame(
                0x0,
                true,
                &vec![b'a'; MAX_CLIENT_MESSAGE / 2 + 10],
                None,
            ));
            v
        }),
    ];
    for (what, bytes) in raw_cases {
        let mut c = connect(addr, Some(&o)).unwrap();
        let _ = c.get_mut().write_all(&bytes);
        assert!(is_dropped(&mut c), "{what}: the client is dropped");
    }
    for seed in 1..=20u64 {
        let mut c = connect(addr, Some(&o)).unwrap();
        let n = 1 + (seed as usize * 977) % 3000;
        let _ = c.get_mut().write_all(&noise(seed, n));
        // Random bytes may happen to form a valid frame header waiting for more: either way
        // the server must keep serving; close our side.
        drop(c);
    }

    // Disconnecting mid-message: a frame that announces 1000 bytes, 10 sent, then gone.
    {
        let mut c = connect(addr, Some(&o)).unwrap();
        let f = frame(0x1, true, &[b'a'; 1000], None);
        let _ = c.get_mut().write_all(&f[..20]);
        drop(c);
    }
    // Garbage instead of HTTP, an endless head, and a disconnect mid-handshake.
    let r = raw(addr, &noise(99, 2000));
    assert!(!r.contains("101"), "{r}");
    let r = raw(addr, &vec![b'a'; 20_000]);
    assert!(!r.contains("200 OK"), "{r}");
    {
        let mut t = TcpStream::connect(addr).unwrap();
        let _ = t.write_all(b"GET /ws HTTP/1.1\r\nHost: x\r\nUpgrade: webs");
    }
    let r = raw(addr, b"POST / HTTP/1.1\r\n\r\n");
    assert!(r.starts_with("HTTP/1.1 405"), "{r}");

    // Still serving: the page, the old client (broadcast), and a late joiner (latest state).
    page_is_served(addr);
    s.hub().publish(&ServerMessage::Status {
        state: State::Planned,
        run: Some(4),
        message: "plan #4".into(),
    });
    s.hub().publish(&ServerMessage::Notice {
        level: Level::Info,
        message: "one-off".into(),
    });
    expect(&mut good, "the broadcast status", |m| {
        matches!(m, ServerMessage::Status { run: Some(4), .. })
    });
    let mut late = connect(addr, Some(&o)).unwrap();
    expect(&mut late, "hello", |m| {
        matches!(m, ServerMessage::Hello { .. })
    });
    expect(&mut late, "the latest status", |m| {
        matches!(m, ServerMessage::Status { run: Some(4), .. })
    });
    // And the good client can still command.
    good.send(Message::text(ClientMessage::Cancel {}.to_json()))
        .unwrap();
    let got = s
        .commands()
        .recv_timeout(Duration::from_secs(10))
        .expect("the command arrives");
    assert_eq!(got, ClientMessage::Cancel {});
}

#[test]
fn seek_is_shared_by_every_client() {
    let s = start();
    let addr = s.addr();
    let o = origin(addr);
    let mut a = connect(addr, Some(&o)).unwrap();
    let mut b = connect(addr, Some(&o)).unwrap();
    expect(&mut b, "hello", |m| {
        matches!(m, ServerMessage::Hello { .. })
    });
    a.send(Message::text(ClientMessage::Seek { t: 0.75 }.to_json()))
        .unwrap();
    expect(&mut b, "the other client's seek", |m| {
        *m == ServerMessage::Seek { t: 0.75 }
    });
    let mut late = connect(addr, Some(&o)).unwrap();
    expect(&mut late, "the cursor", |m| {
        *m == ServerMessage::Seek { t: 0.75 }
    });
}
