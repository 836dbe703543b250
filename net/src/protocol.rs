//! The messages between a server and its consoles, and how they are framed.
//!
//! Every message is a WebSocket message: binary ones carry postcard (compact: a telemetry
//! frame of seven rows is about a kilobyte), text ones carry the same messages as JSON, for
//! scripts. The mode is the client's: the server answers in the framing of the client's
//! `Hello`. Commands travel as the command language's text (`step pitch 1`), the same line a
//! console's command line takes, parsed on the server by the same parser; nothing the client
//! says about who it is counts, only its token.

use serde::{Deserialize, Serialize};
use tvc_core::Board;
use tvc_core::history::{Row, WIDTH};

/// The protocol's version: a client speaking another is refused with both numbers.
pub const PROTOCOL: u32 = 3;

/// Longest message a client may send, bytes: a command line is at most a few hundred.
pub const MAX_CLIENT_MESSAGE: usize = 8 * 1024;

/// Longest message a server sends, bytes: a full-state resync of a long session.
pub const MAX_SERVER_MESSAGE: usize = 32 * 1024 * 1024;

/// Longest command line a client may send, characters.
pub const MAX_LINE: usize = tvc_core::MAX_LINE;

/// The reason a console is closed with when another attached with its seat's token (it does
/// not attach again: the two would take the seat from each other for ever).
pub const TAKEN_OVER: &str = "taken over: another console attached with this seat's token";

/// Longest token, characters.
pub const MAX_TOKEN: usize = 200;

/// Rows sent live are at most this far apart in simulated time, s (200 a second: the charts
/// draw at most a few hundred points a trace, and a frame stays near a kilobyte).
pub const ROW_INTERVAL: f64 = 0.005;

/// What a token entitles its holder to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Seat {
    /// The instructor: every session, every command, authority to take control.
    Instructor,
    /// A trainee: their own session, with the trainee's authority.
    Trainee,
    /// Watches, commands nothing.
    Observer,
}

impl Seat {
    /// Its name in messages.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Seat::Instructor => "instructor",
            Seat::Trainee => "trainee",
            Seat::Observer => "observer",
        }
    }
}

/// What a console sends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ClientMsg {
    /// The first message, and only the first: the protocol spoken and the token.
    Hello {
        /// [`PROTOCOL`].
        protocol: u32,
        /// The token the server printed for this seat.
        token: String,
    },
    /// A command line, numbered by the client for its reply.
    Command {
        /// The client's number for it.
        seq: u32,
        /// The command language's text.
        line: String,
    },
    /// Follow another session (instructor and observer).
    Select {
        /// Its index in the welcome's list.
        session: u32,
    },
    /// The instructor takes command of the selected session from its trainee.
    TakeControl,
    /// The instructor gives it back.
    ReleaseControl,
    /// A round-trip probe; the server answers with the same nonce.
    Ping {
        /// Anything; echoed.
        nonce: u64,
    },
}

/// One trainee's line in the instructor's class view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassRow {
    /// The trainee's name.
    pub trainee: String,
    /// The lesson or scenario's name.
    pub lesson: String,
    /// Simulated time, s.
    pub time: f64,
    /// Running, frozen, briefing, halted.
    pub state: String,
    /// The grade so far (`2/3 passed`, or the outcome once over).
    pub grade: String,
    /// Alarms standing (active or not acknowledged).
    pub alarms: usize,
    /// Who commands it.
    pub control: String,
    /// Consoles attached to it.
    pub clients: usize,
    /// The trainee's standing in the curriculum (`3 of 7 passed · qualified: supply
    /// failures`), when the station keeps one; empty otherwise.
    pub progress: String,
}

/// What changes on a board at every step, sent in every frame: the rest of the board only
/// when it changed, so a running session's frames stay small.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Live {
    /// Simulated time, s.
    pub time: f64,
    /// The last tick's lag, ms.
    pub lag_ms: f64,
    /// Motor time, s.
    pub motor_time: f64,
    /// Supply pressure per actuator, psi.
    pub supply_psi: [f64; 2],
    /// Supply flow per actuator, cis.
    pub supply_cis: [f64; 2],
    /// The last votes' mid values (per axis: position, pressure).
    pub voted: [[f64; 2]; 2],
    /// Rows recorded so far.
    pub recorded_rows: u64,
}

impl Live {
    /// A board's live part.
    #[must_use]
    pub fn of(b: &Board) -> Self {
        Self {
            time: b.time,
            lag_ms: b.lag_ms,
            motor_time: b.motor_time,
            supply_psi: b.supply.psi,
            supply_cis: b.supply.cis,
            voted: b.sensing.voted,
            recorded_rows: b.recorded_rows,
        }
    }

    /// Put it on a board.
    pub fn apply(&self, b: &mut Board) {
        (b.time, b.lag_ms, b.motor_time) = (self.time, self.lag_ms, self.motor_time);
        (b.supply.psi, b.supply.cis, b.sensing.voted, b.recorded_rows) =
            (self.supply_psi, self.supply_cis, self.voted, self.recorded_rows);
    }
}

/// Telemetry rows, column-major free: `values` holds each row's columns after the time, as
/// `f32` (a chart's resolution), `times` the rows' times in full.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Rows {
    /// Each row's time, s.
    pub times: Vec<f64>,
    /// `(WIDTH − 1)` values a row, in the telemetry's column order after `t_s`.
    pub values: Vec<f32>,
}

impl Rows {
    /// Add a row.
    pub fn push(&mut self, r: &Row) {
        self.times.push(r[0]);
        #[allow(clippy::cast_possible_truncation)]
        self.values.extend(r[1..].iter().map(|v| *v as f32));
    }

    /// How many rows.
    #[must_use]
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// No rows.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The rows back as telemetry rows, or why they are malformed.
    ///
    /// # Errors
    /// The value count is not the row count times the columns, or the times go backwards
    /// or are not finite.
    pub fn rows(&self) -> Result<Vec<Row>, String> {
        let per = WIDTH - 1;
        if self.values.len() != self.times.len() * per {
            return Err(format!("{} values for {} rows of {per}", self.values.len(), self.times.len()));
        }
        let mut out = Vec::with_capacity(self.times.len());
        let mut last = f64::NEG_INFINITY;
        for (i, t) in self.times.iter().enumerate() {
            if !t.is_finite() || *t < last {
                return Err(format!("row {i}: time {t} after {last}"));
            }
            last = *t;
            let mut r = [0.0; WIDTH];
            r[0] = *t;
            for (dst, src) in r[1..].iter_mut().zip(&self.values[i * per..(i + 1) * per]) {
                *dst = f64::from(*src);
            }
            out.push(r);
        }
        Ok(out)
    }
}

/// What a server sends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ServerMsg {
    /// The answer to a good `Hello`.
    Welcome {
        /// [`PROTOCOL`].
        protocol: u32,
        /// The seat the token gives.
        seat: Seat,
        /// The sessions on this server, by trainee (a trainee's list is their own).
        sessions: Vec<String>,
    },
    /// The whole state of the followed session: on attach, on a change of session, after
    /// falling behind, after time went back (a rewind, a reset).
    Resync {
        /// Which session, in the welcome's list.
        session: u32,
        /// Its parameter set, as a parameter file's text.
        params_toml: String,
        /// Its board.
        board: Box<Board>,
        /// Its chart history so far (coarse long ago, every [`ROW_INTERVAL`] recently).
        rows: Rows,
        /// Its event log as this seat may see it.
        log: Vec<(f64, String)>,
        /// The charts' marks so far (the newest [`crate::server::RESYNC_MARKS`]).
        marks: Vec<tvc_core::marks::Mark>,
    },
    /// What changed since the last frame: about 30 a second.
    Frame {
        /// Which session.
        session: u32,
        /// The board's live part, in every frame.
        live: Live,
        /// New rows.
        rows: Rows,
        /// The board, when more than its live part changed.
        board: Option<Box<Board>>,
        /// New log lines.
        log: Vec<(f64, String)>,
        /// New marks for the charts (faults, actions, alarm risings).
        marks: Vec<tvc_core::marks::Mark>,
    },
    /// The answer to a command (or to a selection or a control request: number 0).
    Reply {
        /// The command's number.
        seq: u32,
        /// What it did, or why not.
        reply: Reply,
    },
    /// The instructor's class: every session in a line (twice a second).
    Class {
        /// A row per session, in the welcome's order.
        rows: Vec<ClassRow>,
    },
    /// The answer to a ping.
    Pong {
        /// The ping's nonce.
        nonce: u64,
    },
    /// The server closes this connection, and why (a refusal, a malformed message).
    Closing {
        /// Why.
        reason: String,
    },
}

/// How a connection frames its messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Framing {
    /// postcard in binary messages.
    #[default]
    Binary,
    /// JSON in text messages.
    Json,
}

/// A message as the WebSocket message it travels in.
///
/// # Errors
/// Serialization failed (it does not for these types; the error is passed on, not hidden).
pub fn encode<T: Serialize>(m: &T, framing: Framing) -> Result<tokio_tungstenite::tungstenite::Message, String> {
    use tokio_tungstenite::tungstenite::Message;
    match framing {
        Framing::Binary => postcard::to_stdvec(m).map(|b| Message::Binary(b.into())).map_err(|e| e.to_string()),
        Framing::Json => serde_json::to_string(m).map(|s| Message::Text(s.into())).map_err(|e| e.to_string()),
    }
}

/// A WebSocket message's payload decoded, with its framing; `None` for control messages.
///
/// # Errors
/// The payload is not a message of this type (the reason names what is wrong).
pub fn decode<T: for<'de> Deserialize<'de>>(
    m: &tokio_tungstenite::tungstenite::Message,
) -> Option<Result<(T, Framing), String>> {
    use tokio_tungstenite::tungstenite::Message;
    match m {
        // Strict as JSON is: a message is the whole frame, with nothing after it.
        Message::Binary(b) => Some(match postcard::take_from_bytes(b) {
            Ok((v, [])) => Ok((v, Framing::Binary)),
            Ok((_, rest)) => Err(format!("binary message: {} bytes after the message", rest.len())),
            Err(e) => Err(format!("binary message: {e}")),
        }),
        Message::Text(t) => {
            Some(serde_json::from_str(t.as_str()).map(|v| (v, Framing::Json)).map_err(|e| format!("text message: {e}")))
        }
        _ => None,
    }
}

/// A command's answer as the core gave it: its effect (a jump in time takes a remote
/// console's paused charts back to live, as a local one's), or who refused it and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Reply {
    /// Carried out.
    Done {
        /// What it changed.
        effect: tvc_core::Effect,
        /// The confirmation.
        text: String,
    },
    /// Refused.
    Refused {
        /// By whom.
        why: Why,
        /// The reason, as the console shows it.
        text: String,
    },
}

impl Reply {
    /// Its text, as the message line shows it.
    #[must_use]
    pub fn text(&self) -> &str {
        match self {
            Reply::Done { text, .. } | Reply::Refused { text, .. } => text,
        }
    }
}

/// Who refused a command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Why {
    /// The session: the language, a rule of the configuration, the lesson's authority.
    Command,
    /// The station's rules for remote consoles ([`tvc_core::remote_rule`]).
    Station(tvc_core::Refusal),
    /// The link: too many requests a second, a selection the seat may not make.
    Link,
}

impl ClientMsg {
    /// Check what a type cannot: lengths and characters.
    ///
    /// # Errors
    /// What is wrong, naming the field.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            ClientMsg::Hello { token, .. } if token.len() > MAX_TOKEN => {
                Err(format!("hello.token: longer than {MAX_TOKEN} characters"))
            }
            ClientMsg::Command { line, .. } if line.chars().count() > MAX_LINE => {
                Err(format!("command.line: longer than {MAX_LINE} characters"))
            }
            ClientMsg::Command { line, .. } if line.chars().any(|c| c.is_control() && c != '\t') => {
                Err("command.line: control characters".into())
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_framings_carry_the_same_message() {
        let m = ClientMsg::Command { seq: 7, line: "step pitch 1".into() };
        for f in [Framing::Binary, Framing::Json] {
            let wire = encode(&m, f).expect("encodes");
            let (back, framing) = decode::<ClientMsg>(&wire).expect("a data message").expect("decodes");
            assert_eq!((back, framing), (m.clone(), f));
        }
    }

    #[test]
    fn json_refuses_unknown_fields_and_variants() {
        use tokio_tungstenite::tungstenite::Message;
        for text in [
            r#"{"hello":{"protocol":1,"token":"x","role":"instructor"}}"#,
            r#"{"become_instructor":null}"#,
            r#"{"command":{"seq":1}}"#,
        ] {
            let r = decode::<ClientMsg>(&Message::Text(text.into())).expect("data");
            assert!(r.is_err(), "{text} accepted");
        }
    }

    #[test]
    fn rows_round_trip_and_refuse_a_ragged_payload() {
        let mut r = [0.5; WIDTH];
        r[0] = 1.25;
        let mut rows = Rows::default();
        rows.push(&r);
        rows.push(&[2.0; WIDTH]);
        let back = rows.rows().expect("well formed");
        assert_eq!(back[0], r);
        rows.values.pop();
        assert!(rows.rows().is_err());
        let backwards = Rows { times: vec![2.0, 1.0], values: vec![0.0; 2 * (WIDTH - 1)] };
        assert!(backwards.rows().is_err());
    }
}
