//! The workspace's fitness test, beside the core's floors: ARCHITECTURE.md's crate table
//! says which of the workspace's crates each may use, and `cargo metadata` says which each
//! does; they must agree, and no crate's tests may use a crate that uses it (a circle that
//! builds the crate twice). Also the suite's own set-up: `scripts/test` looks for the built
//! binaries in cargo's target directory, wherever CARGO_TARGET_DIR puts it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn cargo() -> Command {
    Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
}

/// A workspace crate as `cargo metadata` gives it: its folder, and the workspace crates it
/// uses, as a library and in its tests.
#[derive(Debug, Clone, Default)]
struct Member {
    folder: String,
    uses: BTreeSet<String>,
    tests_use: BTreeSet<String>,
}

fn members() -> BTreeMap<String, Member> {
    let out = cargo()
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .current_dir(repo())
        .output()
        .expect("cargo metadata");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).expect("metadata is JSON");
    let root = Path::new(meta["workspace_root"].as_str().expect("workspace_root"));
    let packages = meta["packages"].as_array().expect("packages");
    let names: BTreeSet<&str> = packages.iter().filter_map(|p| p["name"].as_str()).collect();
    packages
        .iter()
        .map(|p| {
            let manifest = Path::new(p["manifest_path"].as_str().expect("manifest_path"));
            let folder = manifest.parent().and_then(|d| d.strip_prefix(root).ok()).expect("in the workspace");
            let mut m = Member { folder: format!("{}/", folder.display()), ..Member::default() };
            for d in p["dependencies"].as_array().expect("dependencies") {
                let name = d["name"].as_str().expect("name");
                if !names.contains(name) || name == p["name"] {
                    continue;
                }
                match d["kind"].as_str() {
                    None => m.uses.insert(name.to_string()),
                    Some(_) => m.tests_use.insert(name.to_string()),
                };
            }
            (p["name"].as_str().expect("name").to_string(), m)
        })
        .collect()
}

/// The table under "The crates and what each may use": crate → (folder, workspace crates
/// it may use), each named in backticks.
fn table(architecture: &str) -> BTreeMap<String, (String, BTreeSet<String>)> {
    let section = architecture.split("## The crates and what each may use").nth(1).expect("the crate table");
    section
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|row| {
            let cells: Vec<&str> = row.trim_matches('|').split('|').map(str::trim).collect();
            let ticked = |cell: &str| -> Vec<String> {
                cell.split('`').skip(1).step_by(2).map(str::to_string).collect::<Vec<_>>()
            };
            let name = ticked(cells[0]).into_iter().next().expect("a crate in backticks");
            let folder = ticked(cells[1]).into_iter().next().expect("a folder in backticks");
            // A crate's name alone in its ticks (not `tvc-gui --render`, a command in a note).
            let crate_name = |c: &String| {
                c.strip_prefix("tvc-").is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_lowercase()))
            };
            let may = ticked(cells[2]).into_iter().filter(crate_name).collect();
            (name, (folder, may))
        })
        .collect()
}

/// What the table and the crates disagree on, and every circle through a crate's tests.
fn violations(table: &BTreeMap<String, (String, BTreeSet<String>)>, members: &BTreeMap<String, Member>) -> Vec<String> {
    let mut v = Vec::new();
    for name in members.keys().filter(|n| !table.contains_key(*n)) {
        v.push(format!("{name} is a workspace crate missing from the table"));
    }
    for name in table.keys().filter(|n| !members.contains_key(*n)) {
        v.push(format!("{name} is in the table but not in the workspace"));
    }
    for (name, m) in members {
        let Some((folder, may)) = table.get(name) else { continue };
        if *folder != m.folder {
            v.push(format!("{name}: the table says {folder}, the crate is in {}", m.folder));
        }
        for used in m.uses.difference(may) {
            v.push(format!("{name} uses {used}, which the table does not let it"));
        }
        for listed in may.difference(&m.uses) {
            v.push(format!("{name} may use {listed} by the table but does not: say what it uses"));
        }
        for used in &m.tests_use {
            if depends_on(members, used, name) {
                v.push(format!("{name}'s tests use {used}, which uses {name}: a circle"));
            }
        }
    }
    v
}

/// Whether `from` uses `to` as a library, directly or through others.
fn depends_on(members: &BTreeMap<String, Member>, from: &str, to: &str) -> bool {
    let mut seen = BTreeSet::new();
    let mut todo = vec![from.to_string()];
    while let Some(c) = todo.pop() {
        if c == to {
            return true;
        }
        if seen.insert(c.clone()) {
            todo.extend(members.get(&c).map(|m| m.uses.iter().cloned()).into_iter().flatten());
        }
    }
    false
}

#[test]
fn the_crate_table_says_what_each_crate_uses() {
    let text = std::fs::read_to_string(repo().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let (t, m) = (table(&text), members());
    assert_eq!(t.len(), m.len(), "one row a crate: {:?} against {:?}", t.keys(), m.keys());
    let v = violations(&t, &m);
    assert!(v.is_empty(), "ARCHITECTURE.md's crate table is not true:\n{}", v.join("\n"));
}

#[test]
fn the_crate_check_catches_a_planted_use_a_missing_row_and_a_circle() {
    let text = std::fs::read_to_string(repo().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let (t, m) = (table(&text), members());

    let mut upward = m.clone();
    upward.get_mut("tvc-core").expect("core").uses.insert("tvc-faces".into());
    let v = violations(&t, &upward);
    assert!(v.iter().any(|s| s == "tvc-core uses tvc-faces, which the table does not let it"), "{v:?}");

    let mut missing = t.clone();
    missing.remove("tvc-records");
    let v = violations(&missing, &m);
    assert!(v.iter().any(|s| s.starts_with("tvc-records is a workspace crate missing")), "{v:?}");

    let mut circle = m.clone();
    circle.get_mut("tvc-net").expect("net").tests_use.insert("tvc-faces".into());
    let v = violations(&t, &circle);
    assert!(v.iter().any(|s| s == "tvc-net's tests use tvc-faces, which uses tvc-net: a circle"), "{v:?}");
}

/// `scripts/test --where`: the paths the suite's Python half is given, from `cargo metadata`.
fn scripts_test_where(target_dir: Option<&Path>) -> BTreeMap<String, PathBuf> {
    let mut c = Command::new(repo().join("scripts/test"));
    c.arg("--where").env_remove("CARGO_TARGET_DIR");
    if let Some(d) = target_dir {
        c.env("CARGO_TARGET_DIR", d);
    }
    let out = c.output().expect("scripts/test runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_once(": "))
        .map(|(k, v)| (k.to_string(), PathBuf::from(v)))
        .collect()
}

#[test]
fn scripts_test_looks_for_the_binaries_where_cargo_target_dir_puts_them() {
    let elsewhere = std::env::temp_dir().join(format!("tvc-target-elsewhere-{}", std::process::id()));
    let w = scripts_test_where(Some(&elsewhere));
    assert_eq!(w["target"], elsewhere);
    assert_eq!(w["tvc"], elsewhere.join("debug/tvc"));
    assert_eq!(w["fmu library"], elsewhere.join("debug/deps/libtvc_plant.so"));

    let w = scripts_test_where(None);
    let own = repo().join("target").canonicalize().unwrap_or_else(|_| repo().join("target"));
    assert_eq!(w["target"].canonicalize().unwrap_or_else(|_| w["target"].clone()), own);
}
