//! The training records through the programs: a run from each route (`tvc run`, the
//! console's own path, a served session) recorded with its figures; a station killed
//! outright leaves the store whole and its runs unfinished; `verify` names an edited file
//! and an edited record; the statements reach a learning record store on 127.0.0.1; a
//! served class is handed its next lessons by a curriculum.

use std::io::{BufRead as _, Read as _, Write as _};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use tvc_records::{Filter, Status, Store};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tvc-records-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn tvc(store: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tvc"));
    c.env("TVC_RECORDS", store);
    c
}

/// The consoles' opening arguments as a command line gives them.
fn opening(args: Vec<std::ffi::OsString>) -> tvc_faces::args::OpenArgs {
    use clap::Parser as _;
    #[derive(clap::Parser)]
    struct Cli {
        #[command(flatten)]
        open: tvc_faces::args::OpenArgs,
    }
    Cli::parse_from(args).open
}

fn text(out: &std::process::Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr))
}

/// A lesson of 0.4 s that a station runs to its end well inside a test: hold the nozzle
/// within 0.23° all along (nothing commands it, so it holds).
fn short_lesson(dir: &Path) -> PathBuf {
    let file = dir.join("lesson-short-hold.toml");
    std::fs::write(
        &file,
        r#"name = "short hold"
description = "flight, FLCU, nothing commanded"
params = "flight"
controller = "flcu"
duration = 0.4

[lesson]
title = "Short hold"
objectives = ["Keep the nozzle still"]

[[lesson.criteria]]
kind = "hold"
during = "always"
limit = 0.23
"#,
    )
    .expect("lesson");
    file
}

#[test]
fn tvc_run_of_a_lesson_is_recorded_with_its_reaction_times() {
    let dir = temp("run");
    let store = dir.join("records.sqlite");
    let lesson = root().join("assets/scenarios/lesson-both-pumps-fail.toml");
    let out = tvc(&store).arg("run").arg(&lesson).args(["--trainee", "ada"]).output().expect("runs");
    assert!(out.status.success(), "{}", text(&out));
    let s = Store::open(store.to_str().expect("utf-8")).expect("opens");
    let runs = s.list(&Filter::default()).expect("lists");
    assert_eq!(runs.len(), 1);
    let r = s.load(&runs[0].id).expect("loads");
    assert_eq!(
        (r.trainee.as_str(), r.route, r.status, r.passed, r.official),
        ("ada", tvc_records::Route::Run, Status::Finished, Some(true), false)
    );
    // The model answer acknowledges each pump alarm 1.5 s after it and picks the GHU 3 s
    // after supply-low (the lesson's file).
    let reactions: Vec<f64> = r.graded().expect("graded").cues.iter().filter_map(|c| c.reaction_s).collect();
    assert_eq!(reactions.len(), 3, "{reactions:?}");
    for (t, want) in reactions.iter().zip([1.5, 1.5, 3.0]) {
        assert!((t - want).abs() < 1e-3, "{reactions:?}");
    }
    // The trainee's table shows the run.
    let out = tvc(&store).args(["records", "trainee", "ada"]).output().expect("trainee");
    let t = text(&out);
    assert!(
        out.status.success() && t.contains("## Both pumps fail: 1 of 1 passed") && t.contains("1.50, 1.50, 3.00"),
        "{t}"
    );
}

#[test]
fn the_consoles_path_records_a_lesson_begun_then_graded() {
    let dir = temp("console");
    let store = dir.join("records.sqlite");
    let lesson = short_lesson(&dir);
    let open = opening(vec![
        "tvc".into(),
        lesson.clone().into(),
        "--trainee".into(),
        "grace".into(),
        "--records".into(),
        store.clone().into(),
    ]);
    let (mut session, _) = open.open("flight").expect("opens");
    session.set_debrief_dir(&dir);
    open.keep_records(&mut session).expect("the store opens");
    let clock = tvc_faces::clock::ManualClock::default();
    let records =
        || Store::open(store.to_str().expect("utf-8")).expect("reads").list(&Filter::default()).expect("lists");
    // Begun on the briefing: in the store, unfinished.
    let mut tries = 0;
    while records().is_empty() && tries < 200 {
        std::thread::sleep(Duration::from_millis(10));
        tries += 1;
    }
    assert_eq!(records()[0].status, Status::Unfinished);
    session.execute(tvc_core::Command::Start).expect("starts");
    for _ in 0..100 {
        clock.advance(0.05);
        session.tick(&clock, 0.02);
    }
    assert!(session.lesson_outcome().is_some(), "the lesson ended: {:?}", session.messages());
    drop(session); // the console's way out: the journal flushes
    let runs = records();
    assert_eq!(
        (runs.len(), runs[0].status, runs[0].passed, runs[0].route),
        (1, Status::Finished, Some(true), tvc_records::Route::Console)
    );
    let r = Store::open(store.to_str().expect("utf-8")).expect("reads").load(&runs[0].id).expect("loads");
    assert!(r.files.iter().any(|f| f.role == "debrief" && f.sha256.is_some()), "{:?}", r.files);
    let c = &r.graded().expect("graded").criteria[0];
    assert_eq!((c.verdict.as_str(), c.tolerance, c.unit.as_str()), ("PASS", Some(0.23), "deg"));
    // The figure is the peak the measured words give (the FLCU settling at the start).
    assert!(c.figure.is_some_and(|p| c.measured.starts_with(&format!("peak {p:.3}°"))), "{c:?}");
}

#[test]
fn a_served_class_of_eight_is_recorded_signed_and_verify_names_what_was_edited() {
    let dir = temp("served");
    let store = dir.join("records.sqlite");
    let lesson = short_lesson(&dir);
    // Eight trainees, ada and grace among them, each with a token of the test's own.
    let names = ["ada", "grace", "t2", "t3", "t4", "t5", "t6", "t7"];
    let token_of = |n: &str| format!("{n}-secret-00000000000001");
    let mut listing =
        "instructor = \"i-secret-000000000001\"\nobserver = \"o-secret-000000000001\"\n[trainees]\n".to_string();
    for n in names {
        listing.push_str(&format!("{n} = \"{}\"\n", token_of(n)));
    }
    let tokens = dir.join("tokens.toml");
    std::fs::write(&tokens, listing).expect("tokens");
    let port = std::net::TcpListener::bind("127.0.0.1:0").expect("a free port").local_addr().expect("addr").port();
    let addr = format!("127.0.0.1:{port}");
    let child = tvc(&store)
        .arg("serve")
        .args(names.iter().flat_map(|n| ["--trainee", n]))
        .args(["--listen", &addr, "--quit-after", "5"])
        .arg("--tokens")
        .arg(&tokens)
        .arg("--record-dir")
        .arg(dir.join("served"))
        .arg("--lesson")
        .arg(&lesson)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("serves");
    // Each trainee starts the lesson from its briefing, from a console on 127.0.0.1.
    for token in names.map(token_of) {
        let deadline = Instant::now() + Duration::from_secs(10);
        let mut remote = loop {
            match tvc_net::Remote::connect(&addr, &token) {
                Ok(r) => break r,
                Err(e) if Instant::now() > deadline => panic!("no station at {addr}: {e}"),
                Err(_) => std::thread::sleep(Duration::from_millis(50)),
            }
        };
        remote.run_line("start");
        std::thread::sleep(Duration::from_millis(200));
        remote.poll();
    }
    let out = child.wait_with_output().expect("the station ends");
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("ada: recorded as run "), "{}", text(&out));
    let s = Store::open(store.to_str().expect("utf-8")).expect("opens");
    let runs = s.list(&Filter::default()).expect("lists");
    assert_eq!(runs.len(), 8, "{runs:?}");
    for r in &runs {
        assert_eq!(
            (r.status, r.passed, r.official, r.route),
            (Status::Finished, Some(true), true, tvc_records::Route::Served)
        );
    }
    let out = tvc(&store).args(["records", "verify"]).output().expect("verify");
    assert!(out.status.success() && text(&out).contains("8 of 8 record(s) verify"), "{}", text(&out));
    // A file edited after the station signed: named.
    let ada = s.load(&runs.iter().find(|r| r.trainee == "ada").expect("ada").id).expect("loads");
    let saved = ada.files.iter().find(|f| f.role == "saved").expect("the saved run");
    let mut f = std::fs::OpenOptions::new().append(true).open(&saved.path).expect("opens");
    writeln!(f, "# edited").expect("edits");
    // And a record edited in the store: grace's criterion turned.
    let grace = runs.iter().find(|r| r.trainee == "grace").expect("grace").id.clone();
    s.execute_raw(&format!("UPDATE criteria SET measured = 'peak 0.001°' WHERE run_id = '{grace}'")).expect("edits");
    let out = tvc(&store).args(["records", "verify"]).output().expect("verify");
    let t = text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    assert!(
        t.contains(&format!("FAILED  {} (official): saved {}: edited since it was recorded", ada.id, saved.path)),
        "{t}"
    );
    assert!(t.contains(&format!("FAILED  {grace} (official): the record was edited")), "{t}");
}

#[test]
fn forgetting_a_trainee_removes_their_runs_and_their_files_only() {
    let dir = temp("forget");
    let store = dir.join("records.sqlite");
    let lesson = root().join("assets/scenarios/lesson-both-pumps-fail.toml");
    let csv = dir.join("ada.csv");
    let out = tvc(&store).arg("run").arg(&lesson).args(["--trainee", "ada", "--csv"]).arg(&csv).output().expect("runs");
    assert!(out.status.success(), "{}", text(&out));
    assert!(tvc(&store).arg("run").arg(&lesson).args(["--trainee", "grace"]).output().expect("runs").status.success());
    // Nothing goes without --yes.
    let out = tvc(&store).args(["records", "forget", "ada"]).output().expect("forget");
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out).contains("ada has 1 run(s) in") && text(&out).contains("--yes"), "{}", text(&out));
    let out = tvc(&store).args(["records", "forget", "ada", "--yes"]).output().expect("forget");
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("ada: 1 run(s) forgotten, 1 of 1 file(s) removed"), "{}", text(&out));
    // Her recording is gone; the lesson she ran is not hers, and stays; grace's run stays.
    assert!(!csv.exists());
    assert!(lesson.is_file());
    let s = Store::open(store.to_str().expect("utf-8")).expect("opens");
    assert_eq!(s.trainees().expect("lists"), vec!["grace".to_string()]);
}

#[test]
fn a_station_killed_outright_leaves_the_store_whole_and_its_runs_unfinished() {
    let dir = temp("killed");
    let store = dir.join("records.sqlite");
    let lesson = root().join("assets/scenarios/lesson-both-pumps-fail.toml");
    let mut child = tvc(&store)
        .args(["serve", "--listen", "127.0.0.1:0", "--quit-after", "30", "--record-dir"])
        .arg(dir.join("served"))
        .args((0..8).flat_map(|k| ["--trainee".to_string(), format!("t{k}")]))
        .arg(&lesson)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("serves");
    // Wait for the station to say it serves (its runs are begun in the store before).
    let mut lines = std::io::BufReader::new(child.stdout.take().expect("stdout")).lines();
    let deadline = Instant::now() + Duration::from_secs(20);
    while Instant::now() < deadline {
        match lines.next() {
            Some(Ok(l)) if l.starts_with("tvc serve: ") => break,
            Some(Ok(_)) => {}
            _ => break,
        }
    }
    std::thread::sleep(Duration::from_millis(300));
    child.kill().expect("SIGKILL");
    let _ = child.wait();
    let s = Store::open(store.to_str().expect("utf-8")).expect("opens after the kill");
    assert_eq!(s.integrity().expect("checks"), "ok");
    let runs = s.list(&Filter::default()).expect("lists");
    assert_eq!(runs.len(), 8, "{runs:?}");
    assert!(runs.iter().all(|r| r.status == Status::Unfinished && r.passed.is_none() && !r.official), "{runs:?}");
    let out = tvc(&store).args(["records", "list"]).output().expect("list");
    assert_eq!(text(&out).matches("| unfinished |").count(), 8, "{}", text(&out));
}

/// A learning record store on 127.0.0.1 that takes one POST and answers 200.
fn receiver() -> (String, std::thread::JoinHandle<(String, String)>) {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("binds");
    let url = format!("http://{}/xapi", listener.local_addr().expect("addr"));
    let handle = std::thread::spawn(move || {
        listener.set_nonblocking(false).expect("blocking");
        let (mut conn, _) = listener.accept().expect("a client");
        conn.set_read_timeout(Some(Duration::from_secs(20))).expect("timeout");
        let mut reader = std::io::BufReader::new(conn.try_clone().expect("clone"));
        let mut head = String::new();
        loop {
            let mut line = String::new();
            if reader.read_line(&mut line).expect("reads") == 0 || line == "\r\n" {
                break;
            }
            head.push_str(&line);
        }
        let length: usize = head
            .lines()
            .find_map(|l| {
                l.to_ascii_lowercase().strip_prefix("content-length:").map(|v| v.trim().parse().expect("a length"))
            })
            .expect("a content length");
        let mut body = vec![0; length];
        reader.read_exact(&mut body).expect("the body");
        conn.write_all(
            b"HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: 2\r\nConnection: close\r\n\r\n[]",
        )
        .expect("answers");
        (head, String::from_utf8(body).expect("utf-8"))
    });
    (url, handle)
}

#[test]
fn the_statements_reach_a_learning_record_store_with_basic_auth() {
    let dir = temp("lrs");
    let store = dir.join("records.sqlite");
    let lesson = root().join("assets/scenarios/lesson-both-pumps-fail.toml");
    assert!(tvc(&store).arg("run").arg(&lesson).args(["--trainee", "ada"]).output().expect("runs").status.success());
    let (url, got) = receiver();
    let out = tvc(&store)
        .args(["records", "export", "--xapi", "--lrs", &url, "--lrs-user", "station"])
        .env("TVC_LRS_PASSWORD", "s3cret")
        .output()
        .expect("exports");
    assert!(out.status.success(), "{}", text(&out));
    let (head, body) = got.join().expect("the receiver");
    assert!(head.starts_with("POST /xapi/statements HTTP/1.1"), "{head}");
    // base64("station:s3cret")
    assert!(head.contains("Basic c3RhdGlvbjpzM2NyZXQ="), "{head}");
    assert!(head.to_ascii_lowercase().contains("x-experience-api-version: 1.0.3"), "{head}");
    let statements: Vec<serde_json::Value> = serde_json::from_str(&body).expect("a JSON array");
    let verbs: Vec<&str> = statements.iter().map(|s| s["verb"]["display"]["en-US"].as_str().expect("a verb")).collect();
    assert_eq!(verbs, ["initialized", "passed", "terminated"]);
    let passed = &statements[1];
    assert_eq!(passed["result"]["success"], true);
    assert_eq!(passed["result"]["score"]["scaled"], 1.0);
    assert_eq!(passed["actor"]["account"]["name"], "ada");
    assert!(text(&out).contains("3 statements of 1 runs sent to"), "{}", text(&out));
}

#[test]
fn a_curriculum_hands_each_trainee_their_next_lesson() {
    let dir = temp("curriculum");
    let store = dir.join("records.sqlite");
    let first = short_lesson(&dir);
    let course = dir.join("course.toml");
    std::fs::write(
        &course,
        format!(
            "title = \"course\"\n\n[[lessons]]\nid = \"short\"\nfile = \"{}\"\n\n[[lessons]]\nid = \"both-pumps\"\nfile = \"{}\"\nrequires = [\"short\"]\n\n[[qualifications]]\nname = \"basics\"\nlessons = [\"short\"]\nwithin_days = 90\n",
            first.display(),
            root().join("assets/scenarios/lesson-both-pumps-fail.toml").display()
        ),
    )
    .expect("course");
    // ada passed the first lesson already; grace has not.
    let out = tvc(&store).arg("run").arg(&first).args(["--trainee", "ada"]).output().expect("runs");
    assert!(out.status.success(), "{}", text(&out));
    let out = tvc(&store).args(["records", "qualify", "--curriculum"]).arg(&course).output().expect("qualify");
    let t = text(&out);
    assert!(t.contains("| ada | both-pumps | qualified until "), "{t}");
    let out = tvc(&store)
        .args(["serve", "--trainee", "ada", "--trainee", "grace", "--listen", "127.0.0.1:0", "--quit-after", "0.3"])
        .arg("--record-dir")
        .arg(dir.join("served"))
        .arg("--curriculum")
        .arg(&course)
        .output()
        .expect("serves");
    assert!(out.status.success(), "{}", text(&out));
    let s = Store::open(store.to_str().expect("utf-8")).expect("opens");
    let lesson_of = |t: &str| {
        s.list(&Filter { trainee: Some(t.into()), ..Filter::default() })
            .expect("lists")
            .iter()
            .find(|r| r.route == tvc_records::Route::Served)
            .map(|r| r.lesson.clone())
    };
    assert_eq!(lesson_of("ada").as_deref(), Some("Both pumps fail"));
    assert_eq!(lesson_of("grace").as_deref(), Some("Short hold"));
    // The standing the class view shows, said at start too.
    let t = text(&out);
    assert!(t.contains("ada: Both pumps fail · curriculum: 1 of 2 passed · qualified: basics"), "{t}");
    assert!(t.contains("grace: Short hold · curriculum: 0 of 2 passed"), "{t}");
}

#[test]
fn a_briefing_says_an_unmet_prerequisite_and_an_instructors_console_overrides_it() {
    let dir = temp("prerequisite");
    let store = dir.join("records.sqlite");
    let first = short_lesson(&dir);
    let both = root().join("assets/scenarios/lesson-both-pumps-fail.toml");
    let course = dir.join("course.toml");
    std::fs::write(
        &course,
        format!(
            "title = \"course\"\n\n[[lessons]]\nid = \"short\"\nfile = \"{}\"\n\n[[lessons]]\nid = \"both-pumps\"\nfile = \"{}\"\nrequires = [\"short\"]\n",
            first.display(),
            both.display()
        ),
    )
    .expect("course");
    let open = |extra: &[&str]| {
        let mut args: Vec<std::ffi::OsString> =
            vec!["tvc".into(), both.clone().into(), "--trainee".into(), "ada".into()];
        args.extend(["--records".into(), store.clone().into(), "--curriculum".into(), course.clone().into()]);
        args.extend(extra.iter().map(Into::into));
        let open = opening(args);
        let (mut session, _) = open.open("flight").expect("opens");
        open.keep_records(&mut session).expect("the store opens");
        session.messages().iter().cloned().collect::<Vec<_>>().join("\n")
    };
    let said = open(&[]);
    assert!(
        said.contains("prerequisite not met for ada: short (curriculum course); an instructor may override it"),
        "{said}"
    );
    let s = Store::open(store.to_str().expect("utf-8")).expect("opens");
    assert!(s.overrides(Some("ada")).expect("reads").is_empty());
    // The instructor's console lets the lesson through, and the override is logged.
    let said = open(&["--instructor"]);
    assert!(said.contains("overridden by the instructor (logged in the records)"), "{said}");
    let o = s.overrides(Some("ada")).expect("reads");
    assert_eq!(
        (o.len(), o[0].lesson.as_str(), o[0].instructor.as_str()),
        (1, "Both pumps fail", "instructor's console")
    );
    // Overridden, the briefing no longer says it.
    let said = open(&[]);
    assert!(!said.contains("prerequisite not met"), "{said}");
}
