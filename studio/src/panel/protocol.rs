//! The panel's message protocol, version [`VERSION`] (documented in `docs/panel-protocol.md`).
//!
//! Every message is one JSON object in one websocket text frame, with a `version` and a
//! `type` field. The server sends [`ServerMessage`]s; the client sends [`ClientMessage`]s.
//! Client input is untrusted: [`ClientMessage::parse`] bounds its size, requires the exact
//! version, refuses unknown types and unknown fields, and checks numbers are finite, so
//! nothing a browser sends can reach the watch loop unchecked.

use serde::{Deserialize, Serialize};
use std::fmt;

/// The protocol version this build speaks; a client message with another version is refused.
pub const VERSION: u32 = 1;

/// The largest client message accepted, bytes (client messages are small commands).
pub const MAX_CLIENT_MESSAGE: usize = 16 * 1024;

/// A message from the server, with its `version` added on the wire by [`ServerMessage::to_json`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ServerMessage {
    /// First message on every connection: what is watched and what the server allows.
    Hello {
        /// The watched task file (absolute path).
        file: String,
        /// The task's name (the file name).
        task: String,
        /// The Rerun web viewer of this session, when it serves one.
        rerun_url: Option<String>,
        /// Whether `save_parameter` may write the task file.
        can_save: bool,
    },
    /// The variants of the task and the one planned (`None`: the base task).
    Variants {
        current: Option<String>,
        variants: Vec<String>,
    },
    /// The tunable values of the watched task file.
    Tunables { parameters: Vec<Tunable> },
    /// The diagnostics of the latest compilation.
    Diagnostics {
        items: Vec<DiagnosticItem>,
        /// Why nothing could be compiled besides diagnostics (unreadable file, unknown variant).
        failure: Option<String>,
    },
    /// Planner progress of run `run`.
    Progress {
        run: u64,
        nodes: usize,
        edges: usize,
        extensions: u64,
        solutions: usize,
        /// `None` while no solution is known.
        best_cost: Option<f64>,
        elapsed_s: f64,
    },
    /// The plan of run `run`.
    Plan(PlanSummary),
    /// What the session is doing.
    Status {
        state: State,
        /// The planning run concerned, if any.
        run: Option<u64>,
        message: String,
    },
    /// A one-off note for the user (a save, a pack, a refused command).
    Notice { level: Level, message: String },
    /// The shared time cursor (s from the plan's start), so every browser scrubs together.
    Seek { t: f64 },
}

/// What the watch session is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum State {
    Compiling,
    Planning,
    Planned,
    /// The task has errors; the last good plan stays shown.
    Errors,
    Cancelled,
    Idle,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Level {
    Info,
    Warning,
    Error,
}

/// One tunable value: `tunable(value, lo..hi)` in the task file, in its written unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tunable {
    /// The `let` name, or the property's block path (`task.goal.base.x`).
    pub name: String,
    /// The value in use (an override, or the file's).
    pub value: f64,
    /// The value written in the file.
    pub file_value: f64,
    /// The unit as written (`""` for a plain number).
    pub unit: String,
    pub lo: f64,
    pub hi: f64,
    /// `file:line:column` of the value.
    pub location: String,
    /// Byte range of the value's number in the task file.
    pub span: [u32; 2],
    /// Why the panel cannot change it (e.g. the value is an expression), if it cannot.
    pub fixed: Option<String>,
}

/// One diagnostic, located.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticItem {
    pub severity: Level,
    pub code: String,
    pub message: String,
    pub file: String,
    pub line: usize,
    pub column: usize,
}

/// What the page draws of a plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanSummary {
    pub run: u64,
    pub solved: bool,
    /// Why there is no plan (then `end_effectors` is empty).
    pub failure: Option<String>,
    /// Duration of the motion, s.
    pub duration: f64,
    pub cost: f64,
    pub planned_in_s: f64,
    /// Base position at the end.
    pub base_end: [f64; 3],
    /// Every contact name used, in first-use order (the page colours them in this order).
    pub contacts: Vec<String>,
    pub end_effectors: Vec<EndEffectorTrack>,
}

/// The mode timeline and force time series of one end effector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EndEffectorTrack {
    pub name: String,
    /// Maximal runs of one contact (`ground`, an object contact, or `none`).
    pub modes: Vec<ModeSpan>,
    /// Sample times, s, and force components in world axes, N.
    pub t: Vec<f64>,
    pub force: [Vec<f64>; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModeSpan {
    pub t0: f64,
    pub t1: f64,
    pub contact: String,
}

impl ServerMessage {
    /// The wire form: the message's fields plus `version`.
    pub fn to_json(&self) -> String {
        let mut v = serde_json::to_value(self).expect("server messages serialise");
        if let serde_json::Value::Object(m) = &mut v {
            m.insert("version".into(), VERSION.into());
        }
        v.to_string()
    }

    /// Reads a server message (used by tests and tools; the server never reads its own).
    pub fn parse(text: &str) -> Result<Self, ProtocolError> {
        let body = envelope(text, usize::MAX)?;
        serde_json::from_value(body).map_err(|e| ProtocolError::Malformed(e.to_string()))
    }
}

/// A message from a browser.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ClientMessage {
    /// Override a tunable (in its written unit) and replan; the file is not touched.
    SetParameter { name: String, value: f64 },
    /// Plan another variant (`None`: the base task).
    ChooseVariant { variant: Option<String> },
    /// Plan again even if the problem is unchanged.
    Replan {},
    /// Stop the planning in progress.
    Cancel {},
    /// Write the task pack of the current problem next to the task file.
    CompilePack {},
    /// Move the shared time cursor.
    Seek { t: f64 },
    /// Write a tunable's current value into the task file (at its span).
    SaveParameter { name: String },
}

impl ClientMessage {
    /// The wire form (for tests and tools).
    pub fn to_json(&self) -> String {
        let mut v = serde_json::to_value(self).expect("client messages serialise");
        if let serde_json::Value::Object(m) = &mut v {
            m.insert("version".into(), VERSION.into());
        }
        v.to_string()
    }

    /// Checks and reads one message from a browser (see the module docs).
    pub fn parse(text: &str) -> Result<Self, ProtocolError> {
        let body = envelope(text, MAX_CLIENT_MESSAGE)?;
        let kind = body
            .get("type")
            .and_then(|t| t.as_str())
            .ok_or(ProtocolError::MissingType)?
            .to_string();
        const KNOWN: &[&str] = &[
            "set_parameter",
            "choose_variant",
            "replan",
            "cancel",
            "compile_pack",
            "seek",
            "save_parameter",
        ];
        if !KNOWN.contains(&kind.as_str()) {
            return Err(ProtocolError::UnknownType(kind));
        }
        let m: ClientMessage = serde_json::from_value(body)
            .map_err(|e| ProtocolError::Malformed(format!("`{kind}`: {e}")))?;
        match &m {
            ClientMessage::SetParameter { value: x, .. } | ClientMessage::Seek { t: x }
                if !x.is_finite() =>
            {
                Err(ProtocolError::Malformed(format!(
                    "`{kind}`: not a finite number"
                )))
            }
            _ => Ok(m),
        }
    }
}

/// Size, JSON object, `version`; returns the object without `version`.
fn envelope(text: &str, max: usize) -> Result<serde_json::Value, ProtocolError> {
    if text.len() > max {
        return Err(ProtocolError::TooLarge {
            len: text.len(),
            max,
        });
    }
    let v: serde_json::Value =
        serde_json::from_str(text).map_err(|e| ProtocolError::NotJson(e.to_string()))?;
    let serde_json::Value::Object(mut m) = v else {
        return Err(ProtocolError::NotObject);
    };
    match m.remove("version") {
        None => Err(ProtocolError::MissingVersion),
        Some(serde_json::Value::Number(n)) if n.as_u64() == Some(u64::from(VERSION)) => {
            Ok(serde_json::Value::Object(m))
        }
        Some(other) => Err(ProtocolError::WrongVersion(other.to_string())),
    }
}

/// Why a message was refused.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ProtocolError {
    TooLarge {
        len: usize,
        max: usize,
    },
    NotJson(String),
    NotObject,
    MissingVersion,
    WrongVersion(String),
    MissingType,
    UnknownType(String),
    Malformed(String),
    /// A binary frame (the protocol is text only).
    Binary,
}

impl fmt::Display for ProtocolError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProtocolError::TooLarge { len, max } => {
                write!(f, "message of {len} bytes exceeds the limit of {max} bytes")
            }
            ProtocolError::NotJson(e) => write!(f, "not JSON: {e}"),
            ProtocolError::NotObject => write!(f, "a message must be a JSON object"),
            ProtocolError::MissingVersion => write!(f, "the message has no `version` field"),
            ProtocolError::WrongVersion(v) => {
                write!(
                    f,
                    "protocol version {v} is not supported (this server speaks {VERSION})"
                )
            }
            ProtocolError::MissingType => write!(f, "the message has no `type` text field"),
            ProtocolError::UnknownType(t) => write!(f, "unknown message type `{t}`"),
            ProtocolError::Malformed(e) => write!(f, "malformed message {e}"),
            ProtocolError::Binary => write!(f, "binary frames are not part of the protocol"),
        }
    }
}

impl std::error::Error for ProtocolError {}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_client() -> Vec<ClientMessage> {
        vec![
            ClientMessage::SetParameter {
                name: "goal_x".into(),
                value: 1.25,
            },
            ClientMessage::ChooseVariant {
                variant: Some("pull".into()),
            },
            ClientMessage::ChooseVariant { variant: None },
            ClientMessage::Replan {},
            ClientMessage::Cancel {},
            ClientMessage::CompilePack {},
            ClientMessage::Seek { t: 0.5 },
            ClientMessage::SaveParameter {
                name: "goal_x".into(),
            },
        ]
    }

    #[test]
    fn client_messages_round_trip() {
        for m in all_client() {
            let json = m.to_json();
            assert!(json.contains("\"version\":1"), "{json}");
            assert_eq!(ClientMessage::parse(&json), Ok(m));
        }
    }

    #[test]
    fn server_messages_round_trip() {
        let plan = PlanSummary {
            run: 3,
            solved: true,
            failure: None,
            duration: 1.4,
            cost: 2.5,
            planned_in_s: 3.0,
            base_end: [1.0, 0.0, 0.5],
            contacts: vec!["ground".into(), "none".into()],
            end_effectors: vec![EndEffectorTrack {
                name: "LF_FOOT".into(),
                modes: vec![ModeSpan {
                    t0: 0.0,
                    t1: 0.5,
                    contact: "ground".into(),
                }],
                t: vec![0.0, 0.5],
                force: [vec![0.0, 1.0], vec![0.0, 0.0], vec![50.0, 60.0]],
            }],
        };
        let all = vec![
            ServerMessage::Hello {
                file: "/t/walk.loco".into(),
                task: "walk.loco".into(),
                rerun_url: None,
                can_save: true,
            },
            ServerMessage::Variants {
                current: None,
                variants: vec!["a".into()],
            },
            ServerMessage::Tunables {
                parameters: vec![Tunable {
                    name: "goal_x".into(),
                    value: 1.0,
                    file_value: 1.0,
                    unit: "m".into(),
                    lo: 0.5,
                    hi: 2.0,
                    location: "walk.loco:3:20".into(),
                    span: [40, 41],
                    fixed: None,
                }],
            },
            ServerMessage::Diagnostics {
                items: vec![DiagnosticItem {
                    severity: Level::Error,
                    code: "E0101".into(),
                    message: "expected a value".into(),
                    file: "walk.loco".into(),
                    line: 3,
                    column: 7,
                }],
                failure: None,
            },
            ServerMessage::Progress {
                run: 1,
                nodes: 4,
                edges: 3,
                extensions: 9,
                solutions: 0,
                best_cost: None,
                elapsed_s: 0.3,
            },
            ServerMessage::Plan(plan),
            ServerMessage::Status {
                state: State::Planning,
                run: Some(1),
                message: "planning #1".into(),
            },
            ServerMessage::Notice {
                level: Level::Info,
                message: "saved".into(),
            },
            ServerMessage::Seek { t: 0.25 },
        ];
        for m in all {
            assert_eq!(ServerMessage::parse(&m.to_json()), Ok(m));
        }
    }

    #[test]
    fn unknown_and_malformed_messages_are_refused_clearly() {
        let cases: &[(&str, &str)] = &[
            ("", "not JSON"),
            ("{", "not JSON"),
            ("[1,2]", "JSON object"),
            ("\"replan\"", "JSON object"),
            (r#"{"type":"replan"}"#, "no `version`"),
            (
                r#"{"version":2,"type":"replan"}"#,
                "version 2 is not supported",
            ),
            (r#"{"version":"1","type":"replan"}"#, "not supported"),
            (r#"{"version":1}"#, "no `type`"),
            (r#"{"version":1,"type":7}"#, "no `type`"),
            (
                r#"{"version":1,"type":"delete_everything"}"#,
                "unknown message type",
            ),
            (
                r#"{"version":1,"type":"set_parameter","name":"x"}"#,
                "missing field `value`",
            ),
            (
                r#"{"version":1,"type":"set_parameter","name":"x","value":"big"}"#,
                "malformed",
            ),
            (
                r#"{"version":1,"type":"replan","path":"/etc/passwd"}"#,
                "unknown field `path`",
            ),
            (r#"{"version":1,"type":"seek","t":1e999}"#, ""),
        ];
        for (text, want) in cases {
            let e = ClientMessage::parse(text).expect_err(text).to_string();
            assert!(e.contains(want), "{text}: {e}");
        }
    }

    #[test]
    fn oversized_messages_are_refused_before_parsing() {
        let big = format!(
            r#"{{"version":1,"type":"save_parameter","name":"{}"}}"#,
            "x".repeat(MAX_CLIENT_MESSAGE)
        );
        let e = ClientMessage::parse(&big).unwrap_err();
        assert!(matches!(e, ProtocolError::TooLarge { .. }), "{e}");
        assert!(e.to_string().contains("exceeds the limit"), "{e}");
    }
}
