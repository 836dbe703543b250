//! The server's edge (issue 34), on 127.0.0.1 only, every wait bounded: messages decoded
//! strictly in both framings, one console per seat, browsers' origins, the slots an unheard
//! crowd may hold, the core's refusals and effects in the replies, one line limit.

use crate::common;

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::{token, until};
use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;
use tvc_core::{Effect, Scenario, Session};
use tvc_net::protocol::{ClientMsg, Framing, PROTOCOL, Reply, ServerMsg, Why, decode, encode};
use tvc_net::{Remote, Running, ServeConfig, Tokens, serve};

fn free_session() -> Session {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/flight-pitch-step.toml");
    let mut s = Session::from_scenario(&Scenario::load(&path).expect("a shipped scenario"));
    common::install(&mut s);
    s.set_auto_debrief(false);
    s
}

fn start(config: impl FnOnce(&mut ServeConfig)) -> (Running, Tokens) {
    let tokens = Tokens::generate(&["ada".to_string()]).expect("random");
    let mut c = ServeConfig::new(tokens.clone());
    c.listen = std::net::SocketAddr::from(([127, 0, 0, 1], 0));
    config(&mut c);
    let server = serve(vec![("ada".to_string(), free_session())], Arc::new(common::Monotonic::default()), c)
        .expect("binds loopback");
    (server, tokens)
}

fn said(r: &Remote, what: &str) -> bool {
    r.messages().iter().any(|m| m.contains(what))
}

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread().enable_all().build().expect("runtime")
}

type Ws = tokio_tungstenite::WebSocketStream<tokio::net::TcpStream>;

/// A WebSocket to the server at `url` (`ws://127.0.0.1:PORT`), with the request's headers.
async fn connect(
    req: tokio_tungstenite::tungstenite::handshake::client::Request,
) -> Result<Ws, tokio_tungstenite::tungstenite::Error> {
    let host = req.uri().authority().expect("an address").as_str().to_string();
    let stream = tokio::net::TcpStream::connect(host).await.expect("connects");
    tokio_tungstenite::client_async(req, stream).await.map(|(ws, _)| ws)
}

fn request(url: &str) -> tokio_tungstenite::tungstenite::handshake::client::Request {
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    url.into_client_request().expect("a request")
}

/// The reason the server closes `ws` with, within five seconds.
async fn closing(ws: &mut Ws) -> Option<String> {
    let deadline = tokio::time::sleep(Duration::from_secs(5));
    tokio::pin!(deadline);
    loop {
        tokio::select! {
            () = &mut deadline => return None,
            m = ws.next() => match m {
                Some(Ok(m)) => if let Some(Ok((ServerMsg::Closing { reason }, _))) = decode::<ServerMsg>(&m) {
                    return Some(reason);
                },
                _ => return None,
            },
        }
    }
}

#[test]
fn a_binary_message_with_bytes_after_it_is_refused_as_json_with_text_after_it_is() {
    let (server, tokens) = start(|_| {});
    let addr = format!("ws://{}", server.addr);
    let hello = ClientMsg::Hello { protocol: PROTOCOL, token: token(&tokens, "trainee ada") };
    runtime().block_on(async {
        let Message::Binary(bytes) = encode(&hello, Framing::Binary).expect("encodes") else { panic!("binary") };
        let mut junk = bytes.to_vec();
        junk.extend_from_slice(b"\x00junk");
        let mut ws = connect(request(&addr)).await.expect("connects");
        ws.send(Message::Binary(junk.into())).await.expect("sends");
        let reason = closing(&mut ws).await.expect("closed with a reason");
        assert!(reason.contains("5 bytes after the message"), "{reason}");
        let Message::Text(text) = encode(&hello, Framing::Json).expect("encodes") else { panic!("text") };
        let mut ws = connect(request(&addr)).await.expect("connects");
        ws.send(Message::Text(format!("{}junk", text.as_str()).into())).await.expect("sends");
        let reason = closing(&mut ws).await.expect("closed with a reason");
        assert!(reason.contains("trailing characters"), "{reason}");
    });
}

#[test]
fn a_second_console_on_a_seat_takes_it_over_and_the_first_is_told() {
    let (server, tokens) = start(|_| {});
    let addr = server.addr.to_string();
    let ada = token(&tokens, "trainee ada");
    let mut first = Remote::connect(&addr, &ada).expect("attaches");
    let mut second = Remote::connect(&addr, &ada).expect("attaches too");
    until(&mut first, "the take-over", |r| said(r, "taken over: another console attached with this seat's token"));
    second.run_line("step pitch 0.2");
    until(&mut second, "the command's reply", |r| said(r, "pitch"));
    assert_eq!(server.hosts()[0].clients(), 1, "one console on the seat");
    let logged = server.hosts()[0]
        .with(|h| h.session.engine().event_log().iter().any(|(_, l)| l.contains("console take-over: ada's seat")));
    assert!(logged, "the take-over is in the session's log");
    // An observer's seat takes any number.
    let obs = token(&tokens, "observer");
    let (mut a, mut b) = (Remote::connect(&addr, &obs).expect("one"), Remote::connect(&addr, &obs).expect("two"));
    std::thread::sleep(Duration::from_millis(300));
    a.poll();
    b.poll();
    assert!(!said(&a, "taken over") && !said(&b, "taken over"));
}

#[test]
fn a_page_from_a_foreign_origin_is_refused_and_a_named_one_attaches() {
    let (server, _tokens) = start(|c| c.allowed_origins = vec!["https://station.example".into()]);
    let url = format!("ws://{}", server.addr);
    runtime().block_on(async {
        for (origin, allowed) in [("https://evil.example", false), ("https://station.example", true)] {
            let mut req = request(&url);
            req.headers_mut().insert("origin", origin.parse().expect("header"));
            match connect(req).await {
                Ok(_) => assert!(allowed, "{origin} was let in"),
                Err(tokio_tungstenite::tungstenite::Error::Http(resp)) => {
                    assert!(!allowed, "{origin} refused");
                    assert_eq!(resp.status(), 403);
                }
                Err(e) => panic!("{origin}: {e}"),
            }
        }
        // A console sends no Origin.
        connect(request(&url)).await.expect("no origin, a console");
    });
}

#[test]
fn an_unheard_crowd_leaves_room_for_a_console_with_its_token() {
    let (server, tokens) = start(|c| {
        c.max_unauthenticated = 4;
        c.max_unauthenticated_per_address = 4;
    });
    // Forty sockets that open and say nothing (each would hold a slot for five seconds).
    let crowd: Vec<std::net::TcpStream> =
        (0..40).map(|_| std::net::TcpStream::connect(server.addr).expect("connects")).collect();
    // Past the handshake's grace: silent long enough to be let go for a console.
    std::thread::sleep(tvc_net::server::HANDSHAKE_GRACE + Duration::from_millis(150));
    let t0 = Instant::now();
    let mut ada = Remote::connect(&server.addr.to_string(), &token(&tokens, "trainee ada")).expect("attaches");
    assert!(t0.elapsed() < Duration::from_secs(2), "{:?} to attach past the crowd", t0.elapsed());
    ada.run_line("step pitch 0.1");
    until(&mut ada, "a reply", |r| said(r, "pitch"));
    drop(crowd);
}

#[test]
fn replies_carry_the_cores_effect_and_refusal() {
    let (server, tokens) = start(|_| {});
    let addr = server.addr.to_string();
    let mut instructor = Remote::connect(&addr, &token(&tokens, "instructor")).expect("attaches");
    let mut ada = Remote::connect(&addr, &token(&tokens, "trainee ada")).expect("attaches");
    // The station's rule, as the core words it (and a way to take control that exists).
    instructor.run_line("step pitch 0.1");
    until(&mut instructor, "the refusal", |r| said(r, "the trainee has control; take it first (the control key"));
    // A jump in time, told as the core's effect: the remote console follows it.
    std::thread::sleep(Duration::from_millis(300));
    instructor.toggle_control();
    until(&mut instructor, "control", |r| said(r, "taken control"));
    instructor.run_line("reset");
    until(&mut instructor, "the reset", |r| said(r, "reset"));
    assert!(instructor.take_effects().contains(&Effect::Jump), "a reset is a jump");
    // A line past the one limit is refused on the console, the link kept.
    ada.run_line(&format!("note {}", "x".repeat(tvc_core::MAX_LINE)));
    assert!(said(&ada, "a line longer than 1000 characters"), "{:?}", ada.messages());
    ada.run_line("ack");
    until(&mut ada, "the link still answers", |r| said(r, "instructor has control"));
    // On the wire: the refusal's kind.
    runtime().block_on(async {
        let mut ws = connect(request(&format!("ws://{addr}"))).await.expect("connects");
        let hello = ClientMsg::Hello { protocol: PROTOCOL, token: token(&tokens, "observer") };
        ws.send(encode(&hello, Framing::Json).expect("encodes")).await.expect("hello");
        let cmd = ClientMsg::Command { seq: 7, line: "step pitch 1".into() };
        ws.send(encode(&cmd, Framing::Json).expect("encodes")).await.expect("command");
        let deadline = Instant::now() + Duration::from_secs(5);
        loop {
            assert!(Instant::now() < deadline, "no reply");
            let m = tokio::time::timeout(Duration::from_secs(5), ws.next()).await.expect("in time");
            if let Some(Ok(m)) = m
                && let Some(Ok((ServerMsg::Reply { seq: 7, reply }, _))) = decode::<ServerMsg>(&m)
            {
                assert!(
                    matches!(reply, Reply::Refused { why: Why::Station(tvc_core::Refusal::Observer), .. }),
                    "{reply:?}"
                );
                break;
            }
        }
    });
}
