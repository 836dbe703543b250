//! A class on one server, measured: `tvc serve` with 8 trainee sessions at 1× in a child
//! process, and in this one the consoles a class has (8 trainees, an instructor following
//! each session in turn for 10 s with the class view, an observer), all on 127.0.0.1.
//!
//! First the server runs with no console attached (its sessions' own stepping, pacing and
//! recording), then with all ten. It reports each session's pace (simulated over wall
//! seconds), the server's CPU without and with consoles (the difference is what serving
//! costs), command → reply times, frames and bytes a second per console, resyncs, and the
//! server's memory over time (a soak: `--seconds 3600`).
//!
//! ```text
//! cargo build --release -p tvc-tui
//! cargo bench -p tvc-net --bench class -- --seconds 600 --baseline 120
//! ```
//!
//! Every loop is bounded by the seconds asked; the server quits by itself after them.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::{Child, Command as Process, Stdio};
use std::time::{Duration, Instant};

use tvc_core::SessionView;
use tvc_net::{Remote, Tokens};

struct Args {
    seconds: f64,
    baseline: f64,
    sessions: usize,
    server: PathBuf,
    sample_every: f64,
}

fn args() -> Args {
    let mut a = Args {
        seconds: 60.0,
        baseline: 30.0,
        sessions: 8,
        server: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/release/tvc"),
        sample_every: 60.0,
    };
    let v: Vec<String> = std::env::args().collect();
    let mut i = 1;
    while i < v.len() {
        let next = v.get(i + 1).cloned().unwrap_or_default();
        match v[i].as_str() {
            "--seconds" => a.seconds = next.parse().unwrap_or(a.seconds),
            "--baseline" => a.baseline = next.parse().unwrap_or(a.baseline),
            "--sessions" => a.sessions = next.parse().unwrap_or(a.sessions),
            "--server" => a.server = PathBuf::from(next),
            "--sample-every" => a.sample_every = next.parse().unwrap_or(a.sample_every),
            // cargo bench passes --bench; nothing else is ours.
            _ => {
                i += 1;
                continue;
            }
        }
        i += 2;
    }
    a
}

/// User + system CPU seconds of a process, from /proc.
fn cpu_seconds(pid: u32) -> f64 {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else { return 0.0 };
    let Some((_, rest)) = stat.rsplit_once(')') else { return 0.0 };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

/// Resident memory of a process, MB.
fn rss_mb(pid: u32) -> f64 {
    let Ok(status) = std::fs::read_to_string(format!("/proc/{pid}/status")) else { return 0.0 };
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|kb| kb.parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

struct Server {
    child: Child,
    addr: String,
    _dir: PathBuf,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn start(a: &Args, names: &[String], tokens: &Tokens) -> Server {
    let dir = std::env::temp_dir().join(format!("tvc-class-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let mut toml = String::new();
    for (seat, token) in tokens.listing() {
        match seat.strip_prefix("trainee ") {
            Some(_) => {}
            None => toml.push_str(&format!("{seat} = \"{token}\"\n")),
        }
    }
    toml.push_str("[trainees]\n");
    for (seat, token) in tokens.listing() {
        if let Some(name) = seat.strip_prefix("trainee ") {
            toml.push_str(&format!("{name} = \"{token}\"\n"));
        }
    }
    let token_file = dir.join("tokens.toml");
    std::fs::write(&token_file, toml).expect("tokens written");
    let port = std::net::TcpListener::bind("127.0.0.1:0").expect("loopback").local_addr().expect("addr").port();
    let addr = format!("127.0.0.1:{port}");
    let mut cmd = Process::new(&a.server);
    cmd.args(["serve", "--config", "flight", "--listen", &addr, "--tokens"])
        .arg(&token_file)
        .arg("--record-dir")
        .arg(dir.join("served"))
        .args(["--quit-after", &format!("{}", a.seconds + a.baseline + 30.0)])
        .stdout(Stdio::null())
        .stderr(Stdio::inherit());
    for n in names {
        cmd.args(["--trainee", n]);
    }
    let child =
        cmd.spawn().unwrap_or_else(|e| panic!("{}: {e} (cargo build --release -p tvc-tui first)", a.server.display()));
    let end = Instant::now() + Duration::from_secs(10);
    while std::net::TcpStream::connect(&addr).is_err() {
        assert!(Instant::now() < end, "the server did not listen within 10 s");
        std::thread::sleep(Duration::from_millis(50));
    }
    Server { child, addr, _dir: dir }
}

fn main() {
    let a = args();
    let names: Vec<String> = (1..=a.sessions).map(|i| format!("t{i}")).collect();
    let tokens = Tokens::generate(&names).expect("random tokens");
    let server = start(&a, &names, &tokens);
    let pid = server.child.id();
    let token = |label: &str| tokens.listing().into_iter().find(|(l, _)| l == label).map(|(_, t)| t).expect("seat");
    let mut out = String::new();
    let mut say = |line: String| {
        println!("{line}");
        let _ = std::io::stdout().flush();
        out.push_str(&line);
        out.push('\n');
    };

    // The sessions alone.
    std::thread::sleep(Duration::from_secs(2));
    let (c0, w0) = (cpu_seconds(pid), Instant::now());
    std::thread::sleep(Duration::from_secs_f64(a.baseline));
    let baseline_cpu = (cpu_seconds(pid) - c0) / w0.elapsed().as_secs_f64();
    say(format!(
        "server alone: {} sessions, {:.1} % of one core over {:.0} s, {:.1} MB resident",
        a.sessions,
        100.0 * baseline_cpu,
        a.baseline,
        rss_mb(pid)
    ));

    // The class attached.
    let mut trainees: Vec<Remote> = names
        .iter()
        .map(|n| Remote::connect(&server.addr, &token(&format!("trainee {n}"))).expect("a trainee attaches"))
        .collect();
    let mut instructor = Remote::connect(&server.addr, &token("instructor")).expect("the instructor attaches");
    let mut observer = Remote::connect(&server.addr, &token("observer")).expect("the observer attaches");
    for t in &mut trainees {
        t.run_line("sine pitch 1 0.5");
    }
    std::thread::sleep(Duration::from_millis(500));
    let poll_all = |trainees: &mut [Remote], instructor: &mut Remote, observer: &mut Remote| {
        for t in trainees.iter_mut() {
            t.poll();
        }
        instructor.poll();
        observer.poll();
    };
    poll_all(&mut trainees, &mut instructor, &mut observer);
    let start_times: Vec<f64> = trainees.iter().map(|t| t.board().time).collect();
    let start_stats: Vec<_> =
        trainees.iter().map(Remote::stats).chain([instructor.stats(), observer.stats()]).collect();
    for t in &mut trainees {
        t.take_reply_times();
    }
    let (c1, w1) = (cpu_seconds(pid), Instant::now());
    let mut next_command = 1.0;
    let mut next_select = 10.0;
    let mut next_sample = a.sample_every;
    let mut selected = 0;
    let mut flip = false;
    let mut memory = vec![(0.0, rss_mb(pid))];
    while w1.elapsed().as_secs_f64() < a.seconds {
        let t = w1.elapsed().as_secs_f64();
        if t >= next_command {
            flip = !flip;
            for r in &mut trainees {
                r.run_line(if flip { "step yaw 0.2" } else { "step yaw -0.2" });
            }
            next_command += 1.0;
        }
        if t >= next_select {
            selected = (selected + 1) % a.sessions;
            instructor.select(selected);
            next_select += 10.0;
        }
        if t >= next_sample {
            let m = rss_mb(pid);
            memory.push((t, m));
            say(format!(
                "  {t:7.0} s: server {m:.1} MB, {:.1} % of a core so far",
                100.0 * (cpu_seconds(pid) - c1) / t
            ));
            next_sample += a.sample_every;
        }
        poll_all(&mut trainees, &mut instructor, &mut observer);
        std::thread::sleep(Duration::from_millis(10));
    }
    poll_all(&mut trainees, &mut instructor, &mut observer);
    let wall = w1.elapsed().as_secs_f64();
    let served_cpu = (cpu_seconds(pid) - c1) / wall;
    memory.push((wall, rss_mb(pid)));

    let paces: Vec<f64> = trainees.iter().zip(&start_times).map(|(r, t0)| (r.board().time - t0) / wall).collect();
    let mut replies: Vec<f64> = trainees.iter_mut().flat_map(Remote::take_reply_times).collect();
    replies.sort_by(f64::total_cmp);
    let end_stats: Vec<_> = trainees.iter().map(Remote::stats).chain([instructor.stats(), observer.stats()]).collect();
    let per_client: Vec<(f64, f64, u64)> = start_stats
        .iter()
        .zip(&end_stats)
        .map(|(s, e)| ((e.frames - s.frames) as f64 / wall, (e.bytes - s.bytes) as f64 / wall, e.resyncs - s.resyncs))
        .collect();
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let fps: Vec<f64> = per_client.iter().map(|c| c.0).collect();
    let bps: Vec<f64> = per_client.iter().map(|c| c.1).collect();
    let trainee_resyncs: u64 = per_client[..a.sessions].iter().map(|c| c.2).sum();
    let instructor_resyncs = per_client[a.sessions].2;
    let mem: Vec<f64> = memory.iter().map(|m| m.1).collect();
    say(String::new());
    say(format!("| {} sessions at 1×, 10 consoles, {wall:.0} s on 127.0.0.1 | measured | asked |", a.sessions));
    say("|---|---|---|".into());
    say(format!("| pace, simulated/wall (slowest session) | {:.4} | ≥ 0.999 |", min(&paces)));
    say(format!("| server CPU, sessions alone | {:.1} % of one core | |", 100.0 * baseline_cpu));
    say(format!("| server CPU, with the consoles | {:.1} % of one core | |", 100.0 * served_cpu));
    say(format!(
        "| serving the consoles (the difference) | {:.1} % of one core | ≤ 25 % |",
        100.0 * (served_cpu - baseline_cpu)
    ));
    say(format!(
        "| command → reply, p50 / p99 / max ({} commands) | {:.2} / {:.2} / {:.2} ms | p99 ≤ 20 ms |",
        replies.len(),
        1e3 * percentile(&replies, 0.5),
        1e3 * percentile(&replies, 0.99),
        1e3 * replies.last().copied().unwrap_or(f64::NAN)
    ));
    say(format!("| frames a second per console, min / max | {:.1} / {:.1} | ≥ 30 |", min(&fps), max(&fps)));
    say(format!(
        "| bytes a second per console, min / max | {:.1} / {:.1} kB/s | ≤ 64 kB/s |",
        min(&bps) / 1e3,
        max(&bps) / 1e3
    ));
    say(format!(
        "| full-state resyncs after attaching: trainees / instructor (one per change of session) | {trainee_resyncs} / {instructor_resyncs} | |"
    ));
    say(format!(
        "| server memory, first / last / max sample | {:.1} / {:.1} / {:.1} MB | flat |",
        mem.first().copied().unwrap_or(0.0),
        mem.last().copied().unwrap_or(0.0),
        max(&mem)
    ));
    let file = std::env::temp_dir().join("tvc-class-bench.md");
    if std::fs::write(&file, &out).is_ok() {
        println!("\n(also in {})", file.display());
    }
}
