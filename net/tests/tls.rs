//! The station over TLS, on 127.0.0.1 only: a console that trusts the server's certificate
//! attaches and commands; one that trusts another certificate, or speaks plain WebSocket to
//! a TLS server, is refused with the reason. Every wait is bounded and ends by itself.

use crate::common;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use tvc_core::{Scenario, Session, SessionView};
use tvc_net::{Options, Remote, Running, ServeConfig, Tokens, serve};

/// A throwaway self-signed certificate for 127.0.0.1 and localhost, written as PEM files.
struct Certificate {
    dir: PathBuf,
    cert: PathBuf,
    key: PathBuf,
}

impl Certificate {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("tvc-tls-test-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        let made = rcgen::generate_simple_self_signed(vec!["127.0.0.1".to_string(), "localhost".to_string()])
            .expect("a certificate");
        let (cert, key) = (dir.join("cert.pem"), dir.join("key.pem"));
        std::fs::write(&cert, made.cert.pem()).expect("written");
        std::fs::write(&key, made.signing_key.serialize_pem()).expect("written");
        Self { dir, cert, key }
    }
}

impl Drop for Certificate {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn session() -> Session {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-pump-failure-at-40s.toml");
    let mut s = Session::from_scenario(&Scenario::load(&path).expect("a shipped lesson"));
    common::install(&mut s);
    s.set_auto_debrief(false);
    s
}

fn served(cert: &Certificate) -> (Running, Tokens) {
    let tokens = Tokens::generate(&["ada".to_string()]).expect("random");
    let mut config = ServeConfig::new(tokens.clone());
    config.listen = std::net::SocketAddr::from(([127, 0, 0, 1], 0));
    config.tls = Some(tvc_net::tls::server_config(&cert.cert, &cert.key).expect("the certificate loads"));
    let server = serve(vec![("ada".to_string(), session())], Arc::new(common::Monotonic::default()), config)
        .expect("binds loopback");
    (server, tokens)
}

fn token(tokens: &Tokens, label: &str) -> String {
    tokens.listing().into_iter().find(|(l, _)| l == label).map(|(_, t)| t).expect("a seat")
}

fn trusting(cert: &Certificate) -> Options {
    Options { tls_ca: Some(cert.cert.clone()), ..Options::default() }
}

#[test]
fn a_console_that_trusts_the_certificate_attaches_and_commands() {
    let cert = Certificate::new("good");
    let (server, tokens) = served(&cert);
    let addr = format!("wss://127.0.0.1:{}", server.addr.port());
    let mut trainee = Remote::connect_with(&addr, &token(&tokens, "trainee ada"), &trusting(&cert)).expect("attaches");
    assert!(trainee.link_line().contains("wss://127.0.0.1"), "{}", trainee.link_line());
    trainee.run_line("start");
    let end = Instant::now() + Duration::from_secs(5);
    while trainee.board().time < 0.2 {
        assert!(Instant::now() < end, "no time passed over TLS; messages {:?}", trainee.messages());
        trainee.poll();
        std::thread::sleep(Duration::from_millis(10));
    }
    assert_eq!(server.hosts()[0].clients(), 1);
    drop(trainee);
    drop(server.shutdown());
}

#[test]
fn a_certificate_the_console_does_not_trust_is_refused_with_the_reason() {
    let (cert, other) = (Certificate::new("server"), Certificate::new("other"));
    let (server, tokens) = served(&cert);
    let addr = format!("wss://127.0.0.1:{}", server.addr.port());
    let e = Remote::connect_with(&addr, &token(&tokens, "instructor"), &trusting(&other)).expect_err("refused");
    assert!(e.contains("TLS") && e.contains("certificate"), "{e}");
    assert_eq!(server.hosts()[0].clients(), 0, "an untrusted link reached the session");
    drop(server.shutdown());
}

#[test]
fn plain_websocket_to_a_tls_server_attaches_nothing() {
    let cert = Certificate::new("plain");
    let (server, tokens) = served(&cert);
    let addr = format!("127.0.0.1:{}", server.addr.port());
    let e = Remote::connect(&addr, &token(&tokens, "instructor")).expect_err("refused");
    assert!(!e.is_empty());
    assert_eq!(server.hosts()[0].clients(), 0);
    // And a CA named for a plain address is a mistake said at once.
    let e = Remote::connect_with(&addr, "t", &trusting(&cert)).expect_err("refused");
    assert!(e.contains("not a TLS address"), "{e}");
    drop(server.shutdown());
}
