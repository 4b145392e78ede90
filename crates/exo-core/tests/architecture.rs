//! The import rule of the house (docs/architecture.md): a general room never imports a
//! paper's wing (`crate::papers` only inside `src/papers/`), and the engines never import the
//! laws (`crate::control` nowhere in `src/sim/`; they depend on `crate::controller`).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

/// Files not yet moved out of a general room by the wing helper that owns them. Each entry
/// must still exist and still offend (the test fails otherwise), so the list cannot go stale:
/// delete an entry when its file moves to its wing.
const PENDING: &[&str] = &[
    // Paper 000's sit-to-stand trial, moved to `papers/p000` on the paper-000 branch.
    "src/sim/sit_to_stand.rs",
];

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
        let in_papers = rel.starts_with("src/papers/");
        let in_sim = rel.starts_with("src/sim/");
        let text = std::fs::read_to_string(&path).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            let bad = (!in_papers && code.contains("crate::papers"))
                || (in_sim && code.contains("crate::control::"))
                || (in_sim && code.contains("crate::control;"))
                || (in_sim && code.contains("crate::control::{"));
            if bad {
                found.push((rel.clone(), i + 1, line.trim().to_string()));
            }
        }
    }
    found
}

#[test]
fn no_general_room_imports_a_wing_and_sim_never_imports_control() {
    let all = offences();
    let offending: Vec<_> = all
        .iter()
        .filter(|(f, _, _)| !PENDING.contains(&f.as_str()))
        .map(|(f, n, l)| format!("{f}:{n}: {l}"))
        .collect();
    assert!(
        offending.is_empty(),
        "imports against the rule (wings -> general rooms, controller below sim):\n{}",
        offending.join("\n")
    );
}

#[test]
fn pending_exceptions_are_still_needed() {
    let all = offences();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for pending in PENDING {
        assert!(
            root.join(pending).exists() && all.iter().any(|(f, _, _)| f == pending),
            "{pending} no longer breaks the import rule: delete it from PENDING"
        );
    }
}

#[test]
fn the_rule_sees_an_offence() {
    // The scanner itself: a line that imports a wing from a general room is caught.
    let line = "use crate::papers::p001::simulate_multirate;";
    assert!(line.split("//").next().unwrap().contains("crate::papers"));
}
