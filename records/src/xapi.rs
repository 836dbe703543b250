//! xAPI 1.0.3 statements of the records, for a learning record store: per run, `initialized`
//! and `terminated` of the session, one `attempted` per attempt cut short, and the graded
//! attempt's `passed` or `failed` with its result (success, score, duration) and the
//! criteria as extensions. A demonstration is `experienced`: never a grade. Sending them is
//! a POST of the array to `URL/statements` with the version header and basic auth.

use serde_json::{Value, json};
use sha2::{Digest, Sha256};

use crate::record::{Kind, RunRecord, Status};

/// The IRIs this simulator's activities, extensions and accounts live under.
pub const IRI: &str = "https://tvc-console.example.invalid/xapi";

fn verb(name: &str) -> Value {
    let id = match name {
        "initialized" | "terminated" | "passed" | "failed" | "attempted" | "experienced" => {
            format!("http://adlnet.gov/expapi/verbs/{name}")
        }
        other => format!("{IRI}/verbs/{other}"),
    };
    json!({ "id": id, "display": { "en-US": name } })
}

/// A UUID (version 5 layout) derived from `parts`: the same run gives the same statement
/// ids, so a store that receives them twice keeps one.
fn uuid(parts: &[&str]) -> String {
    let mut h = Sha256::new();
    for p in parts {
        h.update(p.as_bytes());
        h.update([0]);
    }
    let mut b: [u8; 16] = h.finalize()[..16].try_into().unwrap_or([0; 16]);
    b[6] = (b[6] & 0x0f) | 0x50;
    b[8] = (b[8] & 0x3f) | 0x80;
    let x = crate::record::hex(&b);
    format!("{}-{}-{}-{}-{}", &x[0..8], &x[8..12], &x[12..16], &x[16..20], &x[20..32])
}

/// An ISO 8601 duration of `s` seconds, to the centisecond (`PT83.25S`).
#[must_use]
pub fn duration(s: f64) -> String {
    let s = if s.is_finite() { s.max(0.0) } else { 0.0 };
    format!("PT{:.2}S", (s * 100.0).round() / 100.0)
}

fn slug(text: &str) -> String {
    let s: String =
        text.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect();
    s.split('-').filter(|p| !p.is_empty()).collect::<Vec<_>>().join("-")
}

/// The xAPI statements of one run, oldest first.
#[must_use]
pub fn statements(r: &RunRecord, homepage: &str) -> Vec<Value> {
    let actor = json!({
        "objectType": "Agent",
        "name": r.trainee,
        "account": { "homePage": homepage, "name": r.trainee },
    });
    let object = json!({
        "objectType": "Activity",
        "id": format!("{IRI}/lessons/{}", slug(&r.lesson)),
        "definition": {
            "name": { "en-US": r.lesson },
            "type": "http://adlnet.gov/expapi/activities/simulation",
            "extensions": { format!("{IRI}/extensions/lesson-sha256"): r.lesson_hash },
        },
    });
    let context = json!({
        "registration": uuid(&[&r.id]),
        "platform": "tvc-console",
        "extensions": {
            format!("{IRI}/extensions/run"): r.id,
            format!("{IRI}/extensions/route"): r.route.name(),
            format!("{IRI}/extensions/official"): r.official,
        },
    });
    let at = |seconds: f64| -> String {
        time::OffsetDateTime::parse(&r.started, &time::format_description::well_known::Rfc3339)
            .ok()
            .and_then(|t| t.checked_add(time::Duration::seconds_f64(seconds)))
            .and_then(|t| t.format(&time::format_description::well_known::Rfc3339).ok())
            .unwrap_or_else(|| r.started.clone())
    };
    let statement = |name: &str, result: Option<Value>, seconds: f64| {
        let mut s = json!({
            "id": uuid(&[&r.id, name, &format!("{seconds}")]),
            "actor": actor,
            "verb": verb(name),
            "object": object,
            "context": context,
            "timestamp": at(seconds),
            "version": "1.0.3",
        });
        if let Some(result) = result {
            s["result"] = result;
        }
        s
    };
    let mut out = vec![statement("initialized", None, 0.0)];
    let cut = r.attempts.len().saturating_sub(1);
    for a in r.attempts.iter().take(cut) {
        let result = json!({
            "success": a.passed.unwrap_or(false),
            "duration": duration(a.to_s - a.from_s),
            "extensions": { format!("{IRI}/extensions/attempt"): a.number, format!("{IRI}/extensions/ended-by"): a.ended_by },
        });
        out.push(statement("attempted", Some(result), a.to_s - a.from_s));
    }
    if r.status == Status::Finished {
        let graded = r.graded();
        let criteria: Vec<Value> = graded
            .map(|a| {
                a.criteria
                    .iter()
                    .map(|c| {
                        json!({ "goal": c.goal, "verdict": c.verdict, "measured": c.measured,
                                "figure": c.figure, "tolerance": c.tolerance, "unit": c.unit })
                    })
                    .collect()
            })
            .unwrap_or_default();
        let met = graded.map_or(0, |a| a.criteria.iter().filter(|c| c.verdict == "PASS" || c.verdict == "n/a").count());
        let total = graded.map_or(0, |a| a.criteria.len());
        let scaled = if total == 0 { 0.0 } else { met as f64 / total as f64 };
        let result = json!({
            "success": r.passed == Some(true),
            "completion": true,
            "score": { "scaled": scaled, "raw": met, "min": 0, "max": total },
            "duration": duration(r.wall_s),
            "extensions": {
                format!("{IRI}/extensions/criteria"): criteria,
                format!("{IRI}/extensions/graded-attempt"): r.graded_attempt,
                format!("{IRI}/extensions/simulated-seconds"): r.sim_s,
            },
        });
        let name = match (r.kind, r.passed) {
            (Kind::Demonstration, _) => "experienced",
            (_, Some(true)) => "passed",
            _ => "failed",
        };
        out.push(statement(name, Some(result), r.wall_s));
        out.push(statement("terminated", Some(json!({ "duration": duration(r.wall_s) })), r.wall_s));
    }
    out
}

/// POST `statements` to the learning record store at `url` (`…/xapi`, the statements
/// resource under it) with basic auth `user:password`. Returns the store's HTTP status.
///
/// # Errors
/// The store cannot be reached, or answers other than 200 or 204.
pub fn send(url: &str, auth: Option<(&str, &str)>, statements: &[Value]) -> Result<u16, String> {
    use base64::Engine as _;
    let endpoint = format!("{}/statements", url.trim_end_matches('/'));
    let tls = ureq::tls::TlsConfig::builder().unversioned_rustls_crypto_provider(tvc_net::tls::provider()).build();
    let agent: ureq::Agent = ureq::Agent::config_builder()
        .tls_config(tls)
        .timeout_global(Some(std::time::Duration::from_secs(30)))
        .http_status_as_error(false)
        .build()
        .into();
    let body = serde_json::to_vec(statements).map_err(|e| e.to_string())?;
    let mut request =
        agent.post(&endpoint).header("X-Experience-API-Version", "1.0.3").header("Content-Type", "application/json");
    if let Some((user, password)) = auth {
        let token = base64::engine::general_purpose::STANDARD.encode(format!("{user}:{password}"));
        request = request.header("Authorization", &format!("Basic {token}"));
    }
    let response = request.send(&body[..]).map_err(|e| format!("{endpoint}: {e}"))?;
    let status = response.status().as_u16();
    if status == 200 || status == 204 { Ok(status) } else { Err(format!("{endpoint}: the store answered {status}")) }
}
