//! A console's side of the link: [`Remote`], a [`SessionView`] of a session on a server.
//!
//! The link runs on its own thread (a small tokio runtime): it says hello with the token,
//! hands what arrives to the console's thread, sends what the console asks, probes the round
//! trip every second, and, when the connection drops, says so and tries again (every 0.25 s
//! at first, then at most every 5 s), getting the whole state back on each attach. The
//! console's thread owns the mirror (board, chart history, log, parameters) and folds in what
//! arrived at each [`Remote::poll`], so drawing reads plain fields, as from a local session.

use std::collections::VecDeque;
use std::path::Path;
use std::sync::mpsc as std_mpsc;
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use tokio::sync::mpsc;
use tokio_tungstenite::tungstenite::protocol::WebSocketConfig;
use tvc_core::history::{History, HistoryConfig};
use tvc_core::review::Timeline;
use tvc_core::{Board, Chunked, Command, Params, Recall, SessionView};

use crate::protocol::{
    ClassRow, ClientMsg, Framing, MAX_SERVER_MESSAGE, PROTOCOL, Reply, Seat, ServerMsg, decode, encode,
};
use crate::tls::Address;

/// The state of the link, as a status bar says it.
#[derive(Debug, Clone, PartialEq)]
pub enum Link {
    /// Attached; the last round trip, when measured.
    Connected {
        /// Round trip, ms.
        rtt_ms: Option<f64>,
    },
    /// Lost; trying again.
    Disconnected {
        /// Why it was lost.
        reason: String,
    },
    /// The server refused this console (a wrong token, another protocol): no retry.
    Refused {
        /// The server's reason.
        reason: String,
    },
}

enum Incoming {
    /// A message and when it arrived (a reply's time is the link's, not the console's frame's).
    Msg(Box<ServerMsg>, Instant),
    Link(Link),
}

/// What a link has carried, for a benchmark or a status line.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinkStats {
    /// Frames received.
    pub frames: u64,
    /// Full-state resyncs received.
    pub resyncs: u64,
    /// Payload bytes received.
    pub bytes: u64,
}

#[derive(Default)]
struct Counters {
    frames: std::sync::atomic::AtomicU64,
    resyncs: std::sync::atomic::AtomicU64,
    bytes: std::sync::atomic::AtomicU64,
}

/// Longest a console waits for the first state, connecting.
pub const ATTACH_WITHIN: Duration = Duration::from_secs(5);

/// Log lines a remote console keeps.
pub const LOG_KEPT: usize = 20_000;

/// A session on a server, as a console draws it.
pub struct Remote {
    addr: String,
    seat: Seat,
    sessions: Vec<String>,
    selected: usize,
    /// The followed session as the server last sent it.
    mirror: Mirror,
    messages: VecDeque<String>,
    link: Link,
    /// The commands this console sent.
    sent: Sent,
    /// The link thread's ends.
    wire: Wire,
}

/// The followed session as the server last sent it: what a console draws. A resync starts it
/// over; frames add to it.
struct Mirror {
    board: Board,
    history: History,
    log: Chunked<(f64, String)>,
    /// The charts' marks, oldest first (the newest [`REMOTE_MARKS`]).
    marks: VecDeque<tvc_core::marks::Mark>,
    params: Params,
    /// The instructor's class view (empty for other seats).
    class: Vec<ClassRow>,
}

impl Mirror {
    fn new(board: Board, params: Params) -> Self {
        Self {
            board,
            history: remote_history(),
            log: Chunked::default(),
            marks: VecDeque::new(),
            params,
            class: Vec::new(),
        }
    }

    /// Forget the charts, the log and the marks: a resync sends them whole.
    fn restart(&mut self) {
        self.history = remote_history();
        self.log = Chunked::default();
        self.marks.clear();
    }

    fn add_marks(&mut self, marks: Vec<tvc_core::marks::Mark>) {
        self.marks.extend(marks);
        let over = self.marks.len().saturating_sub(REMOTE_MARKS);
        self.marks.drain(..over);
    }

    /// The chart rows, in time order (a row older than the newest kept is dropped).
    ///
    /// # Errors
    /// The frame's rows do not decode.
    fn add_rows(&mut self, rows: &crate::protocol::Rows) -> Result<(), String> {
        let rows = rows.rows().map_err(|e| e.to_string())?;
        let mut last = self.history.latest().map_or(f64::NEG_INFINITY, |r| r[0]);
        for r in rows {
            if r[0] >= last {
                last = r[0];
                self.history.push_row(r);
            }
        }
        Ok(())
    }

    fn add_log(&mut self, lines: Vec<(f64, String)>) {
        for l in lines {
            self.log.push(l);
        }
        while self.log.len() > LOG_KEPT {
            if self.log.drop_oldest_chunk() == 0 {
                break;
            }
        }
    }
}

/// The commands this console sent: numbered, kept for recall, timed to their replies.
#[derive(Default)]
struct Sent {
    /// The last command's number.
    seq: u32,
    /// Command lines sent, oldest first, for recall.
    lines: Recall,
    /// Commands sent and not yet answered: their number and when they went.
    pending: VecDeque<(u32, Instant)>,
    /// Each answered command's time from sending to its reply, s (the newest kept).
    reply_times: VecDeque<f64>,
    /// What the commands carried out changed, as their replies came, not yet taken.
    effects: VecDeque<tvc_core::Effect>,
}

impl Sent {
    /// Keep `line` for recall and give it the next number, timed from now.
    fn number(&mut self, line: &str) -> u32 {
        self.lines.keep(line);
        // Numbered from 1: 0 is the server's number for what answers no command.
        self.seq = self.seq.wrapping_add(1).max(1);
        if self.pending.len() == 1_000 {
            self.pending.pop_front();
        }
        self.pending.push_back((self.seq, Instant::now()));
        self.seq
    }

    /// Command `seq`'s reply arrived: time it, if it is one of ours still pending.
    fn answered(&mut self, seq: u32, arrived: Instant) {
        if let Some(i) = self.pending.iter().position(|(s, _)| *s == seq) {
            let (_, sent) = self.pending.remove(i).unwrap_or((seq, Instant::now()));
            if self.reply_times.len() == 100_000 {
                self.reply_times.pop_front();
            }
            self.reply_times.push_back(arrived.saturating_duration_since(sent).as_secs_f64());
        }
    }
}

/// The link thread's ends: what it brings in, where commands go out, what it counted, and
/// its handle, joined when the console lets go.
struct Wire {
    counters: std::sync::Arc<Counters>,
    incoming: std_mpsc::Receiver<Incoming>,
    out: mpsc::Sender<ClientMsg>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl std::fmt::Debug for Remote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Remote").field("addr", &self.addr).field("seat", &self.seat).field("link", &self.link).finish()
    }
}

/// The chart history a remote console keeps: rows come every 5 ms, so five minutes at that
/// resolution, then the same min/max levels as a local session's.
fn remote_history() -> History {
    History::new(&HistoryConfig { recent: 60_000, ..HistoryConfig::default() })
}

/// The chart marks a remote console keeps.
pub const REMOTE_MARKS: usize = 5000;

impl Remote {
    /// Attach to the server at `addr` (`host:port`) with `token`, and wait for the first
    /// state of the session this seat follows.
    ///
    /// # Errors
    /// The server cannot be reached, refused the token, or sent no state in time.
    pub fn connect(addr: &str, token: &str) -> Result<Self, String> {
        Self::connect_with(addr, token, &Options::default())
    }

    /// As [`Remote::connect`], with the messages framed as asked (JSON for a script's view)
    /// and, for a `wss://` address, the certificates to trust.
    ///
    /// # Errors
    /// As [`Remote::connect`], and a `--tls-ca` file that cannot be read.
    pub fn connect_with(addr: &str, token: &str, options: &Options) -> Result<Self, String> {
        let target = Address::parse(addr)?;
        let tls = match (target.tls, &options.tls_ca) {
            (true, ca) => Some(crate::tls::client_config(ca.as_deref())?),
            (false, Some(ca)) => {
                return Err(format!("--tls-ca {}: {addr} is not a TLS address (wss://HOST:PORT)", ca.display()));
            }
            (false, None) => None,
        };
        let dial = Dial { tls, server_name: if target.tls { Some(target.server_name()?) } else { None }, target };
        let framing = options.framing;
        let (to_ui, incoming) = std_mpsc::channel();
        let (out, from_ui) = mpsc::channel(64);
        let t = token.to_string();
        let counters = std::sync::Arc::new(Counters::default());
        let c = std::sync::Arc::clone(&counters);
        let thread = std::thread::Builder::new()
            .name("link".into())
            .spawn(move || link_thread(&dial, &t, framing, &to_ui, from_ui, &c))
            .map_err(|e| e.to_string())?;
        let deadline = Instant::now() + ATTACH_WITHIN;
        let mut welcome = None;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match incoming.recv_timeout(left) {
                Ok(Incoming::Msg(m, _)) => match *m {
                    ServerMsg::Welcome { seat, sessions, .. } => welcome = Some((seat, sessions)),
                    ServerMsg::Resync { params_toml, board, rows, log, marks, .. } => {
                        let Some((seat, sessions)) = welcome else {
                            return Err(format!("{addr}: state before welcome"));
                        };
                        let params = parse_params(addr, &params_toml)?;
                        let mut r = Self {
                            addr: addr.to_string(),
                            seat,
                            sessions,
                            selected: 0,
                            mirror: Mirror::new(*board.clone(), params),
                            messages: VecDeque::new(),
                            link: Link::Connected { rtt_ms: None },
                            sent: Sent::default(),
                            wire: Wire { counters, incoming, out, thread: Some(thread) },
                        };
                        r.apply(ServerMsg::Resync { session: 0, params_toml, board, rows, log, marks }, Instant::now());
                        return Ok(r);
                    }
                    ServerMsg::Closing { reason } => return Err(format!("{addr}: {reason}")),
                    _ => {}
                },
                Ok(Incoming::Link(Link::Refused { reason } | Link::Disconnected { reason })) => {
                    return Err(format!("{addr}: {reason}"));
                }
                Ok(Incoming::Link(_)) => {}
                Err(_) => return Err(format!("{addr}: no state from the server within {} s", ATTACH_WITHIN.as_secs())),
            }
        }
    }

    /// Fold in what arrived since the last call (a console calls it every frame).
    pub fn poll(&mut self) {
        while let Ok(i) = self.wire.incoming.try_recv() {
            match i {
                Incoming::Msg(m, at) => self.apply(*m, at),
                Incoming::Link(l) => {
                    if let Link::Disconnected { reason } | Link::Refused { reason } = &l {
                        self.say(format!("disconnected from {}: {reason}", self.addr));
                    }
                    self.link = l;
                }
            }
        }
    }

    fn apply(&mut self, m: ServerMsg, arrived: Instant) {
        match m {
            ServerMsg::Welcome { seat, sessions, .. } => {
                self.seat = seat;
                self.sessions = sessions;
                self.link = Link::Connected { rtt_ms: None };
                self.say(format!("connected to {} as {}", self.addr, seat.name()));
                // After a reconnect the server starts at the first session: follow ours again.
                if self.selected != 0 {
                    self.send(ClientMsg::Select { session: u32::try_from(self.selected).unwrap_or(0) });
                }
            }
            ServerMsg::Resync { session, params_toml, board, rows, log, marks } => {
                if usize::try_from(session).ok() != Some(self.selected) {
                    return;
                }
                match parse_params(&self.addr, &params_toml) {
                    Ok(p) => self.mirror.params = p,
                    Err(e) => self.say(e),
                }
                self.mirror.restart();
                self.take_board(*board);
                self.add_rows(&rows);
                self.mirror.add_log(log);
                self.mirror.add_marks(marks);
            }
            ServerMsg::Frame { session, live, rows, board, log, marks } => {
                if usize::try_from(session).ok() != Some(self.selected) {
                    return;
                }
                if let Some(b) = board {
                    self.take_board(*b);
                }
                live.apply(&mut self.mirror.board);
                self.add_rows(&rows);
                self.mirror.add_log(log);
                self.mirror.add_marks(marks);
            }
            ServerMsg::Reply { seq, reply } => {
                self.sent.answered(seq, arrived);
                let text = reply.text().to_string();
                let refused = matches!(reply, Reply::Refused { .. });
                if let Reply::Done { effect, .. } = reply {
                    self.sent.effects.push_back(effect);
                }
                self.say(if !refused || text.starts_with("refused") { text } else { format!("refused: {text}") });
            }
            ServerMsg::Class { rows } => self.mirror.class = rows,
            ServerMsg::Pong { .. } => {}
            ServerMsg::Closing { reason } => self.say(format!("the server closed the link: {reason}")),
        }
    }

    fn take_board(&mut self, b: Board) {
        if b.message.is_some() && b.message != self.mirror.board.message {
            if let Some(m) = &b.message {
                self.say(m.clone());
            }
        }
        self.mirror.board = b;
    }

    fn add_rows(&mut self, rows: &crate::protocol::Rows) {
        if let Err(e) = self.mirror.add_rows(rows) {
            self.say(format!("a malformed frame from the server, dropped: {e}"));
        }
    }

    fn say(&mut self, m: String) {
        if self.messages.len() == 50 {
            self.messages.pop_front();
        }
        self.messages.push_back(m);
    }

    fn send(&mut self, m: ClientMsg) {
        if self.wire.out.try_send(m).is_err() {
            self.say("not sent: the link is busy or down".into());
        }
    }

    /// What the commands this console sent changed, as their replies came (oldest first):
    /// a face follows a [`tvc_core::Effect::Jump`] as it follows a local one.
    pub fn take_effects(&mut self) -> Vec<tvc_core::Effect> {
        self.sent.effects.drain(..).collect()
    }

    /// Send a command to the session; the reply lands on the message line when it comes.
    pub fn execute(&mut self, c: &Command) {
        self.run_line(&c.to_string());
    }

    /// Send a command line as typed (kept for recall, as a local session keeps it). A line
    /// no command could be (past [`tvc_core::MAX_LINE`]) is refused here, as a local session
    /// refuses it, and never sent.
    pub fn run_line(&mut self, line: &str) {
        if line.chars().count() > tvc_core::MAX_LINE
            && let Err(e) = line.parse::<Command>()
        {
            self.say(format!("refused: {e}"));
            return;
        }
        let seq = self.sent.number(line);
        self.send(ClientMsg::Command { seq, line: line.to_string() });
    }

    /// The answered commands' times from sending to reply, s, oldest first; taken.
    pub fn take_reply_times(&mut self) -> Vec<f64> {
        self.sent.reply_times.drain(..).collect()
    }

    /// What the link has carried so far.
    #[must_use]
    pub fn stats(&self) -> LinkStats {
        use std::sync::atomic::Ordering::Relaxed;
        LinkStats {
            frames: self.wire.counters.frames.load(Relaxed),
            resyncs: self.wire.counters.resyncs.load(Relaxed),
            bytes: self.wire.counters.bytes.load(Relaxed),
        }
    }

    /// Follow another session (instructor, observer).
    pub fn select(&mut self, session: usize) {
        if session < self.sessions.len() {
            self.selected = session;
            self.send(ClientMsg::Select { session: u32::try_from(session).unwrap_or(0) });
        } else {
            self.say(format!("no session {session}: there are {}", self.sessions.len()));
        }
    }

    /// Follow the next (+1) or previous (−1) session on the server, round the list.
    pub fn follow_next(&mut self, step: i32) {
        let n = self.sessions.len();
        if n < 2 {
            self.say("this link follows one session".into());
            return;
        }
        let i = (self.selected as i64 + i64::from(step)).rem_euclid(n as i64) as usize;
        self.select(i);
    }

    /// The instructor takes control of the followed session if the trainee has it, else
    /// gives it back; another seat is told it is the instructor's.
    pub fn toggle_control(&mut self) {
        if self.seat == Seat::Instructor {
            let taken = self.mirror.board.control.as_deref() == Some("instructor");
            self.control(!taken);
        } else {
            self.say("only the instructor takes and gives back control".into());
        }
    }

    /// The instructor takes control of the followed session, or gives it back.
    pub fn control(&mut self, take: bool) {
        self.send(if take { ClientMsg::TakeControl } else { ClientMsg::ReleaseControl });
    }

    /// Put a message on this console's message line.
    pub fn tell(&mut self, m: impl Into<String>) {
        self.say(m.into());
    }

    /// Command lines sent, oldest first.
    #[must_use]
    pub fn line_history(&self) -> &VecDeque<String> {
        self.sent.lines.lines()
    }

    /// The messages, newest last.
    #[must_use]
    pub fn messages(&self) -> &VecDeque<String> {
        &self.messages
    }

    /// Simulated time of the followed session, as last sent.
    #[must_use]
    pub fn board_time(&self) -> f64 {
        self.mirror.board.time
    }

    /// The followed session's lag behind the server's wall clock, s.
    #[must_use]
    pub fn board_lag(&self) -> f64 {
        self.mirror.board.lag_ms * 1e-3
    }

    /// The seat the token gave.
    #[must_use]
    pub fn seat(&self) -> Seat {
        self.seat
    }

    /// The server's address.
    #[must_use]
    pub fn addr(&self) -> &str {
        &self.addr
    }

    /// The sessions on the server (a trainee's: their own).
    #[must_use]
    pub fn sessions(&self) -> &[String] {
        &self.sessions
    }

    /// The session followed.
    #[must_use]
    pub fn selected(&self) -> usize {
        self.selected
    }

    /// The instructor's class view (empty for other seats).
    #[must_use]
    pub fn class(&self) -> &[ClassRow] {
        &self.mirror.class
    }

    /// The link's state.
    #[must_use]
    pub fn link(&self) -> &Link {
        &self.link
    }

    /// The status bar's words for the link: where, and the round trip or the trouble.
    #[must_use]
    pub fn link_line(&self) -> String {
        match &self.link {
            Link::Connected { rtt_ms: Some(ms) } => format!("{} {} · {ms:.1} ms", self.seat.name(), self.addr),
            Link::Connected { rtt_ms: None } => format!("{} {}", self.seat.name(), self.addr),
            Link::Disconnected { .. } => format!("DISCONNECTED from {}, retrying", self.addr),
            Link::Refused { reason } => format!("REFUSED by {}: {reason}", self.addr),
        }
    }
}

impl SessionView for Remote {
    fn board(&self) -> Board {
        let mut b = self.mirror.board.clone();
        b.message = self.messages.back().cloned();
        b
    }

    fn history(&self) -> &History {
        &self.mirror.history
    }

    fn event_log(&self) -> &Chunked<(f64, String)> {
        &self.mirror.log
    }

    fn params(&self) -> &Params {
        &self.mirror.params
    }

    fn timeline(&self) -> Option<&Timeline> {
        None
    }

    fn marks_between(&self, t0: f64, t1: f64) -> Vec<tvc_core::marks::Mark> {
        // Kept oldest first: the window's start is a binary search.
        let first = self.mirror.marks.partition_point(|m| m.t < t0);
        self.mirror.marks.range(first..).take_while(|m| m.t <= t1).cloned().collect()
    }
}

impl Drop for Remote {
    fn drop(&mut self) {
        // Closing the channel ends the link thread.
        let (dead, _) = mpsc::channel(1);
        drop(std::mem::replace(&mut self.wire.out, dead));
        if let Some(t) = self.wire.thread.take() {
            let _ = t.join();
        }
    }
}

fn parse_params(addr: &str, text: &str) -> Result<Params, String> {
    Params::from_toml_str(Path::new(&format!("{addr} (parameters)")), text).map_err(|e| e.to_string())
}

enum End {
    Lost(String),
    Refused(String),
    Quit,
}

/// How a console attaches, beyond the address and the token.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// How the messages are framed (binary postcard unless asked for JSON).
    pub framing: Framing,
    /// The certificates a `wss://` link trusts (PEM); the system's roots without it.
    pub tls_ca: Option<std::path::PathBuf>,
}

/// Where the link thread connects, and how.
struct Dial {
    target: Address,
    tls: Option<std::sync::Arc<tokio_rustls::rustls::ClientConfig>>,
    server_name: Option<tokio_rustls::rustls::pki_types::ServerName<'static>>,
}

fn link_thread(
    dial: &Dial,
    token: &str,
    framing: Framing,
    to_ui: &std_mpsc::Sender<Incoming>,
    mut from_ui: mpsc::Receiver<ClientMsg>,
    counters: &Counters,
) {
    let Ok(rt) = tokio::runtime::Builder::new_current_thread().enable_all().build() else {
        let _ = to_ui.send(Incoming::Link(Link::Refused { reason: "no async runtime".into() }));
        return;
    };
    rt.block_on(async {
        let mut backoff = Duration::from_millis(250);
        loop {
            match attach(dial, token, framing, to_ui, &mut from_ui, counters).await {
                End::Quit => return,
                End::Refused(reason) => {
                    let _ = to_ui.send(Incoming::Link(Link::Refused { reason }));
                    return;
                }
                End::Lost(reason) => {
                    if to_ui.send(Incoming::Link(Link::Disconnected { reason })).is_err() {
                        return;
                    }
                    // Wait, but leave at once when the console goes.
                    tokio::select! {
                        () = tokio::time::sleep(backoff) => {}
                        m = from_ui.recv() => if m.is_none() { return },
                    }
                    backoff = (backoff * 2).min(Duration::from_secs(5));
                }
            }
        }
    });
}

async fn attach(
    dial: &Dial,
    token: &str,
    framing: Framing,
    to_ui: &std_mpsc::Sender<Incoming>,
    from_ui: &mut mpsc::Receiver<ClientMsg>,
    counters: &Counters,
) -> End {
    let addr = dial.target.authority.as_str();
    let within = Duration::from_secs(3);
    let tcp = match tokio::time::timeout(within, tokio::net::TcpStream::connect(addr)).await {
        Ok(Ok(t)) => t,
        Ok(Err(e)) => return End::Lost(e.to_string()),
        Err(_) => return End::Lost("no answer within 3 s".into()),
    };
    let _ = tcp.set_nodelay(true);
    match (&dial.tls, &dial.server_name) {
        (Some(config), Some(name)) => {
            let connector = tokio_rustls::TlsConnector::from(std::sync::Arc::clone(config));
            match tokio::time::timeout(within, connector.connect(name.clone(), tcp)).await {
                Ok(Ok(tls)) => talk(tls, &format!("wss://{addr}/"), token, framing, to_ui, from_ui, counters).await,
                // A certificate the console does not trust will not become trusted by
                // retrying: say so and stop.
                Ok(Err(e)) if e.get_ref().is_some_and(|inner| inner.is::<tokio_rustls::rustls::Error>()) => {
                    End::Refused(format!(
                        "TLS: the server's certificate is not trusted here ({e}); name it, or the CA that \
                         signed it, with --tls-ca"
                    ))
                }
                Ok(Err(e)) => End::Lost(format!("TLS: {e}")),
                Err(_) => End::Lost("no TLS handshake within 3 s".into()),
            }
        }
        _ => talk(tcp, &format!("ws://{addr}/"), token, framing, to_ui, from_ui, counters).await,
    }
}

/// The WebSocket over an open stream: the hello, then messages both ways until one side goes.
async fn talk<S>(
    stream: S,
    url: &str,
    token: &str,
    framing: Framing,
    to_ui: &std_mpsc::Sender<Incoming>,
    from_ui: &mut mpsc::Receiver<ClientMsg>,
    counters: &Counters,
) -> End
where
    S: tokio::io::AsyncRead + tokio::io::AsyncWrite + Unpin,
{
    let config =
        WebSocketConfig::default().max_message_size(Some(MAX_SERVER_MESSAGE)).max_frame_size(Some(MAX_SERVER_MESSAGE));
    let ws = match tokio_tungstenite::client_async_with_config(url, stream, Some(config)).await {
        Ok((ws, _)) => ws,
        Err(e) => return End::Lost(e.to_string()),
    };
    let (mut sink, mut stream) = ws.split();
    let Ok(hello) = encode(&ClientMsg::Hello { protocol: PROTOCOL, token: token.to_string() }, framing) else {
        return End::Refused("the hello does not encode".into());
    };
    if let Err(e) = sink.send(hello).await {
        return End::Lost(e.to_string());
    }
    let start = Instant::now();
    let mut welcomed = false;
    let mut ping = tokio::time::interval(Duration::from_secs(1));
    loop {
        tokio::select! {
            m = stream.next() => {
                let Some(Ok(m)) = m else {
                    return End::Lost(if welcomed { "the server went away".into() } else { "closed before welcome".into() });
                };
                use std::sync::atomic::Ordering::Relaxed;
                counters.bytes.fetch_add(m.len() as u64, Relaxed);
                let Some(decoded) = decode::<ServerMsg>(&m) else { continue };
                let msg = match decoded {
                    Ok((msg, _)) => msg,
                    Err(e) => return End::Lost(format!("a malformed message from the server: {e}")),
                };
                match msg {
                    ServerMsg::Closing { reason } if !welcomed => return End::Refused(reason),
                    // Another console took this seat: attaching again would take it back, and
                    // the two would take it from each other for ever.
                    ServerMsg::Closing { reason } if reason.starts_with(crate::protocol::TAKEN_OVER) => {
                        return End::Refused(reason);
                    }
                    ServerMsg::Closing { reason } => return End::Lost(reason),
                    ServerMsg::Pong { nonce } => {
                        let sent = Duration::from_micros(nonce);
                        let rtt = start.elapsed().saturating_sub(sent);
                        let _ = to_ui.send(Incoming::Link(Link::Connected { rtt_ms: Some(rtt.as_secs_f64() * 1e3) }));
                    }
                    msg => {
                        welcomed |= matches!(msg, ServerMsg::Welcome { .. });
                        match msg {
                            ServerMsg::Frame { .. } => counters.frames.fetch_add(1, Relaxed),
                            ServerMsg::Resync { .. } => counters.resyncs.fetch_add(1, Relaxed),
                            _ => 0,
                        };
                        if to_ui.send(Incoming::Msg(Box::new(msg), Instant::now())).is_err() {
                            return End::Quit;
                        }
                    }
                }
            }
            out = from_ui.recv() => {
                let Some(out) = out else {
                    let _ = sink.close().await;
                    return End::Quit;
                };
                let Ok(m) = encode(&out, framing) else { continue };
                if let Err(e) = sink.send(m).await {
                    return End::Lost(e.to_string());
                }
            }
            _ = ping.tick() => {
                let nonce = u64::try_from(start.elapsed().as_micros()).unwrap_or(u64::MAX);
                let Ok(m) = encode(&ClientMsg::Ping { nonce }, framing) else { continue };
                if let Err(e) = sink.send(m).await {
                    return End::Lost(e.to_string());
                }
            }
        }
    }
}
