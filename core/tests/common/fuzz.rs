//! Hostile inputs for the parsers and the command language, shared by the seeded property
//! test (`core/tests/fuzz.rs`) and the long run (`cargo run --release -p tvc-core --example
//! fuzz -- N`). Inputs come from a small seeded generator (xorshift), so a failure names its
//! seed and case and reproduces exactly.

use std::path::Path;

use tvc_core::Session;
use tvc_core::{ControllerKind, EngineConfig, Params, Scenario};

/// A seeded xorshift64* generator: enough for inputs, and the same on every machine.
pub(crate) struct Gen(u64);

impl Gen {
    /// A generator from a seed (any value).
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// The next 64 random bits.
    pub(crate) fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// A number below `n`.
    pub(crate) fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    /// One of `items`.
    pub(crate) fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[self.below(items.len())]
    }

    /// A number as a person or a hostile tester would type it.
    pub(crate) fn number(&mut self) -> String {
        match self.below(6) {
            0 => self
                .pick(&["nan", "NaN", "inf", "-inf", "1e-300", "1e308", "-0", "0", "1e-9", "0.0001", "-1e12"])
                .into(),
            1 => format!("{}", f64::from_bits(self.next())),
            2 => format!("{}", (self.next() % 2001) as f64 / 100.0 - 10.0),
            3 => format!("{}", self.below(4)),
            4 => format!("{:e}", (self.next() % 1000) as f64 * 10f64.powi(self.below(30) as i32 - 15)),
            _ => format!("{}", (self.next() % 200) as f64 / 10.0),
        }
    }

    /// A word: a known one, or garbage.
    pub(crate) fn word(&mut self) -> String {
        match self.below(4) {
            0 => {
                let n = 1 + self.below(8);
                (0..n).map(|_| char::from(b'!' + (self.below(94) as u8))).collect()
            }
            _ => self
                .pick(&[
                    "pitch",
                    "yaw",
                    "tilt",
                    "rock",
                    "tilt_current",
                    "rock_current",
                    "a",
                    "b",
                    "fail",
                    "restore",
                    "position",
                    "pressure",
                    "hard_over",
                    "stuck",
                    "fail_zero",
                    "ok",
                    "ilcu",
                    "flcu",
                    "feedback_linearized",
                    "open_loop",
                    "proportional",
                    "hpu",
                    "ghu",
                    "ghu_accumulator",
                    "when",
                    "above",
                    "below",
                    "on",
                    "alarm",
                    "ack",
                    "operator",
                    "supply",
                    "delay",
                    "every",
                    "at",
                    "any",
                    "pitch_deg",
                    "tilt_ps_psi",
                    "supply_low",
                    "pump_failed",
                    "max",
                ])
                .into(),
        }
    }

    /// An `arm` line as the language writes it, with hostile numbers: the console must
    /// refuse what a file would (a threshold past 1e7, a time past a day), so that every
    /// session it accepts saves to a file that loads.
    pub(crate) fn arm_line(&mut self) -> String {
        let fault =
            self.pick(&["pump a fail", "pump b restore", "tm tilt 1", "tm rock 0", "xducer tilt position 2 stuck"]);
        let when = match self.below(5) {
            0 => format!("at {}", self.number()),
            1 => format!(
                "when {} {} {}",
                self.pick(&["pitch_deg", "tilt_ps_psi", "t_s"]),
                self.pick(&["above", "below"]),
                self.number()
            ),
            2 => format!("on alarm {}", self.pick(&["any", "supply_low", "pump_failed", "trigger_cycle"])),
            3 => "on ack".to_string(),
            _ => format!("on operator {}", self.pick(&["acknowledge", "command", "supply", "controller"])),
        };
        let delay = if self.below(2) == 0 { format!(" delay {}", self.number()) } else { String::new() };
        let every = if self.below(2) == 0 { " every" } else { "" };
        format!("arm {fault} {when}{delay}{every}")
    }

    /// A command line: a verb and up to six words or numbers (a quarter of them a
    /// well-formed `arm` with hostile numbers).
    pub(crate) fn command_line(&mut self) -> String {
        if self.below(4) == 0 {
            return self.arm_line();
        }
        // No verb that writes files (save, record, debrief, load): the harness saves itself.
        let verb = self.pick(&[
            "step",
            "hold",
            "sine",
            "square",
            "pulse",
            "controller",
            "supply",
            "tm",
            "pump",
            "xducer",
            "arm",
            "disarm",
            "armed",
            "rate",
            "motor",
            "freeze",
            "resume",
            "reset",
            "ack",
            "snapshot",
            "restore",
            "rewind",
            "stop",
            "help",
            "",
            "zzz",
        ]);
        let mut line = verb.to_string();
        for _ in 0..self.below(7) {
            line.push(' ');
            line.push_str(&if self.below(2) == 0 { self.number() } else { self.word() });
        }
        line
    }

    /// `text` with one to four edits: a number swapped for a hostile one, a line dropped or
    /// doubled, a stray key, a value replaced by garbage.
    pub(crate) fn mutate(&mut self, text: &str) -> String {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        for _ in 0..1 + self.below(4) {
            if lines.is_empty() {
                break;
            }
            let i = self.below(lines.len());
            match self.below(6) {
                0 | 1 => {
                    if let Some((k, _)) = lines[i].split_once('=') {
                        lines[i] = format!("{k}= {}", self.number());
                    }
                }
                2 => {
                    lines.remove(i);
                }
                3 => {
                    let l = lines[i].clone();
                    lines.insert(i, l);
                }
                4 => {
                    let key = self.word().replace(['=', '[', ']', '"', '#', '\'', '\\'], "_");
                    lines.insert(i, format!("{key} = {}", self.number()));
                }
                _ => {
                    if let Some((k, _)) = lines[i].split_once('=') {
                        lines[i] = format!("{k}= \"{}\"", self.word().replace(['"', '\\'], "_"));
                    }
                }
            }
        }
        lines.join("\n") + "\n"
    }
}

/// What one round found.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct Tally {
    /// Inputs tried.
    pub inputs: u64,
    /// Accepted.
    pub accepted: u64,
    /// Refused with a message.
    pub refused: u64,
}

impl Tally {
    /// Add another tally.
    pub(crate) fn add(&mut self, o: Tally) {
        self.inputs += o.inputs;
        self.accepted += o.accepted;
        self.refused += o.refused;
    }
}

/// A file refused must say where: the file, and a line (every error of a text we wrote has
/// one).
fn check_refusal(file: &Path, e: &tvc_core::diag::FileError, text: &str) -> Result<(), String> {
    if e.file != file && !e.to_string().contains(&file.display().to_string()) {
        return Err(format!("the error does not name the file: {e}\n{text}"));
    }
    if e.line.is_none() {
        return Err(format!("the error names no line: {e}\n{text}"));
    }
    Ok(())
}

/// Mutated scenario files: no panic, refusals with file and line, and an accepted file
/// that runs, saves and loads again.
pub(crate) fn scenarios(
    g: &mut Gen,
    seeds: &[(String, String)],
    n: usize,
    run_accepted: bool,
) -> Result<Tally, String> {
    let mut t = Tally::default();
    let file = Path::new("fuzz.toml");
    for _ in 0..n {
        let (_, text) = &seeds[g.below(seeds.len())];
        let text = g.mutate(text);
        t.inputs += 1;
        match Scenario::from_toml_str(file, &text) {
            Err(e) => {
                t.refused += 1;
                check_refusal(file, &e, &text)?;
            }
            Ok(s) => {
                t.accepted += 1;
                if run_accepted {
                    let mut e = s.engine();
                    let _ = e.run_until(s.duration.min(0.02));
                    let saved = tvc_core::write_scenario(
                        &e,
                        &tvc_core::SavedRun {
                            name: "again",
                            params: "flight",
                            duration: e.time().max(e.dt()),
                            lesson: None,
                            seed: None,
                            schedule: true,
                            attempts: &[],
                        },
                    );
                    if s.params_source == "flight"
                        && let Err(err) = Scenario::from_toml_str(file, &saved)
                    {
                        return Err(format!("an accepted file's saved session does not load: {err}\n{text}\n{saved}"));
                    }
                }
            }
        }
    }
    Ok(t)
}

/// Mutated parameter files: no panic, refusals with file and line.
pub(crate) fn parameters(g: &mut Gen, seed: &str, n: usize) -> Result<Tally, String> {
    let mut t = Tally::default();
    let file = Path::new("fuzz-params.toml");
    for _ in 0..n {
        let text = g.mutate(seed);
        t.inputs += 1;
        match Params::from_toml_str(file, &text) {
            Err(e) => {
                t.refused += 1;
                check_refusal(file, &e, &text)?;
            }
            Ok(_) => t.accepted += 1,
        }
    }
    Ok(t)
}

/// Command sessions: `n` sessions of up to eight lines with a little simulated time between;
/// no panic, every refusal in words, and the session saved at the end replays to the same
/// state, bit for bit (whatever the console accepted, a scenario file accepts).
pub(crate) fn sessions(g: &mut Gen, n: usize, dir: &Path, steps: bool) -> Result<Tally, String> {
    let mut t = Tally::default();
    let file = dir.join(format!("fuzz-session-{}.toml", std::process::id()));
    for _ in 0..n {
        let (config, kind) = match g.below(3) {
            0 => ("pqm1", ControllerKind::OpenLoop),
            1 => ("pqm1-prime", ControllerKind::Flcu),
            _ => ("flight", ControllerKind::Flcu),
        };
        let p = Params::embedded(config).map_err(|e| e.to_string())?;
        let mut s = Session::new(EngineConfig::new(p).controller(kind));
        let mut lines = Vec::new();
        for _ in 0..1 + g.below(8) {
            let line = g.command_line();
            t.inputs += 1;
            match s.run_line(&line) {
                Ok(_) => t.accepted += 1,
                Err(m) if m.to_string().trim().is_empty() => return Err(format!("`{line}` refused without a word")),
                Err(_) => t.refused += 1,
            }
            lines.push(line);
            if steps {
                let until = s.engine().time() + 0.002;
                let _ = s.engine_mut().run_until(until);
                s.sync_history();
            }
        }
        if !steps || s.engine().halt().is_some() {
            continue;
        }
        s.save_scenario(&file).map_err(|e| e.to_string())?;
        let replay =
            Scenario::load(&file).map_err(|e| format!("after {lines:?}: the saved session does not load: {e}"))?;
        let mut e = replay.engine();
        let _ = e.run_until(replay.duration);
        if e.time() >= s.engine().dt() && e.state() != s.engine().state() && s.engine().time() >= s.engine().dt() {
            return Err(format!("after {lines:?}: the replay does not reach the same state"));
        }
    }
    let _ = std::fs::remove_file(file);
    Ok(t)
}

/// The longest an input of the trigger-chain fuzz may take, s of wall time: a chain that
/// fires for ever inside a step (before the runtime bound) took minutes and gigabytes.
pub(crate) const CHAIN_BOUND: f64 = 10.0;

/// Random trigger chains in a scenario file: one to six triggers on operator actions,
/// acknowledgements, alarms or a signal, firing acknowledgements, commands, switches and
/// faults, mostly with no delay and every time, and timed operator events that set them
/// off. Accepted, the scenario runs; refused (a cycle, a current never in open loop), its
/// triggers are armed on an engine directly, past the validator, and run: the engine's
/// bound must end every cycle within its step. No panic, and no input over
/// [`CHAIN_BOUND`]; returns the slowest input's seconds too.
pub(crate) fn trigger_chains(g: &mut Gen, n: usize) -> Result<(Tally, f64), String> {
    let mut t = Tally::default();
    let mut slowest = 0.0f64;
    let file = Path::new("chain.toml");
    for _ in 0..n {
        let start = std::time::Instant::now();
        let text = chain(g);
        t.inputs += 1;
        match Scenario::from_toml_str(file, &text) {
            Ok(s) => {
                t.accepted += 1;
                let mut session = Session::from_scenario(&s);
                session.set_auto_debrief(false);
                let _ = session.run_headless(s.duration);
            }
            Err(e) => {
                t.refused += 1;
                check_refusal(file, &e, &text)?;
                // The same triggers past the validator: only the step's bound stands.
                let loose = Scenario::from_toml_str(file, &text.replace("repeat = \"every\"", "repeat = \"once\""));
                if let Ok(s) = loose {
                    let mut e = s.engine();
                    for tr in &s.triggers {
                        let mut again = tr.clone();
                        again.repeat = tvc_core::Repeat::Every;
                        e.arm(again);
                    }
                    let _ = e.run_until(s.duration);
                }
            }
        }
        let took = start.elapsed().as_secs_f64();
        slowest = slowest.max(took);
        if took > CHAIN_BOUND {
            return Err(format!("an input took {took:.1} s (bound {CHAIN_BOUND} s):\n{text}"));
        }
    }
    Ok((t, slowest))
}

fn chain(g: &mut Gen) -> String {
    let mut text = String::from("name = \"chain\"\nparams = \"flight\"\ncontroller = \"flcu\"\nduration = 0.2\n");
    for _ in 0..1 + g.below(3) {
        let (t, what) = match g.below(3) {
            0 => (g.below(150), "action = \"acknowledge\"\nby = \"operator\""),
            1 => (
                g.below(150),
                "action = \"command\"\nby = \"operator\"\nchannel = \"pitch\"\nshape = \"step\"\namplitude = 0.5",
            ),
            _ => (g.below(150), "action = \"pump\"\npump = \"a\"\nfailed = true"),
        };
        text.push_str(&format!("\n[[events]]\nt = {:.3}\n{what}\n", t as f64 / 1000.0));
    }
    for _ in 0..1 + g.below(6) {
        let when = match g.below(6) {
            0 => "{ operator = \"acknowledge\" }".to_string(),
            1 => "{ operator = \"command\" }".to_string(),
            2 => format!("{{ operator = \"{}\" }}", g.pick(&["supply", "controller"])),
            3 => "{ alarm = \"any\", on = \"acknowledged\" }".to_string(),
            4 => format!(
                "{{ alarm = \"{}\" }}",
                g.pick(&["any", "pump_failed", "supply_low", "trigger_cycle", "spool_at_stop"])
            ),
            _ => format!(
                "{{ signal = \"{}\", above = {} }}",
                g.pick(&["t_s", "pitch_deg", "tilt_ic_ma"]),
                g.below(100) as f64 / 100.0
            ),
        };
        let action = match g.below(7) {
            0 | 1 => "action = \"acknowledge\"".to_string(),
            2 => format!(
                "action = \"command\"\nchannel = \"{}\"\nshape = \"step\"\namplitude = {}",
                g.pick(&["pitch", "yaw", "tilt", "tilt_current"]),
                g.pick(&["0.5", "3", "6"])
            ),
            3 => format!("action = \"supply\"\nsupply = \"{}\"", g.pick(&["hpu", "ghu"])),
            4 => format!("action = \"controller\"\ncontroller = \"{}\"", g.pick(&["ilcu", "flcu"])),
            5 => format!(
                "action = \"pump\"\npump = \"{}\"\nfailed = {}",
                g.pick(&["a", "b"]),
                g.pick(&["true", "false"])
            ),
            _ => format!("action = \"torque_motors\"\naxis = \"tilt\"\nworking = {}", g.below(4)),
        };
        let by = if action.contains("acknowledge")
            || action.contains("command")
            || action.contains("supply\"")
            || action.contains("controller\"")
        {
            if g.below(2) == 0 { "\nby = \"operator\"" } else { "" }
        } else {
            ""
        };
        let delay = match g.below(4) {
            0 => "\ndelay = 0.001",
            _ => "",
        };
        let repeat = if g.below(4) == 0 { "" } else { "\nrepeat = \"every\"" };
        text.push_str(&format!("\n[[events]]\nwhen = {when}\n{action}{by}{delay}{repeat}\n"));
    }
    text
}

/// The shipped scenarios' texts, as seeds for mutation.
pub(crate) fn shipped_scenarios() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios");
    let mut out: Vec<(String, String)> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(Result::ok).map(|e| e.path()).collect::<Vec<_>>())
        .unwrap_or_default()
        .into_iter()
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter_map(|p| Some((p.display().to_string(), std::fs::read_to_string(&p).ok()?)))
        .collect();
    out.sort();
    out
}
