//! A server and its consoles in one process, on 127.0.0.1 only: authority, refusals, a
//! client that never reads, a lost server and the reconnect, hostile messages.
//!
//! Every wait is bounded (a few seconds at most) and ends by itself.

use crate::common;

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::{token, until};
use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;
use tvc_core::{Scenario, Session, SessionView};
use tvc_net::protocol::{ClientMsg, Framing, PROTOCOL, ServerMsg, decode, encode};
use tvc_net::{Link, Remote, Running, ServeConfig, Tokens, serve};

fn lesson(name: &str) -> Session {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios").join(name);
    let s = Scenario::load(&path).expect("a shipped lesson");
    let mut session = Session::from_scenario(&s);
    // A face's clock (a recording's flush bound), and no debrief left behind by a test.
    common::install(&mut session);
    session.set_auto_debrief(false);
    session
}

fn start(port: u16, tokens: &Tokens, sessions: Vec<(String, Session)>) -> Running {
    let mut config = ServeConfig::new(tokens.clone());
    config.listen = std::net::SocketAddr::from(([127, 0, 0, 1], port));
    serve(sessions, Arc::new(common::Monotonic::default()), config).expect("binds loopback")
}

fn class() -> (Tokens, Vec<(String, Session)>) {
    let names = vec!["ada".to_string(), "bo".to_string()];
    let tokens = Tokens::generate(&names).expect("random");
    let sessions = vec![
        ("ada".to_string(), lesson("lesson-pump-failure-at-40s.toml")),
        ("bo".to_string(), lesson("lesson-torque-motors-lost.toml")),
    ];
    (tokens, sessions)
}

/// A class served with ada's and the instructor's consoles attached, ada's lesson started.
fn started() -> (Running, Remote, Remote) {
    let (tokens, sessions) = class();
    let server = start(0, &tokens, sessions);
    let addr = server.addr.to_string();
    let mut trainee = Remote::connect(&addr, &token(&tokens, "trainee ada")).expect("attaches");
    let instructor = Remote::connect(&addr, &token(&tokens, "instructor")).expect("attaches");
    trainee.run_line("start");
    until(&mut trainee, "running", |r| r.board().run_state == tvc_core::RunState::Running);
    (server, trainee, instructor)
}

fn last_message(r: &Remote) -> String {
    r.messages().back().cloned().unwrap_or_default()
}

#[test]
fn the_trainee_is_refused_what_is_the_instructors_and_sees_it_done() {
    let (tokens, sessions) = class();
    let server = start(0, &tokens, sessions);
    let addr = server.addr.to_string();
    let mut trainee = Remote::connect(&addr, &token(&tokens, "trainee ada")).expect("attaches");
    let mut instructor = Remote::connect(&addr, &token(&tokens, "instructor")).expect("attaches");
    assert_eq!(instructor.sessions(), ["ada", "bo"]);
    assert_eq!(trainee.sessions(), ["ada"]);
    trainee.run_line("start");
    until(&mut trainee, "the lesson started", |r| r.board().run_state == tvc_core::RunState::Running);
    trainee.run_line("pump b fail");
    until(&mut trainee, "the refusal", |r| last_message(r).starts_with("refused"));
    assert!(last_message(&trainee).contains("instructor"), "{}", last_message(&trainee));
    instructor.run_line("pump b fail");
    until(&mut instructor, "the instructor's reply", |r| last_message(r).contains("pump B"));
    until(&mut trainee, "the failure on the trainee's board", |r| r.board().supply.pump_failed[1]);
    // The fault is marked on the trainee's charts as on the server's, with who fired it.
    until(&mut trainee, "the fault's mark", |r| {
        r.marks_between(0.0, f64::INFINITY).iter().any(|m| m.kind == tvc_core::marks::MarkKind::Fault)
    });
    let served = server.hosts()[0].with(|h| h.session.marks_between(0.0, f64::INFINITY));
    let fault = |m: &&tvc_core::marks::Mark| m.kind == tvc_core::marks::MarkKind::Fault;
    let remote = trainee.marks_between(0.0, f64::INFINITY);
    assert_eq!(remote.iter().filter(fault).collect::<Vec<_>>(), served.iter().filter(fault).collect::<Vec<_>>());
    assert!(remote.iter().any(|m| m.label.starts_with("instructor")), "{remote:?}");
    // The trainee's board never carries the schedule.
    instructor.run_line("arm tm tilt 1 at 9");
    until(&mut instructor, "the armed list", |r| !r.board().course.armed.is_empty());
    std::thread::sleep(Duration::from_millis(200));
    trainee.poll();
    assert!(trainee.board().course.armed.is_empty());
    assert!(trainee.board().course.lesson.as_ref().is_some_and(|l| l.instructor_notes.is_empty()));
    assert!(!trainee.event_log().iter().any(|(_, m)| m.starts_with("armed #")));
    // Files on the server's disk are no remote console's to name.
    instructor.run_line("save /tmp/anything.toml");
    until(&mut instructor, "the refusal of save", |r| last_message(r).contains("names a file on the server"));
    // An observer watches only.
    let mut observer = Remote::connect(&addr, &token(&tokens, "observer")).expect("attaches");
    observer.run_line("ack");
    until(&mut observer, "the observer's refusal", |r| last_message(r).contains("observer only watches"));
    drop(server.shutdown());
}

#[test]
fn the_instructor_takes_and_releases_control() {
    let (server, mut trainee, mut instructor) = started();
    instructor.run_line("step pitch 0.5");
    // Any message, not the last: the lesson's start may be told after the refusal.
    until(&mut instructor, "refused without control", |r| r.messages().iter().any(|m| m.contains("take it first")));
    instructor.control(true);
    until(&mut trainee, "control shown to the trainee", |r| r.board().control.as_deref() == Some("instructor"));
    trainee.run_line("step pitch 0.5");
    until(&mut trainee, "the trainee refused", |r| last_message(r).contains("the instructor has control"));
    instructor.run_line("step pitch 0.5");
    until(&mut instructor, "the instructor's step", |r| last_message(r).starts_with("pitch"));
    instructor.control(false);
    until(&mut trainee, "control back", |r| r.board().control.as_deref() == Some("trainee"));
    trainee.run_line("step pitch 0.25");
    until(&mut trainee, "the trainee's step", |r| last_message(r).starts_with("pitch"));
    drop(server.shutdown());
}

#[test]
fn a_wrong_token_is_refused_with_nothing_else() {
    let (tokens, sessions) = class();
    let server = start(0, &tokens, sessions);
    let addr = server.addr.to_string();
    let e = Remote::connect(&addr, "not-a-token").expect_err("refused");
    assert!(e.contains("wrong or missing token"), "{e}");
    let e = Remote::connect(&addr, "").expect_err("refused");
    assert!(e.contains("wrong or missing token"), "{e}");
    drop(server.shutdown());
}

/// A raw WebSocket on loopback, for what a console never sends.
async fn raw(addr: &str) -> tokio_tungstenite::WebSocketStream<tokio::net::TcpStream> {
    let tcp = tokio::net::TcpStream::connect(addr).await.expect("loopback");
    tokio_tungstenite::client_async(format!("ws://{addr}/"), tcp).await.expect("handshake").0
}

/// What the server says before it closes, within two seconds.
async fn closing_reason(ws: &mut tokio_tungstenite::WebSocketStream<tokio::net::TcpStream>) -> Option<String> {
    let end = tokio::time::Instant::now() + Duration::from_secs(2);
    while let Ok(Some(Ok(m))) = tokio::time::timeout_at(end, ws.next()).await {
        if let Some(Ok((ServerMsg::Closing { reason }, _))) = decode::<ServerMsg>(&m) {
            return Some(reason);
        }
    }
    None
}

#[test]
fn a_client_that_never_reads_slows_nothing() {
    let (tokens, sessions) = class();
    let server = start(0, &tokens, sessions);
    let addr = server.addr.to_string();
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("runtime");
    // It says hello, then reads nothing for three seconds while frames pile up.
    let stalled = rt.block_on(async {
        let mut ws = raw(&addr).await;
        let hello =
            encode(&ClientMsg::Hello { protocol: PROTOCOL, token: token(&tokens, "instructor") }, Framing::Binary)
                .expect("encodes");
        ws.send(hello).await.expect("sent");
        ws
    });
    let mut trainee = Remote::connect(&addr, &token(&tokens, "trainee ada")).expect("attaches");
    trainee.run_line("start");
    until(&mut trainee, "running", |r| r.board().run_state == tvc_core::RunState::Running);
    let t0 = trainee.board().time;
    let wall = Instant::now();
    std::thread::sleep(Duration::from_secs(3));
    until(&mut trainee, "fresh frames", |r| r.board().time > t0 + 2.5);
    let simulated = trainee.board().time - t0;
    let elapsed = wall.elapsed().as_secs_f64();
    assert!(simulated > 0.9 * elapsed - 0.2, "simulated {simulated:.3} s in {elapsed:.3} s");
    drop(stalled);
    drop(server.shutdown());
}

#[test]
fn a_console_outlives_its_server_and_resumes_with_the_whole_state() {
    let (tokens, sessions) = class();
    // A free port, then the server on it twice.
    let port = std::net::TcpListener::bind("127.0.0.1:0").expect("loopback").local_addr().expect("addr").port();
    let server = start(port, &tokens, sessions);
    let addr = server.addr.to_string();
    let mut trainee = Remote::connect(&addr, &token(&tokens, "trainee ada")).expect("attaches");
    trainee.run_line("start");
    until(&mut trainee, "a second of charts", |r| r.history().latest().is_some_and(|row| row[0] > 1.0));
    drop(server.shutdown());
    until(&mut trainee, "disconnected", |r| matches!(r.link(), Link::Disconnected { .. }));
    assert!(trainee.link_line().starts_with("DISCONNECTED"), "{}", trainee.link_line());
    let (_, sessions) = class();
    let again = start(port, &tokens, sessions);
    until(&mut trainee, "reconnected", |r| matches!(r.link(), Link::Connected { .. }) && r.board().time < 1.0);
    // The new server's session starts at its briefing, with the whole state sent.
    until(&mut trainee, "the new state", |r| r.board().run_state == tvc_core::RunState::Briefing);
    drop(again.shutdown());
}

#[test]
fn hostile_messages_close_only_their_client() {
    // Authenticated as an observer: a seat of many, so the hostile clients do not take
    // the trainee's seat over (a second console on it would).
    let (tokens, sessions) = class();
    let server = start(0, &tokens, sessions);
    let addr = server.addr.to_string();
    let mut trainee = Remote::connect(&addr, &token(&tokens, "trainee ada")).expect("attaches");
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("runtime");
    let cases: Vec<(Option<ClientMsg>, Message, &str)> = vec![
        (None, Message::Text(r#"{"command":{"seq":1,"line":"ack"}}"#.into()), "say hello first"),
        (None, Message::Binary(vec![0xff; 40].into()), "refused"),
        (None, Message::Text(r#"{"hello":{"protocol":1,"token":"x","seat":"instructor"}}"#.into()), "refused"),
        (None, Message::Text(r#"{"hello":{"protocol":9,"token":"x"}}"#.into()), "protocol 9"),
        (
            Some(ClientMsg::Hello { protocol: PROTOCOL, token: token(&tokens, "observer") }),
            Message::Text(r#"{"hello":{"protocol":1,"token":"again"}}"#.into()),
            "hello twice",
        ),
        (
            Some(ClientMsg::Hello { protocol: PROTOCOL, token: token(&tokens, "observer") }),
            Message::Text("x".repeat(20_000).into()),
            "",
        ),
        (
            Some(ClientMsg::Hello { protocol: PROTOCOL, token: token(&tokens, "observer") }),
            Message::Text(format!(r#"{{"command":{{"seq":1,"line":"{}"}}}}"#, "a".repeat(2_000)).into()),
            "longer than",
        ),
    ];
    for (hello, hostile, expected) in cases {
        let reason = rt.block_on(async {
            let mut ws = raw(&addr).await;
            if let Some(h) = hello {
                ws.send(encode(&h, Framing::Json).expect("encodes")).await.expect("sent");
            }
            let _ = ws.send(hostile).await;
            closing_reason(&mut ws).await
        });
        match reason {
            Some(r) => assert!(r.contains(expected), "{expected:?} not in {r:?}"),
            // An oversized message is cut at the socket: no reason can follow it.
            None => assert!(expected.is_empty(), "no reason for a case expecting {expected:?}"),
        }
    }
    trainee.run_line("start");
    until(&mut trainee, "the session undisturbed", |r| {
        r.board().time > 0.3 && matches!(r.link(), Link::Connected { .. })
    });
    drop(server.shutdown());
}

#[test]
fn a_networked_session_replays_bit_for_bit() {
    let (tokens, sessions) = class();
    let server = start(0, &tokens, sessions);
    let addr = server.addr.to_string();
    let dir = std::env::temp_dir().join(format!("tvc-net-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp");
    let csv = dir.join("ada.csv");
    server.hosts()[0]
        .with(|h| h.session.execute(tvc_core::Command::Record(Some(csv.clone()))).map(|_| ()))
        .expect("records");
    let mut trainee = Remote::connect(&addr, &token(&tokens, "trainee ada")).expect("attaches");
    let mut instructor = Remote::connect(&addr, &token(&tokens, "instructor")).expect("attaches");
    trainee.run_line("start");
    until(&mut trainee, "running", |r| r.board().time > 0.3);
    instructor.run_line("arm tm tilt 1 when pitch_deg above 0.5");
    until(&mut instructor, "armed", |r| last_message(r).starts_with("armed #"));
    trainee.run_line("step yaw 0.3");
    until(&mut trainee, "the step", |r| last_message(r).starts_with("yaw"));
    instructor.run_line("pump b fail");
    until(&mut trainee, "the fault", |r| r.board().supply.pump_failed[1]);
    trainee.run_line("ack");
    until(&mut trainee, "the acknowledgement", |r| r.board().time > 2.0);
    let hosts = server.shutdown();
    let saved = dir.join("ada-session.toml");
    hosts[0].with(|h| {
        h.session.execute(tvc_core::Command::StopRecording).expect("closes the recording");
        h.session.save_scenario(&saved).expect("saves");
    });
    let text = std::fs::read_to_string(&saved).expect("saved");
    assert!(text.contains("by = \"instructor\""), "the instructor's commands carry their author:\n{text}");
    assert!(text.contains("by = \"operator\""), "the trainee's too:\n{text}");
    let scenario = Scenario::load(&saved).expect("loads");
    match tvc_core::replay::compare(&scenario, &csv).expect("compares") {
        c @ tvc_core::replay::Comparison::Identical { .. } => println!("{c}"),
        c => panic!("the replay differs: {c}"),
    }
    let _ = std::fs::remove_dir_all(&dir);
}

mod hostile {
    use super::*;
    use proptest::prelude::*;

    /// What a hostile or broken client might send after (or instead of) a hello.
    fn payload() -> impl Strategy<Value = Message> {
        prop_oneof![
            proptest::collection::vec(any::<u8>(), 0..300).prop_map(|b| Message::Binary(b.into())),
            "\\PC{0,200}".prop_map(|s| Message::Text(s.into())),
            // Near-valid JSON: real variants with odd fields and values.
            (0usize..6, "\\PC{0,40}", any::<i64>()).prop_map(|(k, s, n)| {
                let text = match k {
                    0 => format!(r#"{{"command":{{"seq":{n},"line":"{s}"}}}}"#),
                    1 => format!(r#"{{"select":{{"session":{n}}}}}"#),
                    2 => format!(r#"{{"ping":{{"nonce":"{s}"}}}}"#),
                    3 => format!(r#"{{"take_control":{n}}}"#),
                    4 => format!(r#"{{"hello":{{"protocol":{n},"token":"{s}"}}}}"#),
                    _ => format!(r#"["command",{n},"{s}"]"#),
                };
                Message::Text(text.into())
            }),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        /// Whatever arrives, the server neither panics nor disturbs the session: it goes on
        /// in pace, and a good console still attaches and commands.
        #[test]
        fn malformed_messages_never_disturb_the_session(hello in any::<bool>(), messages in proptest::collection::vec(payload(), 1..4)) {
            let (tokens, sessions) = class();
            let server = start(0, &tokens, sessions);
            let addr = server.addr.to_string();
            let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("runtime");
            rt.block_on(async {
                let mut ws = raw(&addr).await;
                if hello {
                    let h = ClientMsg::Hello { protocol: PROTOCOL, token: token(&tokens, "trainee ada") };
                    let _ = ws.send(encode(&h, Framing::Binary).expect("encodes")).await;
                }
                for m in messages {
                    if ws.send(m).await.is_err() {
                        break;
                    }
                }
                // Read what comes for a moment; a close, a reason or frames are all fine.
                let end = tokio::time::Instant::now() + Duration::from_millis(150);
                while let Ok(Some(Ok(_))) = tokio::time::timeout_at(end, ws.next()).await {}
            });
            let mut trainee = Remote::connect(&addr, &token(&tokens, "trainee ada")).expect("a good console still attaches");
            trainee.run_line("start");
            until(&mut trainee, "the session running", |r| r.board().time > 0.2);
            trainee.run_line("step pitch 0.5");
            until(&mut trainee, "a command still answered", |r| last_message(r).starts_with("pitch"));
            drop(server.shutdown());
        }
    }
}

#[test]
fn a_flood_of_commands_is_rate_limited_and_a_flood_of_messages_closed() {
    let (tokens, sessions) = class();
    let server = start(0, &tokens, sessions);
    let addr = server.addr.to_string();
    let mut trainee = Remote::connect(&addr, &token(&tokens, "trainee ada")).expect("attaches");
    // Sixty commands at once: the burst of forty is carried out, what comes faster than the
    // bucket refills is refused with the limit.
    for _ in 0..60 {
        trainee.run_line("armed");
    }
    until(&mut trainee, "the limit", |r| r.messages().iter().any(|m| m.contains("more than 20 commands a second")));
    // A raw client sending a thousand pings at once is closed as a flood.
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("runtime");
    let reason = rt.block_on(async {
        let mut ws = raw(&addr).await;
        let hello = ClientMsg::Hello { protocol: PROTOCOL, token: token(&tokens, "observer") };
        ws.send(encode(&hello, Framing::Binary).expect("encodes")).await.expect("sent");
        for nonce in 0..1_000 {
            if ws.send(encode(&ClientMsg::Ping { nonce }, Framing::Binary).expect("encodes")).await.is_err() {
                break;
            }
        }
        closing_reason(&mut ws).await
    });
    assert!(reason.is_some_and(|r| r.contains("flooding")), "the flood is closed with its reason");
    // The trainee's bucket refills (20 a second) and the session was never disturbed.
    std::thread::sleep(Duration::from_millis(500));
    trainee.run_line("start");
    until(&mut trainee, "the session undisturbed", |r| r.board().time > 0.2);
    drop(server.shutdown());
}

#[test]
fn the_instructors_rewind_resyncs_every_console_on_the_session() {
    let (server, mut trainee, mut instructor) = started();
    // Ten times real time (the fastest a served session may run), past the 5 s rewind point.
    instructor.run_line("rate 10");
    until(&mut trainee, "past 6 s", |r| r.board().time > 6.0);
    instructor.run_line("rate 20");
    until(&mut instructor, "the rate refused", |r| last_message(r).contains("at most at 10×"));
    let resyncs = trainee.stats().resyncs;
    instructor.run_line("freeze");
    instructor.run_line("rewind 5");
    until(&mut instructor, "the rewind", |r| last_message(r).contains("rewound"));
    // Time went back: the trainee's console has the whole state again, charts to 5 s.
    until(&mut trainee, "the resync", |r| r.stats().resyncs > resyncs && r.board().time < 5.1);
    let latest = trainee.history().latest().map_or(f64::NAN, |row| row[0]);
    assert!(latest <= 5.0 + 1e-9, "no row after the rewind point: {latest}");
    drop(server.shutdown());
}

/// One flooding client of the class: `lines` over and over as fast as the message limit
/// allows (with pings, selections and control requests between), until `stop`.
async fn flood(addr: String, token: String, lines: Vec<&'static str>, stop: Arc<std::sync::atomic::AtomicBool>) {
    let mut ws = raw(&addr).await;
    let hello = ClientMsg::Hello { protocol: PROTOCOL, token };
    if ws.send(encode(&hello, Framing::Binary).expect("encodes")).await.is_err() {
        return;
    }
    let (mut tx, mut rx) = ws.split();
    // Read (and drop) what comes back, so that the server never holds the flood's replies.
    let reader = tokio::spawn(async move { while let Some(Ok(_)) = rx.next().await {} });
    let mut seq = 0u32;
    let mut tick = tokio::time::interval(Duration::from_micros(5_500));
    while !stop.load(std::sync::atomic::Ordering::Relaxed) {
        tick.tick().await;
        seq += 1;
        let msg = match seq % 8 {
            0 => ClientMsg::Ping { nonce: u64::from(seq) },
            1 => ClientMsg::Select { session: seq % 2 },
            2 => ClientMsg::TakeControl,
            _ => ClientMsg::Command { seq, line: lines[seq as usize % lines.len()].to_string() },
        };
        if tx.send(encode(&msg, Framing::Binary).expect("encodes")).await.is_err() {
            break;
        }
    }
    reader.abort();
}

#[test]
fn one_trainee_flooding_every_kind_of_command_never_fails_another() {
    // Bo flies the pump failure (cut to 9 s) while ada floods every kind of command within
    // the limits (about 180 messages a second: debrief, save, snapshots, rewinds, steps,
    // selections, control requests, pings) and twenty observers select a session 90 times
    // a second each (every one a resync, were it not budgeted).
    let names = vec!["ada".to_string(), "bo".to_string()];
    let tokens = Tokens::generate(&names).expect("random");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-pump-failure-at-40s.toml");
    let text = std::fs::read_to_string(&path).expect("lesson").replace("duration = 17.0", "duration = 9.0");
    let mut bo = Session::from_scenario(&Scenario::from_toml_str(&path, &text).expect("lesson").for_trainee());
    common::install(&mut bo);
    bo.set_auto_debrief(false);
    let sessions = vec![("ada".to_string(), lesson("lesson-both-pumps-fail.toml")), ("bo".to_string(), bo)];
    let server = start(0, &tokens, sessions);
    let addr = server.addr.to_string();
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flooders = {
        let (addr, stop) = (addr.clone(), Arc::clone(&stop));
        let ada = token(&tokens, "trainee ada");
        let observer = token(&tokens, "observer");
        std::thread::spawn(move || {
            let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("runtime");
            rt.block_on(async move {
                let lines = vec![
                    "debrief",
                    "save /tmp/x.toml",
                    "armed",
                    "ack",
                    "step pitch 0.1",
                    "snapshot a",
                    "rewind 0",
                    "note hi",
                    "record",
                    "rate 0.5",
                    "controller ilcu",
                    "start",
                    "freeze",
                    "hold yaw 0.2",
                ];
                let mut tasks = vec![tokio::spawn(flood(addr.clone(), ada, lines, Arc::clone(&stop)))];
                for _ in 0..20 {
                    tasks.push(tokio::spawn(flood(addr.clone(), observer.clone(), vec!["armed"], Arc::clone(&stop))));
                }
                for t in tasks {
                    let _ = t.await;
                }
            });
        })
    };
    // Bo's console, raw, measuring: each command's round trip (an upper bound on the time
    // from its arrival to its being applied) and the frames it gets.
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("runtime");
    let (latencies, frames, seconds, acked) = rt.block_on(async {
        let mut ws = raw(&addr).await;
        let hello = ClientMsg::Hello { protocol: PROTOCOL, token: token(&tokens, "trainee bo") };
        ws.send(encode(&hello, Framing::Binary).expect("encodes")).await.expect("hello");
        let send = |seq: u32, line: &str| encode(&ClientMsg::Command { seq, line: line.into() }, Framing::Binary);
        ws.send(send(1, "start").expect("encodes")).await.expect("start");
        let t0 = Instant::now();
        let mut sent: Vec<(u32, Instant)> = Vec::new();
        let (mut latencies, mut frames, mut seq) = (Vec::new(), 0u32, 1u32);
        let mut alarm_seen: Option<Instant> = None;
        let mut acked = false;
        let mut probe = tokio::time::interval(Duration::from_millis(100));
        let end = t0 + Duration::from_secs(12);
        loop {
            tokio::select! {
                _ = probe.tick() => {
                    seq += 1;
                    // A person's acknowledgement 1.4 s after the alarm shows; else a probe.
                    let line = if !acked && alarm_seen.is_some_and(|t| t.elapsed() > Duration::from_millis(1400)) {
                        acked = true;
                        "ack"
                    } else {
                        "armed"
                    };
                    sent.push((seq, Instant::now()));
                    ws.send(send(seq, line).expect("encodes")).await.expect("command");
                }
                m = tokio::time::timeout_at(end.into(), ws.next()) => {
                    let Ok(Some(Ok(m))) = m else { break };
                    match decode::<ServerMsg>(&m) {
                        Some(Ok((ServerMsg::Reply { seq: s, .. }, _))) => {
                            if let Some((_, at)) = sent.iter().find(|(q, _)| *q == s) {
                                latencies.push(at.elapsed().as_secs_f64());
                            }
                        }
                        Some(Ok((ServerMsg::Frame { board, .. }, _))) => {
                            frames += 1;
                            if let Some(b) = board
                                && alarm_seen.is_none()
                                && b.alarms.iter().any(|a| a.kind.contains("pump A failed"))
                            {
                                alarm_seen = Some(Instant::now());
                            }
                            if b_outcome_done(&m) { break; }
                        }
                        _ => {}
                    }
                }
            }
        }
        (latencies, frames, t0.elapsed().as_secs_f64(), acked)
    });
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let _ = flooders.join();
    let hosts = server.shutdown();
    let (passed, flags) = hosts[1].with(|h| {
        let g = h.session.grader().expect("graded");
        (h.session.lesson_outcome().map(|(p, _)| p), g.flags().iter().map(|f| f.what.clone()).collect::<Vec<_>>())
    });
    let mut sorted = latencies.clone();
    sorted.sort_by(f64::total_cmp);
    let p99 = sorted[((sorted.len() as f64 * 0.99).ceil() as usize).min(sorted.len()) - 1];
    let fps = f64::from(frames) / seconds;
    eprintln!(
        "flood: {} probes, round trip p50 {:.2} ms p99 {:.2} ms max {:.2} ms; {fps:.1} frames/s over {seconds:.1} s",
        sorted.len(),
        sorted[sorted.len() / 2] * 1e3,
        p99 * 1e3,
        sorted[sorted.len() - 1] * 1e3
    );
    assert!(acked, "bo acknowledged");
    assert!(sorted.len() > 50, "{} replies", sorted.len());
    assert!(p99 <= 0.020, "bo's commands answered within 20 ms at the 99th percentile: {:.2} ms", p99 * 1e3);
    assert!(fps >= 30.0, "bo's frames: {fps:.1} a second");
    assert_eq!(passed, Some(true), "bo's grade is the one he earned: {flags:?}");
    assert!(!flags.iter().any(|f| f.contains("fell behind")), "bo's session kept real time: {flags:?}");
}

/// Whether a frame's board says the lesson is judged.
fn b_outcome_done(m: &Message) -> bool {
    matches!(decode::<ServerMsg>(m), Some(Ok((ServerMsg::Frame { board: Some(b), .. }, _))) if b.course.outcome.is_some())
}
