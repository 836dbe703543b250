//! The architecture's fitness test: the floors of ARCHITECTURE.md, enforced on the code.
//!
//! It reads every `crate::`, `super::` and `self::` path of `core/src` (in `use` items and
//! written inline), resolves each to the module (file) it names, and fails on
//! - an **upward import**: a module that uses one on a floor above its own, and
//! - a **circle**: modules that use each other, directly or through others,
//!
//! naming the file and the line of each offending path. Test modules (`#[cfg(test)]` to the
//! end of a file) are left out: they are not part of the library's graph and may use what
//! they test from anywhere.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;

/// The floors, bottom first: a module may use modules on its own floor or below.
const FLOORS: &[(&str, &[&str])] = &[
    ("ground", &["diag", "kinds"]),
    ("inputs", &["params", "requirements"]),
    ("model", &["model"]),
    ("linear", &["linear"]),
    ("control", &["control"]),
    ("sim", &["sim"]),
    ("operation", &["operation"]),
    ("analysis", &["analysis"]),
];

fn floor_of(module: &str) -> Option<usize> {
    let top = module.split("::").next().unwrap_or("");
    FLOORS.iter().position(|(_, tops)| tops.contains(&top))
}

/// One path a module uses, where it is written.
#[derive(Debug, Clone)]
struct Use {
    line: usize,
    path: Vec<String>,
}

/// A source file as the checker sees it.
struct Source {
    file: String,
    module: String,
    uses: Vec<Use>,
}

/// The module path of a file under `src/`: `lib.rs` is the root (""), `a/b.rs` is `a::b`.
fn module_of(relative: &str) -> String {
    let p = relative.trim_end_matches(".rs");
    let p = p.strip_suffix("/mod").unwrap_or(p);
    if p == "lib" { String::new() } else { p.replace('/', "::") }
}

/// The text with comments and string literals blanked (lines kept), cut at `#[cfg(test)]`.
fn code_of(text: &str) -> String {
    let text = match text.find("#[cfg(test)]") {
        Some(i) => &text[..i],
        None => text,
    };
    let b = text.as_bytes();
    let mut out = String::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            while i < b.len() && !b[i..].starts_with(b"*/") {
                out.push(if b[i] == b'\n' { '\n' } else { ' ' });
                i += 1;
            }
            i += 2;
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    i += 1;
                }
                if i < b.len() && b[i] == b'\n' {
                    out.push('\n');
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if b[i] == b'\'' && i + 2 < b.len() && (b[i + 2] == b'\'' || b[i + 1] == b'\\') {
            // A char literal ('"', '\n'); a lifetime has no closing quote two bytes on.
            let close = text[i + 1..].find('\'').map_or(b.len(), |j| i + 1 + j + 1);
            out.push_str("' '");
            i = close;
        } else {
            let ch = text[i..].chars().next().unwrap_or(' ');
            out.push(ch);
            i += ch.len_utf8();
        }
    }
    out
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Expand a `use` tree (`a::{b, c::{d, e as f}, *}`) into its full paths.
fn expand(tree: &str, prefix: &[String], out: &mut Vec<Vec<String>>) {
    let tree = tree.trim();
    // Split at the first `{` not inside another.
    if let Some(open) = tree.find('{') {
        let head: Vec<String> =
            tree[..open].split("::").map(str::trim).filter(|s| !s.is_empty()).map(String::from).collect();
        let close = tree.rfind('}').unwrap_or(tree.len());
        let inner = &tree[open + 1..close];
        let mut base = prefix.to_vec();
        base.extend(head);
        let (mut depth, mut start) = (0, 0);
        for (i, c) in inner.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    expand(&inner[start..i], &base, out);
                    start = i + 1;
                }
                _ => {}
            }
        }
        expand(&inner[start..], &base, out);
    } else {
        let tree = tree.split(" as ").next().unwrap_or(tree).trim();
        if tree.is_empty() {
            return;
        }
        let mut path = prefix.to_vec();
        path.extend(tree.split("::").map(|s| s.trim().to_string()).filter(|s| s != "*" && s != "self"));
        out.push(path);
    }
}

/// Every path the code uses: `use` items, then inline `crate::`/`super::` paths.
fn uses_of(code: &str) -> Vec<Use> {
    let line_at = |offset: usize| code[..offset].matches('\n').count() + 1;
    let mut uses = Vec::new();
    let mut rest = code.to_string();
    let mut search = 0;
    while let Some(found) = rest[search..].find("use ") {
        let at = search + found;
        let before = rest[..at].chars().next_back();
        if before.is_some_and(is_ident) {
            search = at + 4;
            continue;
        }
        let Some(end) = rest[at..].find(';').map(|e| at + e) else { break };
        let tree = rest[at + 4..end].to_string();
        // Every `use` item: one that starts at a child module (`use engine::Engine;`)
        // is resolved as `self::`, one that starts at another crate resolves to nothing.
        let mut paths = Vec::new();
        expand(&tree, &[], &mut paths);
        uses.extend(paths.into_iter().map(|path| Use { line: line_at(at), path }));
        // Blank the item so that the inline scan below does not count it again.
        let blank: String = rest[at..end].chars().map(|c| if c == '\n' { '\n' } else { ' ' }).collect();
        rest.replace_range(at..end, &blank);
        search = at + 1;
    }
    for root in ["crate::", "super::"] {
        let mut from = 0;
        while let Some(found) = rest[from..].find(root) {
            let at = from + found;
            from = at + root.len();
            if rest[..at].chars().next_back().is_some_and(|c| is_ident(c) || c == ':') {
                continue;
            }
            let tail: String = rest[at..].chars().take_while(|c| is_ident(*c) || *c == ':').collect();
            let path: Vec<String> = tail.split("::").filter(|s| !s.is_empty()).map(String::from).collect();
            uses.push(Use { line: line_at(at), path });
        }
    }
    uses
}

/// The modules of the tree and the root's re-exports (`pub use a::b::C;` at the crate root).
struct Tree {
    sources: Vec<Source>,
    modules: BTreeSet<String>,
    reexports: BTreeMap<String, Vec<String>>,
}

impl Tree {
    fn new(files: &[(String, String)]) -> Tree {
        let mut sources = Vec::new();
        for (file, text) in files {
            let relative = file.rsplit_once("src/").map_or(file.as_str(), |(_, r)| r);
            sources.push(Source { file: file.clone(), module: module_of(relative), uses: uses_of(&code_of(text)) });
        }
        let modules = sources.iter().map(|s| s.module.clone()).collect();
        let mut reexports = BTreeMap::new();
        if let Some(root) = sources.iter().find(|s| s.module.is_empty()) {
            for u in &root.uses {
                if let Some(last) = u.path.last() {
                    let path = if u.path[0] == "crate" { &u.path[1..] } else { &u.path[..] };
                    reexports.insert(last.clone(), path.to_vec());
                }
            }
        }
        Tree { sources, modules, reexports }
    }

    /// The module a path names: the longest prefix that is a file, through the root's
    /// re-exports for `crate::Name`.
    fn resolve(&self, from: &str, path: &[String]) -> Option<String> {
        let mut segments: Vec<String> =
            if from.is_empty() { Vec::new() } else { from.split("::").map(String::from).collect() };
        let mut rest = path;
        match rest.first().map(String::as_str) {
            Some("crate") => {
                segments.clear();
                rest = &rest[1..];
            }
            Some("super") => {
                while rest.first().is_some_and(|s| s == "super") {
                    segments.pop();
                    rest = &rest[1..];
                }
            }
            Some("self") => rest = &rest[1..],
            Some(first) => {
                let child = if from.is_empty() { first.to_string() } else { format!("{from}::{first}") };
                if !self.modules.contains(&child) {
                    return None; // another crate
                }
            }
            None => return None,
        }
        segments.extend(rest.iter().cloned());
        for n in (1..=segments.len()).rev() {
            let candidate = segments[..n].join("::");
            if self.modules.contains(&candidate) {
                return Some(candidate);
            }
        }
        // `crate::Name`: a root re-export.
        let name = segments.first()?;
        let target = self.reexports.get(name)?;
        let mut full = vec!["crate".to_string()];
        full.extend(target.iter().cloned());
        if full.len() == 2 && full[1] == *name {
            return None;
        }
        self.resolve("", &full)
    }

    /// Every violation, as `file:line: what` lines.
    fn check(&self) -> Vec<String> {
        let mut problems = Vec::new();
        // Edges between distinct modules, with where each is written.
        let mut edges: BTreeMap<(String, String), (String, usize)> = BTreeMap::new();
        for s in &self.sources {
            if s.module.is_empty() {
                continue; // the root declares the floors and re-exports them
            }
            for u in &s.uses {
                let Some(target) = self.resolve(&s.module, &u.path) else { continue };
                // A parent declares its children and re-exports their items: that is the
                // room's own door, not an import (a child's use of the parent still counts).
                if target.is_empty() || target == s.module || target.starts_with(&format!("{}::", s.module)) {
                    continue;
                }
                let (from_floor, to_floor) = (floor_of(&s.module), floor_of(&target));
                match (from_floor, to_floor) {
                    (Some(f), Some(t)) if t > f => problems.push(format!(
                        "{}:{}: upward import: `{}` (floor {}) uses `{}` (floor {}, above it)",
                        s.file, u.line, s.module, FLOORS[f].0, target, FLOORS[t].0
                    )),
                    (None, _) => problems.push(format!(
                        "{}:{}: `{}` is on no floor (add it to FLOORS and ARCHITECTURE.md)",
                        s.file, u.line, s.module
                    )),
                    _ => {}
                }
                edges.entry((s.module.clone(), target)).or_insert((s.file.clone(), u.line));
            }
        }
        for circle in circles(&edges) {
            let mut m = format!("circle of {} modules:", circle.len());
            for (i, a) in circle.iter().enumerate() {
                let b = &circle[(i + 1) % circle.len()];
                let (file, line) = &edges[&(a.clone(), b.clone())];
                let _ = write!(m, " {file}:{line}: `{a}` uses `{b}`;");
            }
            problems.push(m);
        }
        problems
    }
}

/// The circles of a graph: for each strongly connected component of more than one module,
/// one cycle through it (found by a walk that stays in the component).
fn circles(edges: &BTreeMap<(String, String), (String, usize)>) -> Vec<Vec<String>> {
    let mut next: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for (a, b) in edges.keys() {
        next.entry(a).or_default().push(b);
    }
    let reach = |from: &str| {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from];
        while let Some(n) = stack.pop() {
            for m in next.get(n).into_iter().flatten() {
                if seen.insert(*m) {
                    stack.push(m);
                }
            }
        }
        seen
    };
    let mut found: Vec<Vec<String>> = Vec::new();
    let mut covered: BTreeSet<String> = BTreeSet::new();
    for start in next.keys() {
        if covered.contains(*start) || !reach(start).contains(start) {
            continue;
        }
        // The shortest cycle back to `start` (breadth first).
        let mut parent: BTreeMap<&str, &str> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([*start]);
        let mut end = None;
        while let Some(n) = queue.pop_front() {
            for m in next.get(n).into_iter().flatten() {
                if *m == *start {
                    end = Some(n);
                    break;
                }
                if !parent.contains_key(m) {
                    parent.insert(m, n);
                    queue.push_back(m);
                }
            }
            if end.is_some() {
                break;
            }
        }
        let mut cycle = vec![end.unwrap_or(start).to_string()];
        while let Some(p) = parent.get(cycle.last().map_or("", String::as_str)) {
            cycle.push((*p).to_string());
        }
        cycle.reverse();
        if cycle.first().is_some_and(|c| c != start) {
            cycle.insert(0, (*start).to_string());
        }
        covered.extend(cycle.iter().cloned());
        found.push(cycle);
    }
    found
}

fn read_tree(src: &Path) -> Vec<(String, String)> {
    let mut files = Vec::new();
    let mut dirs = vec![src.to_path_buf()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).expect("core/src is readable") {
            let path = entry.expect("a directory entry").path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let text = std::fs::read_to_string(&path).expect("a source file is UTF-8");
                let shown = path.strip_prefix(src.parent().unwrap_or(src)).unwrap_or(&path);
                files.push((format!("core/{}", shown.display()), text));
            }
        }
    }
    files.sort();
    files
}

#[test]
fn core_modules_use_only_their_floor_and_below_and_form_no_circle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let tree = Tree::new(&read_tree(&src));
    assert!(tree.sources.len() > 40, "read {} files of core/src", tree.sources.len());
    let problems = tree.check();
    assert!(problems.is_empty(), "the layer rule is broken:\n{}", problems.join("\n"));
}

fn files(list: &[(&str, &str)]) -> Vec<(String, String)> {
    list.iter().map(|(f, t)| ((*f).to_string(), (*t).to_string())).collect()
}

#[test]
fn a_planted_upward_import_is_named_with_its_file_and_line() {
    let tree = Tree::new(&files(&[
        ("core/src/lib.rs", "pub mod model;\npub mod sim;\npub use sim::engine::Engine;\n"),
        ("core/src/model.rs", "pub mod plant;\n"),
        (
            "core/src/model/plant.rs",
            "//! plant\n\nuse crate::params::Params;\nfn f() { let _ = crate::Engine::new(); }\n",
        ),
        ("core/src/sim.rs", "pub mod engine;\n"),
        ("core/src/sim/engine.rs", "use crate::params::Params;\n"),
        ("core/src/params.rs", ""),
    ]));
    let problems = tree.check();
    assert_eq!(problems.len(), 1, "{problems:#?}");
    assert!(problems[0].starts_with("core/src/model/plant.rs:4: upward import: `model::plant`"), "{}", problems[0]);
    assert!(problems[0].contains("`sim::engine`"), "{}", problems[0]);
}

#[test]
fn a_circle_on_one_floor_is_named_with_each_edge() {
    let tree = Tree::new(&files(&[
        ("core/src/lib.rs", "pub mod sim;\n"),
        ("core/src/sim.rs", "pub mod alarms;\npub mod event;\npub mod trigger;\n"),
        ("core/src/sim/alarms.rs", "use crate::sim::event::Axis;\n"),
        ("core/src/sim/event.rs", "pub fn f() -> Option<super::trigger::OperatorAction> { None }\n"),
        (
            "core/src/sim/trigger.rs",
            "use crate::sim::{alarms::AlarmKind, event::Event};\n\n#[cfg(test)]\nmod tests { use crate::sim::alarms; }\n",
        ),
    ]));
    let problems = tree.check();
    assert_eq!(problems.len(), 1, "{problems:#?}");
    let p = &problems[0];
    assert!(p.starts_with("circle of 3 modules:"), "{p}");
    for edge in [
        "core/src/sim/alarms.rs:1: `sim::alarms` uses `sim::event`",
        "core/src/sim/event.rs:1: `sim::event` uses `sim::trigger`",
        "core/src/sim/trigger.rs:1: `sim::trigger` uses `sim::alarms`",
    ] {
        assert!(p.contains(edge), "{edge} not in {p}");
    }
}

#[test]
fn comments_strings_and_test_modules_are_not_imports() {
    let tree = Tree::new(&files(&[
        ("core/src/lib.rs", "pub mod model;\npub mod sim;\n"),
        ("core/src/sim.rs", ""),
        (
            "core/src/model.rs",
            "//! See [`crate::sim::Engine`].\n/* crate::sim */\nconst S: &str = \"use crate::sim;\";\n\n#[cfg(test)]\nmod tests {\n    use crate::sim;\n}\n",
        ),
    ]));
    assert!(tree.check().is_empty(), "{:#?}", tree.check());
}
