//! What the network tests share: a seat's token, and a bounded wait on a console.

use std::time::{Duration, Instant};

use tvc_net::{Remote, Tokens};

/// The token of the seat `label` names (`instructor`, `observer`, `trainee ada`).
pub fn token(tokens: &Tokens, label: &str) -> String {
    tokens.listing().into_iter().find(|(l, _)| l == label).map(|(_, t)| t).expect("a seat")
}

/// Poll `r` until `done` holds, for at most five seconds.
pub fn until(r: &mut Remote, what: &str, done: impl Fn(&Remote) -> bool) {
    let end = Instant::now() + Duration::from_secs(5);
    loop {
        r.poll();
        if done(r) {
            return;
        }
        assert!(Instant::now() < end, "waited 5 s for {what}; messages {:?}", r.messages());
        std::thread::sleep(Duration::from_millis(10));
    }
}
