//! The station's network tests, one binary, on 127.0.0.1 only: the edge, a server and its
//! consoles in one process, and TLS; each module is one topic.

mod common;

mod edge;
mod loopback;
mod tls;
