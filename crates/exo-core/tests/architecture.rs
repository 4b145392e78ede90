//! The import rule of the house (docs/architecture.md): a general room never imports a
//! paper's wing (`crate::papers` only inside `src/papers/`), a wing never imports another
//! wing, and the engines never import the laws (`crate::control` nowhere in `src/sim/`; they
//! depend on `crate::feedback`).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("read {}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// True when `text` names the module path `path` itself or something inside it (so that
/// `crate::control` does not match `crate::feedback`).
fn names(text: &str, path: &str) -> bool {
    text.match_indices(path).any(|(at, _)| {
        text[at + path.len()..]
            .chars()
            .next()
            .is_none_or(|c| !(c.is_alphanumeric() || c == '_'))
    })
}

/// Whether a line of code (comments already cut) in the file `rel` (relative to the crate)
/// breaks the rule.
fn offends(rel: &str, code: &str) -> bool {
    let wing = rel
        .strip_prefix("src/papers/")
        .and_then(|rest| rest.split('/').next())
        .filter(|w| w.starts_with('p'));
    let general_uses_a_wing = !rel.starts_with("src/papers/") && names(code, "crate::papers");
    let wing_uses_another = wing.is_some_and(|own| {
        ["p000", "p001", "p002"]
            .iter()
            .filter(|other| **other != own)
            .any(|other| names(code, &format!("crate::papers::{other}")))
            || names(code, "super::super::p")
    });
    let sim_uses_control = rel.starts_with("src/sim/") && names(code, "crate::control");
    general_uses_a_wing || wing_uses_another || sim_uses_control
}

/// `(file, line number, line)` of every import that breaks the rule, relative to the crate.
fn offences() -> Vec<(String, usize, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    let mut found = Vec::new();
    for path in files {
        let rel = path
            .strip_prefix(root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read_to_string(&path).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            if offends(&rel, code) {
                found.push((rel.clone(), i + 1, line.trim().to_string()));
            }
        }
    }
    found
}

#[test]
fn no_general_room_imports_a_wing_no_wing_another_and_sim_never_control() {
    let offending: Vec<_> = offences()
        .iter()
        .map(|(f, n, l)| format!("{f}:{n}: {l}"))
        .collect();
    assert!(
        offending.is_empty(),
        "imports against the rule (wings -> general rooms, feedback below sim):\n{}",
        offending.join("\n")
    );
}

#[test]
fn the_rule_sees_each_kind_of_offence() {
    assert!(offends(
        "src/tune/pso.rs",
        "use crate::papers::p001::GainObjective;"
    ));
    assert!(offends(
        "src/sim/engine.rs",
        "use crate::control::{saturate, Controller};"
    ));
    assert!(offends("src/sim/engine.rs", "use crate::control;"));
    assert!(offends(
        "src/papers/p001/run.rs",
        "use crate::papers::p002::ARM_Q0;"
    ));
    // What the rule allows.
    assert!(!offends(
        "src/sim/engine.rs",
        "use crate::feedback::{saturate, Controller};"
    ));
    assert!(!offends(
        "src/papers/p001/run.rs",
        "use crate::papers::p001::laws::Law;"
    ));
    assert!(!offends(
        "src/papers/p001/run.rs",
        "use crate::control::CtSmc;"
    ));
    assert!(!offends(
        "src/control/smc.rs",
        "use crate::feedback::Controller;"
    ));
}
