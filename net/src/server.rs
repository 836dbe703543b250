//! The server: live sessions paced at real time, one per trainee, and the consoles attached.
//!
//! Each session steps on its own thread (its pacer against the wall clock, as a console's
//! does) behind a mutex held only for a tick or to read a frame. Each client has a task on
//! one tokio runtime that reads its messages and, 30 times a second, reads what changed in
//! the session it follows into a frame. What goes out waits in a short per-client queue; a
//! client that falls behind loses frames (never the session's time) and is sent the whole
//! state once it reads again. Nothing a client sends can reach further than its token's
//! seat: a malformed, oversized or out-of-order message closes that client, with the reason.

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use tokio::sync::mpsc;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::protocol::WebSocketConfig;
use tvc_core::{Board, Command, Role, Session, SessionView};

use crate::protocol::{
    ClassRow, ClientMsg, Framing, Live, MAX_CLIENT_MESSAGE, PROTOCOL, ROW_INTERVAL, Reply, Rows, Seat, ServerMsg, Why,
    decode, encode,
};
use crate::tokens::{Grant, Tokens};

/// How a server runs.
#[derive(Debug, Clone)]
pub struct ServeConfig {
    /// Where it listens (loopback unless told otherwise).
    pub listen: SocketAddr,
    /// Who may attach.
    pub tokens: Tokens,
    /// Between two frames to a client.
    pub frame_interval: Duration,
    /// Between two class views to the instructor.
    pub class_interval: Duration,
    /// Commands a client may send a second, sustained.
    pub commands_per_second: f64,
    /// Commands it may send at once.
    pub command_burst: f64,
    /// Messages of any kind a second beyond which a client is closed as a flood.
    pub messages_per_second: f64,
    /// Selections of the session followed a client may make a second (each costs a whole
    /// resync), sustained; twice this at once.
    pub selects_per_second: f64,
    /// The fastest rate a remote console may set (a session at `max` would take the core
    /// the other sessions step on).
    pub max_rate: f64,
    /// TLS, for a station used beyond one machine ([`crate::tls::server_config`]).
    pub tls: Option<Arc<tokio_rustls::rustls::ServerConfig>>,
    /// Browser origins allowed to attach (`--allow-origin`): a WebSocket upgrade that
    /// carries any other `Origin` is refused (a console sends none).
    pub allowed_origins: Vec<String>,
    /// Connections held at most (lowered to what the process's file limit leaves room for).
    pub max_connections: usize,
    /// Connections that have not yet said a valid hello, at most; past it the oldest is let
    /// go, so a console with a valid token always gets in.
    pub max_unauthenticated: usize,
    /// The same, from one address (a class behind NAT shares one).
    pub max_unauthenticated_per_address: usize,
}

/// The port `tvc serve` listens on unless told.
pub const DEFAULT_PORT: u16 = 7878;

/// Messages waiting for one client; frames only go in while more than [`FRAME_ROOM`] are free.
pub const QUEUE: usize = 32;

/// Slots a frame leaves free for replies.
pub const FRAME_ROOM: usize = 8;

/// A client must say hello within this.
pub const HELLO_WITHIN: Duration = Duration::from_secs(5);

impl ServeConfig {
    /// Loopback on the default port, these tokens, 30 frames a second.
    #[must_use]
    pub fn new(tokens: Tokens) -> Self {
        Self {
            listen: SocketAddr::from(([127, 0, 0, 1], DEFAULT_PORT)),
            tokens,
            // 33 a second: at least 30 whatever the scheduling jitter.
            frame_interval: Duration::from_millis(30),
            class_interval: Duration::from_millis(500),
            commands_per_second: 20.0,
            command_burst: 40.0,
            messages_per_second: 200.0,
            selects_per_second: 2.0,
            max_rate: 10.0,
            tls: None,
            allowed_origins: Vec::new(),
            max_connections: 1024,
            max_unauthenticated: 64,
            max_unauthenticated_per_address: 32,
        }
    }
}

/// Files a server leaves for everything but its connections (sessions' recordings and
/// logs, the runtime's own).
const FILES_KEPT: usize = 64;

/// The process's limit on open files (`RLIMIT_NOFILE`'s soft value), as Linux reports it.
fn open_file_limit() -> Option<usize> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits.lines().find(|l| l.starts_with("Max open files"))?;
    line.split_whitespace().nth(3)?.parse().ok()
}

/// The connections' slots: the unauthenticated ones oldest first, each with the switch that
/// lets it go.
#[derive(Default)]
struct Slots {
    next_id: u64,
    open: usize,
    /// Each unheard connection: its number, address, when it came and the switch that
    /// lets it go.
    unauthenticated: std::collections::VecDeque<Unheard>,
}

type Unheard = (u64, std::net::IpAddr, std::time::Instant, tokio::sync::oneshot::Sender<()>);

/// An unheard connection younger than this is never let go for a newer one: a console on
/// its handshake says its hello within milliseconds, so a class starting at once from one
/// address (a lab behind NAT) is never cut; a crowd that stays silent longer is.
pub const HANDSHAKE_GRACE: Duration = Duration::from_millis(250);

impl Slots {
    /// Let the oldest unheard connection go (of `from`, if given) if it is older than
    /// [`HANDSHAKE_GRACE`]; whether one was.
    fn evict_oldest(&mut self, from: Option<std::net::IpAddr>) -> bool {
        let i = self.unauthenticated.iter().position(|(_, ip, _, _)| from.is_none_or(|f| *ip == f));
        match i {
            Some(i) if self.unauthenticated[i].2.elapsed() >= HANDSHAKE_GRACE => {
                if let Some((_, _, _, kill)) = self.unauthenticated.remove(i) {
                    let _ = kill.send(());
                }
                true
            }
            _ => false,
        }
    }

    fn from(&self, ip: std::net::IpAddr) -> usize {
        self.unauthenticated.iter().filter(|(_, a, _, _)| *a == ip).count()
    }
}

/// A seat that takes one console at a time: the trainee's of a session, the instructor's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
struct SeatKey(Seat, Option<usize>);

/// One session the server hosts, with who commands it.
pub struct Host {
    /// The trainee's name.
    pub trainee: String,
    state: Mutex<Hosted>,
    clients: AtomicUsize,
    /// The trainee's standing in the curriculum, for the class view (the station's to set).
    progress: Mutex<String>,
}

/// A hosted session and its command authority.
pub struct Hosted {
    /// The session.
    pub session: Session,
    /// The instructor has taken control from the trainee.
    pub instructor_has_control: bool,
}

impl Host {
    /// Set the trainee's standing in the curriculum, shown in the instructor's class view.
    pub fn set_progress(&self, progress: String) {
        *self.progress.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = progress;
    }

    /// The trainee's standing in the curriculum, as last set.
    #[must_use]
    pub fn progress(&self) -> String {
        self.progress.lock().unwrap_or_else(std::sync::PoisonError::into_inner).clone()
    }

    fn lock(&self) -> MutexGuard<'_, Hosted> {
        // A poisoned lock means a tick panicked; the session's state is still whole (a
        // tick changes it through the engine only), so go on serving it.
        self.state.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The session now if nothing holds it (the network thread never waits on a tick, a
    /// debrief being written or another client's command).
    fn try_lock(&self) -> Option<MutexGuard<'_, Hosted>> {
        match self.state.try_lock() {
            Ok(g) => Some(g),
            Err(std::sync::TryLockError::Poisoned(p)) => Some(p.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) => None,
        }
    }

    /// Run `f` on the hosted session (what a test or the serve command reads).
    pub fn with<R>(&self, f: impl FnOnce(&mut Hosted) -> R) -> R {
        f(&mut self.lock())
    }

    /// Consoles attached to it now.
    #[must_use]
    pub fn clients(&self) -> usize {
        self.clients.load(Ordering::Relaxed)
    }
}

/// A running server.
pub struct Running {
    /// The address it listens on (the port chosen when 0 was asked).
    pub addr: SocketAddr,
    hosts: Vec<Arc<Host>>,
    stop: Arc<AtomicBool>,
    shutdown: Option<tokio::sync::oneshot::Sender<()>>,
    threads: Vec<std::thread::JoinHandle<()>>,
}

impl Running {
    /// The sessions, in the welcome's order.
    #[must_use]
    pub fn hosts(&self) -> &[Arc<Host>] {
        &self.hosts
    }

    /// Stop accepting, close every client, stop pacing; the sessions are left as they are
    /// for the caller to save and close.
    pub fn shutdown(mut self) -> Vec<Arc<Host>> {
        self.stop_all();
        std::mem::take(&mut self.hosts)
    }

    fn stop_all(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(s) = self.shutdown.take() {
            let _ = s.send(());
        }
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        self.stop_all();
    }
}

/// Serve `sessions` (trainee name, session): bind, start pacing each, accept consoles.
///
/// # Errors
/// The address cannot be bound, or the runtime cannot start.
pub fn serve(
    sessions: Vec<(String, Session)>,
    clock: tvc_core::pacing::SharedClock,
    config: ServeConfig,
) -> Result<Running, String> {
    let listener = std::net::TcpListener::bind(config.listen).map_err(|e| format!("{}: {e}", config.listen))?;
    listener.set_nonblocking(true).map_err(|e| e.to_string())?;
    let addr = listener.local_addr().map_err(|e| e.to_string())?;
    let hosts: Vec<Arc<Host>> = sessions
        .into_iter()
        .map(|(trainee, mut session)| {
            session.set_authority_everywhere(true);
            session.set_defer_debrief(true);
            session.set_role(Role::Trainee);
            session.set_trainee(&trainee);
            Arc::new(Host {
                trainee,
                state: Mutex::new(Hosted { session, instructor_has_control: false }),
                clients: AtomicUsize::new(0),
                progress: Mutex::new(String::new()),
            })
        })
        .collect();
    let stop = Arc::new(AtomicBool::new(false));
    let mut threads = Vec::new();
    for host in &hosts {
        let (host, stop, clock) = (Arc::clone(host), Arc::clone(&stop), Arc::clone(&clock));
        threads.push(
            std::thread::Builder::new()
                .name(format!("session {}", host.trainee))
                .spawn(move || pace(&host, &stop, &*clock))
                .map_err(|e| e.to_string())?,
        );
    }
    let (tx, rx) = tokio::sync::oneshot::channel();
    let mut config = config;
    if let Some(limit) = open_file_limit() {
        config.max_connections = config.max_connections.min(limit.saturating_sub(FILES_KEPT).max(8));
    }
    config.max_unauthenticated = config.max_unauthenticated.min(config.max_connections / 2).max(1);
    let shared = Arc::new(Shared {
        hosts: hosts.clone(),
        config,
        slots: Mutex::new(Slots::default()),
        seated: Mutex::new(std::collections::HashMap::new()),
    });
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().map_err(|e| e.to_string())?;
    threads.push(
        std::thread::Builder::new()
            .name("server".into())
            .spawn(move || rt.block_on(accept(listener, shared, rx)))
            .map_err(|e| e.to_string())?,
    );
    Ok(Running { addr, hosts, stop, shutdown: Some(tx), threads })
}

/// A session's own thread: step it at its pace until the server stops. A client never
/// holds its lock for longer than reading a frame or carrying out a command (on the
/// blocking pool, never on the network thread).
fn pace(host: &Host, stop: &AtomicBool, clock: &dyn tvc_core::pacing::WallClock) {
    while !stop.load(Ordering::Relaxed) {
        let job = {
            let mut h = host.lock();
            h.session.tick(clock, 0.010);
            h.session.take_debrief_job()
        };
        // The lesson's end: its debrief drawn and written with the lock let go.
        if let Some(job) = job {
            match job() {
                Ok(path) => host.lock().session.tell(format!("debrief written to {}", path.display())),
                // Said on the consoles and kept for the station to report (and fail by).
                Err(e) => host.lock().session.note_file_failure(format!("debrief not written: {e}")),
            }
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// What a client's message asks of its task beyond what it answered at once.
enum Next {
    /// Nothing: answered.
    Done,
    /// Carry out this command line (on the blocking pool: it takes the session's lock).
    Command(u32, String),
    /// Take (true) or give back the control of the session.
    Control(bool),
}

struct Shared {
    hosts: Vec<Arc<Host>>,
    config: ServeConfig,
    slots: Mutex<Slots>,
    /// The console at each single seat: its connection's number and the switch that tells
    /// it another console took the seat over.
    seated: Mutex<std::collections::HashMap<SeatKey, (u64, tokio::sync::oneshot::Sender<String>)>>,
}

impl Shared {
    fn slots(&self) -> MutexGuard<'_, Slots> {
        self.slots.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

async fn accept(
    listener: std::net::TcpListener,
    shared: Arc<Shared>,
    mut shutdown: tokio::sync::oneshot::Receiver<()>,
) {
    let Ok(listener) = tokio::net::TcpListener::from_std(listener) else { return };
    let tls = shared.config.tls.clone().map(tokio_rustls::TlsAcceptor::from);
    let mut tasks = tokio::task::JoinSet::new();
    // After a failed accept (out of file descriptors, say) the next waits, doubling to a
    // second: a failing accept must not spin a core.
    let mut backoff = Duration::ZERO;
    loop {
        tokio::select! {
            _ = &mut shutdown => break,
            accepted = listener.accept() => match accepted {
                Ok((stream, peer)) => {
                    backoff = Duration::ZERO;
                    let Some((id, kill)) = admit(&shared, peer.ip()) else { continue };
                    let _ = stream.set_nodelay(true);
                    let shared = Arc::clone(&shared);
                    let tls = tls.clone();
                    tasks.spawn(async move {
                        let slot = SlotGuard { shared: Arc::clone(&shared), id };
                        let served = async {
                            match &tls {
                                None => client(stream, Arc::clone(&shared), id).await,
                                // The TLS handshake within the hello's bound too: a client
                                // that opens a socket and says nothing holds nothing for long.
                                Some(acceptor) => {
                                    if let Ok(Ok(stream)) = tokio::time::timeout(HELLO_WITHIN, acceptor.accept(stream)).await {
                                        client(stream, Arc::clone(&shared), id).await;
                                    }
                                }
                            }
                        };
                        // Let go unheard when a newer connection needs the slot (the switch
                        // is dropped, not fired, once the hello is valid).
                        tokio::select! {
                            () = served => {}
                            Ok(()) = kill => {}
                        }
                        drop(slot);
                    });
                }
                Err(e) => {
                    // Out of descriptors: free the oldest unheard connection's for a console.
                    if matches!(e.raw_os_error(), Some(23 | 24)) {
                        shared.slots().evict_oldest(None);
                    }
                    backoff = (backoff * 2).clamp(Duration::from_millis(10), Duration::from_secs(1));
                    tokio::time::sleep(backoff).await;
                }
            },
            Some(_) = tasks.join_next(), if !tasks.is_empty() => {}
        }
    }
    tasks.shutdown().await;
}

/// A new connection from `ip` given a slot, the oldest unheard one let go to make room
/// (never one with a valid hello); `None` when every slot is an attached console's.
fn admit(shared: &Shared, ip: std::net::IpAddr) -> Option<(u64, tokio::sync::oneshot::Receiver<()>)> {
    let c = &shared.config;
    let mut slots = shared.slots();
    // Full of connections still on their handshake: this one waits for its turn (refused).
    if slots.from(ip) >= c.max_unauthenticated_per_address && !slots.evict_oldest(Some(ip)) {
        return None;
    }
    if slots.unauthenticated.len() >= c.max_unauthenticated && !slots.evict_oldest(None) {
        return None;
    }
    if slots.open >= c.max_connections && !slots.evict_oldest(None) {
        return None;
    }
    let (tx, rx) = tokio::sync::oneshot::channel();
    slots.next_id += 1;
    let id = slots.next_id;
    slots.open += 1;
    slots.unauthenticated.push_back((id, ip, std::time::Instant::now(), tx));
    Some((id, rx))
}

/// A connection's slot, given back when its task ends however it ends.
struct SlotGuard {
    shared: Arc<Shared>,
    id: u64,
}

impl Drop for SlotGuard {
    fn drop(&mut self) {
        let mut slots = self.shared.slots();
        slots.open -= 1;
        slots.unauthenticated.retain(|(id, _, _, _)| *id != self.id);
    }
}

/// What a client is following, and how far it has been sent.
struct Cursor {
    session: usize,
    /// The time of the newest row sent, and when the next may go.
    last_row: f64,
    next_row: f64,
    /// Simulated time at the last frame.
    time: f64,
    /// Log lines read so far (of the session's whole log).
    log_seen: usize,
    board: Option<Board>,
    /// The board's live part as last sent.
    live: Live,
    /// The marks read so far.
    marks: tvc_core::marks::MarkCursor,
    /// The next frame must be a resync.
    resync: bool,
}

impl Cursor {
    fn on(session: usize) -> Self {
        Self {
            session,
            last_row: f64::NEG_INFINITY,
            next_row: 0.0,
            time: 0.0,
            log_seen: 0,
            board: None,
            live: Live::default(),
            marks: tvc_core::marks::MarkCursor::default(),
            resync: true,
        }
    }
}

/// A token bucket: what a client may still do now.
struct Bucket {
    level: f64,
    per_second: f64,
    burst: f64,
    at: tokio::time::Instant,
}

impl Bucket {
    fn new(per_second: f64, burst: f64) -> Self {
        Self { level: burst, per_second, burst, at: tokio::time::Instant::now() }
    }

    fn take(&mut self) -> bool {
        let now = tokio::time::Instant::now();
        self.level = (self.level + (now - self.at).as_secs_f64() * self.per_second).min(self.burst);
        self.at = now;
        if self.level >= 1.0 {
            self.level -= 1.0;
            true
        } else {
            false
        }
    }
}

fn ws_config(max: usize) -> WebSocketConfig {
    WebSocketConfig::default().max_message_size(Some(max)).max_frame_size(Some(max))
}

/// Whether a WebSocket upgrade may go on: a browser's page sends its `Origin`, which must
/// be one `--allow-origin` names (a console sends none). Refused with 403 and the reason.
fn check_origin(
    allowed: &[String],
    request: &tokio_tungstenite::tungstenite::handshake::server::Request,
    response: tokio_tungstenite::tungstenite::handshake::server::Response,
) -> Result<
    tokio_tungstenite::tungstenite::handshake::server::Response,
    tokio_tungstenite::tungstenite::handshake::server::ErrorResponse,
> {
    let Some(origin) = request.headers().get("origin") else { return Ok(response) };
    let origin = origin.to_str().unwrap_or("");
    if allowed.iter().any(|a| a == origin) {
        return Ok(response);
    }
    let mut refusal = tokio_tungstenite::tungstenite::handshake::server::ErrorResponse::new(Some(format!(
        "a page from origin {origin:?} may not attach here (tvc serve --allow-origin names the ones that may)"
    )));
    *refusal.status_mut() = tokio_tungstenite::tungstenite::http::StatusCode::FORBIDDEN;
    Err(refusal)
}

async fn client<S>(stream: S, shared: Arc<Shared>, id: u64)
where
    S: tokio::io::AsyncRead + tokio::io::AsyncWrite + Unpin + Send + 'static,
{
    let allowed = shared.config.allowed_origins.clone();
    let Ok(Ok(ws)) = tokio::time::timeout(
        HELLO_WITHIN,
        tokio_tungstenite::accept_hdr_async_with_config(
            stream,
            move |req: &_, resp| check_origin(&allowed, req, resp),
            Some(ws_config(MAX_CLIENT_MESSAGE)),
        ),
    )
    .await
    else {
        return;
    };
    let (mut sink, mut incoming) = ws.split();
    // The hello, first and within the bound; anything else is refused with the reason.
    let Some((grant, framing)) = hello(&mut sink, &mut incoming, &shared).await else { return };
    // Heard: this connection keeps its slot now.
    shared.slots().unauthenticated.retain(|(i, _, _, _)| *i != id);
    let Seating { key, mut taken_over, _observer } = take_seat(&shared, grant, id);
    let (tx, mut rx) = mpsc::channel::<Message>(QUEUE);
    let writer = tokio::spawn(async move {
        while let Some(m) = rx.recv().await {
            let closing = matches!(m, Message::Close(_));
            if sink.send(m).await.is_err() || closing {
                break;
            }
        }
        let _ = sink.close().await;
    });
    welcome(&tx, &shared, grant, framing).await;
    let mut c = Attached {
        grant,
        framing,
        cursor: Cursor::on(grant.session.unwrap_or(0)),
        commands: Bucket::new(shared.config.commands_per_second, shared.config.command_burst),
        messages: Bucket::new(shared.config.messages_per_second, 2.0 * shared.config.messages_per_second),
        selects: Bucket::new(shared.config.selects_per_second, 2.0 * shared.config.selects_per_second),
        shared: Arc::clone(&shared),
        tx,
    };
    c.host().clients.fetch_add(1, Ordering::Relaxed);
    let mut frames = tokio::time::interval(shared.config.frame_interval);
    frames.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let mut class = tokio::time::interval(shared.config.class_interval);
    class.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let reason = loop {
        tokio::select! {
            m = incoming.next() => match m {
                Some(Ok(m)) => match c.on_message(&m) {
                    Err(reason) => break Some(reason),
                    Ok(Next::Done) => {}
                    // The session's lock is taken on the blocking pool: a tick, a debrief
                    // being written or another client's command never stalls the thread
                    // every console is served from. This client's own messages wait (in
                    // order) for the answer.
                    Ok(Next::Command(seq, line)) => {
                        let (shared, grant, session) = (Arc::clone(&c.shared), c.grant, c.cursor.session);
                        let r = tokio::task::spawn_blocking(move || command(&shared, grant, session, &line)).await;
                        c.answer(seq, r.unwrap_or_else(|e| Reply::Refused {
                            why: Why::Link,
                            text: format!("refused: the command failed: {e}"),
                        }));
                    }
                    Ok(Next::Control(take)) => {
                        let host = Arc::clone(c.host());
                        let r = tokio::task::spawn_blocking(move || control(&host, take)).await;
                        c.reply(0, r.unwrap_or_else(|e| Err(format!("refused: {e}"))));
                    }
                },
                // Gone, or a protocol error (an oversized message among them).
                Some(Err(e)) => break Some(format!("closed: {e}")),
                None => break None,
            },
            _ = frames.tick() => c.send_frame(),
            _ = class.tick(), if grant.seat == Seat::Instructor => c.send_class(),
            Ok(why) = &mut taken_over => break Some(why),
        }
    };
    c.host().clients.fetch_sub(1, Ordering::Relaxed);
    if let Some(key) = key {
        unseat(&shared, key, id);
    }
    if let Some(reason) = reason {
        tell_closing(&c.tx, reason, framing).await;
    }
    drop(c);
    // Read on (and drop) what the client still sends while the reason goes out: a socket
    // closed with unread data resets the connection, and the client would lose the reason.
    let _ =
        tokio::time::timeout(Duration::from_secs(1), async { while let Some(Ok(_)) = incoming.next().await {} }).await;
    let _ = tokio::time::timeout(Duration::from_secs(1), writer).await;
}

/// The welcome: the seat and the sessions it may follow (a trainee's: their own).
async fn welcome(tx: &mpsc::Sender<Message>, shared: &Shared, grant: Grant, framing: Framing) {
    let sessions: Vec<String> = match grant.session {
        Some(i) => vec![shared.hosts[i].trainee.clone()],
        None => shared.hosts.iter().map(|h| h.trainee.clone()).collect(),
    };
    let welcome = ServerMsg::Welcome { protocol: PROTOCOL, seat: grant.seat, sessions };
    if let Ok(m) = encode(&welcome, framing) {
        let _ = tx.send(m).await;
    }
}

/// Connection `id` leaves its seat (unless another has taken it over since).
fn unseat(shared: &Shared, key: SeatKey, id: u64) {
    let mut seated = shared.seated.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    if seated.get(&key).is_some_and(|(i, _)| *i == id) {
        seated.remove(&key);
    }
}

/// Tell a client why it is closed, then close. The reason waits for room behind what is
/// queued (a second at most): it is the one thing a closed client must be told.
async fn tell_closing(tx: &mpsc::Sender<Message>, reason: String, framing: Framing) {
    let wait = Duration::from_secs(1);
    if let Ok(m) = encode(&ServerMsg::Closing { reason }, framing) {
        let _ = tokio::time::timeout(wait, tx.send(m)).await;
    }
    let _ = tokio::time::timeout(wait, tx.send(Message::Close(None))).await;
}

/// Seat connection `id`: one console per single seat, so a second attach with the same token
/// takes the seat over, the first told why (README: "One seat, one console").
fn take_seat(shared: &Shared, grant: Grant, id: u64) -> Seating {
    let (taken_tx, taken_over) = tokio::sync::oneshot::channel::<String>();
    let key = (grant.seat != Seat::Observer).then_some(SeatKey(grant.seat, grant.session));
    let Some(key) = key else {
        // An observer shares the seat: no one takes it over, so the sender is kept unused
        // (dropped, its receiver would say so at once, and on every turn of the loop).
        return Seating { key: None, taken_over, _observer: Some(taken_tx) };
    };
    let before = shared.seated.lock().unwrap_or_else(std::sync::PoisonError::into_inner).insert(key, (id, taken_tx));
    if let Some((_, kick)) = before {
        let _ = kick.send(crate::protocol::TAKEN_OVER.into());
        let who = match grant.seat {
            Seat::Instructor => "the instructor's seat".to_string(),
            _ => format!("{}'s seat", grant.session.map_or("a trainee", |i| shared.hosts[i].trainee.as_str())),
        };
        // In the sessions' logs, off the network thread (it would wait on a tick).
        let hosts: Vec<Arc<Host>> = grant.session.map_or(shared.hosts.clone(), |i| vec![Arc::clone(&shared.hosts[i])]);
        let line = format!("console take-over: {who} attached from another console");
        drop(tokio::task::spawn_blocking(move || {
            for host in hosts {
                host.lock().session.log_line(&line);
            }
        }));
    }
    Seating { key: Some(key), taken_over, _observer: None }
}

/// A connection's seat: its key in the seated map (none for an observer), where it hears that
/// another console took the seat over, and an observer's sender, kept so that never happens.
struct Seating {
    key: Option<SeatKey>,
    taken_over: tokio::sync::oneshot::Receiver<String>,
    _observer: Option<tokio::sync::oneshot::Sender<String>>,
}

/// The client's hello, first and within [`HELLO_WITHIN`]: the grant its token gives and the
/// framing it speaks, or nothing, the refusal said to the client (a wrong protocol, a wrong
/// token, another message first, no hello in time).
async fn hello<K, I>(sink: &mut K, incoming: &mut I, shared: &Shared) -> Option<(Grant, Framing)>
where
    K: futures_util::Sink<Message> + Unpin,
    I: futures_util::Stream<Item = Result<Message, tokio_tungstenite::tungstenite::Error>> + Unpin,
{
    let (refusal, framing) = match tokio::time::timeout(HELLO_WITHIN, incoming.next()).await {
        Ok(Some(Ok(m))) => match decode::<ClientMsg>(&m) {
            Some(Ok((ClientMsg::Hello { protocol, .. }, framing))) if protocol != PROTOCOL => {
                (format!("protocol {protocol} is not spoken here (this server speaks {PROTOCOL})"), framing)
            }
            Some(Ok((ClientMsg::Hello { token, .. }, framing))) => match shared.config.tokens.check(&token) {
                Some(g) => return Some((g, framing)),
                None => ("refused: wrong or missing token".into(), framing),
            },
            Some(Ok((_, framing))) => ("refused: say hello first".into(), framing),
            Some(Err(e)) => (format!("refused: {e}"), framing_of(&m)),
            None => return None,
        },
        Ok(_) => return None,
        Err(_) => ("refused: no hello within 5 s".into(), Framing::Json),
    };
    let _ = refuse(sink, framing, refusal).await;
    None
}

fn framing_of(m: &Message) -> Framing {
    if matches!(m, Message::Binary(_)) { Framing::Binary } else { Framing::Json }
}

async fn refuse<S>(sink: &mut S, framing: Framing, reason: String) -> Result<(), ()>
where
    S: futures_util::Sink<Message> + Unpin,
{
    let m = encode(&ServerMsg::Closing { reason }, framing).map_err(|_| ())?;
    sink.send(m).await.map_err(|_| ())?;
    sink.send(Message::Close(None)).await.map_err(|_| ())?;
    sink.close().await.map_err(|_| ())
}

/// One attached client.
struct Attached {
    grant: Grant,
    framing: Framing,
    cursor: Cursor,
    commands: Bucket,
    messages: Bucket,
    selects: Bucket,
    shared: Arc<Shared>,
    tx: mpsc::Sender<Message>,
}

/// The authority a seat's commands carry: an observer commands nothing, so only the
/// instructor's differs from the trainee's.
fn role_of(seat: Seat) -> Role {
    if seat == Seat::Instructor { Role::Instructor } else { Role::Trainee }
}

/// Carry out a command line on session `session` with `grant`'s authority and the station's
/// rules (the core's [`tvc_core::remote_rule`], then the session's own), on the blocking
/// pool: it waits for the session's lock.
fn command(shared: &Shared, grant: Grant, session: usize, line: &str) -> Reply {
    let c: Command = match line.parse() {
        Ok(c) => c,
        Err(e) => return Reply::Refused { why: Why::Command, text: format!("refused: {e}") },
    };
    let role = (grant.seat != Seat::Observer).then(|| role_of(grant.seat));
    let mut h = shared.hosts[session].lock();
    if let Err(r) = tvc_core::remote_rule(&c, role, h.instructor_has_control, shared.config.max_rate) {
        return Reply::Refused { text: format!("refused: {c}: {r}"), why: Why::Station(r) };
    }
    match h.session.execute_as(role_of(grant.seat), c) {
        Ok(o) => Reply::Done { effect: o.effect, text: o.message },
        Err(e) => Reply::Refused { why: Why::Command, text: format!("refused: {e}") },
    }
}

/// The instructor takes (true) or gives back the control of a session.
fn control(host: &Host, take: bool) -> Result<String, String> {
    let mut h = host.lock();
    h.instructor_has_control = take;
    let text = if take {
        "the instructor has taken control of this session"
    } else {
        "the instructor has given control back to the trainee"
    };
    h.session.tell(text);
    Ok(text.to_string())
}

impl Attached {
    fn host(&self) -> &Arc<Host> {
        &self.shared.hosts[self.cursor.session]
    }

    fn role(&self) -> Role {
        role_of(self.grant.seat)
    }

    /// Queue a message that must not be lost (a reply): it waits for room only in the sense
    /// that frames leave it some; a client that reads nothing at all loses it.
    fn send(&self, m: &ServerMsg) {
        if let Ok(m) = encode(m, self.framing) {
            let _ = self.tx.try_send(m);
        }
    }

    fn on_message(&mut self, m: &Message) -> Result<Next, String> {
        if !self.messages.take() {
            return Err(format!("flooding: more than {} messages a second", self.shared.config.messages_per_second));
        }
        let msg = match decode::<ClientMsg>(m) {
            None => return Ok(Next::Done),
            Some(Err(e)) => return Err(format!("malformed: {e}")),
            Some(Ok((msg, _))) => msg,
        };
        msg.validate().map_err(|e| format!("malformed: {e}"))?;
        match msg {
            ClientMsg::Hello { .. } => Err("out of order: hello twice".into()),
            ClientMsg::Ping { nonce } => {
                self.send(&ServerMsg::Pong { nonce });
                Ok(Next::Done)
            }
            ClientMsg::Select { session } => {
                let i = usize::try_from(session).unwrap_or(usize::MAX);
                let text = if !self.selects.take() {
                    // Each selection is a whole resync: budgeted, so that twenty observers
                    // clicking through the class cannot slow anyone's console.
                    Err(format!(
                        "refused: more than {} selections a second; slow down",
                        self.shared.config.selects_per_second
                    ))
                } else if self.grant.seat == Seat::Trainee {
                    Err("a trainee follows their own session".to_string())
                } else if i >= self.shared.hosts.len() {
                    Err(format!("no session {session} (there are {})", self.shared.hosts.len()))
                } else {
                    self.host().clients.fetch_sub(1, Ordering::Relaxed);
                    self.cursor = Cursor::on(i);
                    self.host().clients.fetch_add(1, Ordering::Relaxed);
                    Ok(format!("following {}", self.host().trainee))
                };
                self.reply(0, text);
                Ok(Next::Done)
            }
            ClientMsg::TakeControl | ClientMsg::ReleaseControl => {
                let take = matches!(msg, ClientMsg::TakeControl);
                if self.grant.seat != Seat::Instructor {
                    self.reply(0, Err("only the instructor takes and releases control".to_string()));
                    return Ok(Next::Done);
                }
                if !self.commands.take() {
                    self.reply(0, Err("refused: too many requests a second; slow down".to_string()));
                    return Ok(Next::Done);
                }
                Ok(Next::Control(take))
            }
            ClientMsg::Command { seq, line } => {
                if self.commands.take() {
                    return Ok(Next::Command(seq, line));
                }
                self.reply(
                    seq,
                    Err(format!(
                        "refused: more than {} commands a second; slow down",
                        self.shared.config.commands_per_second
                    )),
                );
                Ok(Next::Done)
            }
        }
    }

    /// The link's own answer (a selection, a control request, a limit).
    fn reply(&self, seq: u32, r: Result<String, String>) {
        self.answer(
            seq,
            match r {
                Ok(text) => Reply::Done { effect: tvc_core::Effect::Report, text },
                Err(text) => Reply::Refused { why: Why::Link, text },
            },
        );
    }

    fn answer(&self, seq: u32, reply: Reply) {
        self.send(&ServerMsg::Reply { seq, reply });
    }

    fn send_frame(&mut self) {
        // A client behind on reading gets no frame now, and the whole state once it catches up.
        if self.tx.capacity() <= FRAME_ROOM {
            self.cursor.resync = true;
            return;
        }
        // Never waiting on the session: while a tick or a command holds it, this client's
        // frame waits for the next interval (30 ms), and no other client waits at all.
        let msg = {
            let host = Arc::clone(self.host());
            let Some(h) = host.try_lock() else { return };
            self.frame(&h)
        };
        if let Some(msg) = msg {
            self.send(&msg);
        }
    }

    /// What changed since the last frame, or the whole state.
    fn frame(&mut self, h: &Hosted) -> Option<ServerMsg> {
        let s = &h.session;
        let role = self.role();
        let c = &mut self.cursor;
        let now = s.engine().time();
        let history = SessionView::history(s);
        let log = s.engine().event_log();
        let fell_out = history.recent_start().is_some_and(|t| t > c.last_row + ROW_INTERVAL) && c.last_row.is_finite();
        if c.resync || now < c.time || log.len() < c.log_seen || fell_out {
            return Some(self.resync(h));
        }
        let mut rows = Rows::default();
        for r in history.recent_between(c.last_row + 1e-9, now) {
            if r[0] >= c.next_row {
                rows.push(r);
                c.last_row = r[0];
                c.next_row = r[0] + ROW_INTERVAL * 0.999;
            }
        }
        let schedule = s.sees_schedule_as(role);
        let lines: Vec<(f64, String)> = log
            .iter_from(c.log_seen)
            .filter(|(_, m)| schedule || !tvc_core::log::tells_the_schedule(m))
            .cloned()
            .collect();
        c.log_seen = log.len();
        c.time = now;
        let board = board(h, role);
        // The live part changes at every step and goes in every frame; the rest only when it
        // changed.
        let live = Live::of(&board);
        let changed = c.board.as_ref().is_none_or(|old| !same_but_live(old, &board));
        if changed {
            c.board = Some(board.clone());
        }
        let marks = s.marks_since(&mut c.marks);
        if rows.is_empty() && lines.is_empty() && marks.is_empty() && !changed && c.live == live {
            return None;
        }
        c.live = live;
        let session = u32::try_from(self.shown_index()).unwrap_or(0);
        Some(ServerMsg::Frame { session, live, rows, board: changed.then(|| Box::new(board)), log: lines, marks })
    }

    /// The session's index as this client's welcome numbered it.
    fn shown_index(&self) -> usize {
        if self.grant.session.is_some() { 0 } else { self.cursor.session }
    }

    fn resync(&mut self, h: &Hosted) -> ServerMsg {
        let s = &h.session;
        let now = s.engine().time();
        let (rows, last) = resync_rows(SessionView::history(s), now);
        let schedule = s.sees_schedule_as(self.role());
        let log = s.engine().event_log();
        let from = log.len().saturating_sub(RESYNC_LOG_LINES);
        let lines: Vec<(f64, String)> =
            log.iter_from(from).filter(|(_, m)| schedule || !tvc_core::log::tells_the_schedule(m)).cloned().collect();
        let board = board(h, self.role());
        let params_toml = toml::to_string(SessionView::params(s)).unwrap_or_default();
        let c = &mut self.cursor;
        c.marks = tvc_core::marks::MarkCursor::default();
        let mut marks = s.marks_since(&mut c.marks);
        marks.drain(..marks.len().saturating_sub(RESYNC_MARKS));
        c.last_row = last;
        c.next_row = last + ROW_INTERVAL * 0.999;
        c.time = now;
        c.log_seen = log.len();
        c.board = Some(board.clone());
        c.resync = false;
        ServerMsg::Resync {
            session: u32::try_from(self.shown_index()).unwrap_or(0),
            params_toml,
            board: Box::new(board),
            rows,
            log: lines,
            marks,
        }
    }

    fn send_class(&self) {
        if self.tx.capacity() <= FRAME_ROOM {
            return;
        }
        // A session busy now (a tick, a debrief being written) leaves this view out: the
        // next comes within half a second.
        let Some(rows) = self.shared.hosts.iter().map(|host| class_row(host)).collect::<Option<Vec<_>>>() else {
            return;
        };
        self.send(&ServerMsg::Class { rows });
    }
}

/// Coarse spans a resync sends at most for the time before the last minute (merged in
/// groups when the session is longer): 800 rows, about 110 kB, for a day as for an hour.
pub const RESYNC_SPANS: usize = 400;

/// Log lines a resync sends at most, the newest (what follows comes line by line).
pub const RESYNC_LOG_LINES: usize = 500;

/// The newest chart marks a resync carries (a chart shows a few; an hour of a trainee's
/// commands every second is 3,600).
pub const RESYNC_MARKS: usize = 1000;

/// A session's chart history as a resync sends it, and the newest row's time: long ago at
/// the coarsest level (at most [`RESYNC_SPANS`], each the lows then the highs), then the last
/// minute every 100 ms up to ten seconds ago and every 20 ms since (the live rows go on every
/// [`ROW_INTERVAL`]): at most about 1,800 rows, a quarter of a megabyte however long the
/// session, so an instructor following each trainee in turn stays within a console's budget.
#[must_use]
pub fn resync_rows(history: &tvc_core::history::History, now: f64) -> (Rows, f64) {
    let recent_from = history.recent_start().unwrap_or(now);
    let mut rows = Rows::default();
    let old: Vec<&tvc_core::history::Span> = history.coarsest().filter(|sp| sp.t1 < recent_from).collect();
    for group in old.chunks(old.len().div_ceil(RESYNC_SPANS).max(1)) {
        let (first, last) = (group[0], group[group.len() - 1]);
        let (mut lo, mut hi) = (first.lo, first.hi);
        for sp in &group[1..] {
            for k in 1..lo.len() {
                lo[k] = lo[k].min(sp.lo[k]);
                hi[k] = hi[k].max(sp.hi[k]);
            }
        }
        (lo[0], hi[0]) = (first.t0, last.t1);
        rows.push(&lo);
        rows.push(&hi);
    }
    let mut next = f64::NEG_INFINITY;
    let mut newest = f64::NEG_INFINITY;
    for r in history.recent_between(recent_from, now) {
        if r[0] >= next {
            rows.push(r);
            newest = r[0];
            let every = if now - r[0] > 10.0 { 0.100 } else { 0.020 };
            next = r[0] + every * 0.999;
        }
    }
    (rows, newest)
}

/// Whether two boards differ in their live part only.
fn same_but_live(a: &Board, b: &Board) -> bool {
    let mut a = a.clone();
    Live::of(b).apply(&mut a);
    a == *b
}

fn board(h: &Hosted, role: Role) -> Board {
    let mut b = h.session.board_for(role);
    b.control = Some(if h.instructor_has_control { "instructor".into() } else { "trainee".into() });
    b
}

/// A session's row of the class view, if nothing holds it now.
fn class_row(host: &Host) -> Option<ClassRow> {
    let h = host.try_lock()?;
    let s = &h.session;
    let b = s.board_for(Role::Instructor);
    let grade = match (&b.course.outcome, &b.course.criteria) {
        (Some((_, line)), _) => line.clone(),
        (None, Some(c)) => {
            let passed = c.iter().filter(|(_, v)| *v == tvc_core::Verdict::Passed).count();
            let failed = c.iter().filter(|(_, v)| *v == tvc_core::Verdict::Failed).count();
            format!(
                "{passed}/{} passed{}",
                c.len(),
                if failed > 0 { format!(", {failed} failed") } else { String::new() }
            )
        }
        (None, None) => "not graded".into(),
    };
    Some(ClassRow {
        trainee: host.trainee.clone(),
        lesson: b
            .course
            .lesson
            .as_ref()
            .map(|l| l.title.clone())
            .or(b.course.scenario.as_ref().map(|s| s.name.clone()))
            .unwrap_or_else(|| b.params_name.clone()),
        time: b.time,
        state: b.run_state.name().into(),
        grade,
        alarms: b.alarms.iter().filter(|a| a.active || !a.acknowledged).count(),
        control: if h.instructor_has_control { "instructor".into() } else { "trainee".into() },
        clients: host.clients(),
        progress: host.progress(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use tvc_core::history::{History, WIDTH};

    /// An hour of 1 kHz rows (a sine on one column): the resync stays within its bound, its
    /// times never go back, and the envelope keeps the sine's extremes.
    #[test]
    fn a_resync_of_an_hour_is_a_quarter_of_a_megabyte() {
        let mut h = History::default();
        for i in 0..3_600_000u32 {
            let t = f64::from(i) * 1e-3;
            let mut r = [0.0; WIDTH];
            r[0] = t;
            r[3] = (t * std::f64::consts::TAU).sin();
            h.push_row(r);
        }
        let (rows, newest) = resync_rows(&h, 3_599.999);
        // The newest row sent is within one thinning step of now; the live rows go on from it.
        assert!(3_599.999 - newest < 0.020 + 1e-9, "{newest}");
        let bytes = postcard::to_stdvec(&rows).expect("encodes").len();
        assert!(bytes < 300_000, "{bytes} bytes in {} rows", rows.len());
        let back = rows.rows().expect("times in order");
        let (lo, hi) = back.iter().fold((f64::MAX, f64::MIN), |(lo, hi), r| (lo.min(r[3]), hi.max(r[3])));
        assert!(lo < -0.99 && hi > 0.99, "the envelope keeps the extremes: {lo} {hi}");
    }
}
