//! The repository stands on its own: no test or script reads a path outside it, and every
//! "theory §N" / "conventions §N" citation in the code names a section that exists in
//! `docs/theory.md` / `docs/conventions.md`.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use std::collections::BTreeSet;
use std::fs;
use std::path::{Component, Path, PathBuf};

/// The repository's root (two levels above this crate's manifest).
fn root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    normalize(&manifest.join("../.."))
}

/// `path` with `.` and `..` resolved lexically (no file system access).
fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for part in path.components() {
        match part {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// Directories never searched: build outputs, virtual environments, caches, git itself.
fn skipped(name: &str) -> bool {
    name.starts_with("target")
        || name.starts_with(".venv")
        || matches!(
            name,
            ".git" | "__pycache__" | "corpus" | "artifacts" | "coverage" | ".pytest_cache"
        )
}

/// Every file under `dir` whose name ends with one of `exts` (or has no extension when `""`
/// is listed: the scripts).
fn files(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if path.is_dir() {
            if !skipped(&name) {
                files(&path, exts, out);
            }
        } else {
            let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
            if exts.contains(&ext.as_deref().unwrap_or("")) {
                out.push(path);
            }
        }
    }
}

/// Each readable file of `files` with its path relative to the repository.
fn texts(files: Vec<PathBuf>) -> Vec<(String, PathBuf, String)> {
    let root = root();
    files
        .into_iter()
        .filter_map(|file| {
            let text = fs::read_to_string(&file).ok()?;
            let rel = file
                .strip_prefix(&root)
                .unwrap_or(&file)
                .display()
                .to_string();
            Some((rel, file, text))
        })
        .collect()
}

/// The code of the repository: Rust, Python, shell scripts, TOML.
fn code_files() -> Vec<PathBuf> {
    let root = root();
    let mut out = Vec::new();
    for dir in [
        "crates",
        "scripts",
        "bench",
        "fuzz",
        "validation",
        "tests",
        ".ci",
        "docs",
    ] {
        files(
            &root.join(dir),
            &["rs", "py", "pyi", "toml", "sh", ""],
            &mut out,
        );
    }
    out.sort();
    assert!(
        out.len() > 50,
        "only {} code files found under {}",
        out.len(),
        root.display()
    );
    out
}

/// The directory a relative path on `line` of `file` is resolved against: for Rust code the
/// crate's manifest directory (`env!("CARGO_MANIFEST_DIR")`; `cargo` runs tests there), except
/// in `include_str!`/`include_bytes!`, which resolve against the file; the file's own
/// directory for everything else.
fn base_dir(file: &Path, line: &str) -> PathBuf {
    let parent = file.parent().map(Path::to_path_buf).unwrap_or_default();
    let included = line.contains("include_str!") || line.contains("include_bytes!");
    if file.extension().is_some_and(|e| e == "rs") && !included {
        let mut dir = parent.clone();
        while !dir.join("Cargo.toml").exists() && dir.pop() {}
        if dir.join("Cargo.toml").exists() {
            return dir;
        }
    }
    parent
}

/// Every run of path characters in `text` that climbs with `../`.
fn climbing_paths(text: &str) -> Vec<&str> {
    let is_path = |c: char| c.is_alphanumeric() || "._-/".contains(c);
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("../") {
        let start = rest[..at]
            .char_indices()
            .rev()
            .find(|&(_, c)| !is_path(c))
            .map_or(0, |(i, c)| i + c.len_utf8());
        let end = rest[at..]
            .find(|c: char| !is_path(c))
            .map_or(rest.len(), |i| at + i);
        out.push(&rest[start..end]);
        rest = &rest[end..];
    }
    out
}

#[test]
fn no_path_in_the_code_leaves_the_repository() {
    let root = root();
    let mut escapes = Vec::new();
    // This file names the forbidden paths to test the guard itself.
    let files = code_files().into_iter().filter(|f| !f.ends_with(file!()));
    for (rel, file, text) in texts(files.collect()) {
        for (n, line) in text.lines().enumerate() {
            if line.contains("/work/")
                || line.contains("shared/data")
                || line.contains("shared/spec")
            {
                escapes.push(format!("{rel}:{}: {}", n + 1, line.trim()));
            }
            for path in climbing_paths(line) {
                let resolved = normalize(&base_dir(&file, line).join(path.trim_start_matches('/')));
                if !resolved.starts_with(&root) {
                    escapes.push(format!("{rel}:{}: {path} leaves the repository", n + 1));
                }
            }
        }
    }
    assert!(
        escapes.is_empty(),
        "paths outside the repository:\n{}",
        escapes.join("\n")
    );
}

#[test]
fn the_guard_sees_a_path_that_climbs_out() {
    let root = root();
    let file = root.join("crates/accalign-cli/tests/common/mod.rs");
    let line = r#"Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../outside/data")"#;
    let paths = climbing_paths(line);
    assert_eq!(paths, ["../../../outside/data"]);
    let resolved = normalize(&base_dir(&file, line).join(paths[0]));
    assert!(!resolved.starts_with(&root), "{}", resolved.display());
    let inside = normalize(&base_dir(&file, line).join("../../data/real"));
    assert_eq!(inside, root.join("data/real"));
    let schema = r#"include_str!("../../../../schemas/accalign.Imu.json")"#;
    let included = normalize(&base_dir(&file, schema).join(climbing_paths(schema)[0]));
    assert_eq!(included, root.join("schemas/accalign.Imu.json"));
}

/// The section ids of a Markdown file: `## 6. Title` → "6", `### 6.2a Title` → "6.2a".
fn sections(doc: &Path) -> BTreeSet<String> {
    let text = fs::read_to_string(doc).unwrap_or_else(|e| panic!("{}: {e}", doc.display()));
    text.lines()
        .filter_map(|line| line.strip_prefix("##"))
        .map(|line| line.trim_start_matches('#').trim_start())
        .filter_map(|line| line.split_whitespace().next())
        .map(|id| id.trim_end_matches('.').to_string())
        .filter(|id| id.starts_with(|c: char| c.is_ascii_digit()))
        .collect()
}

/// A section id at the start of `text` ("6.2a", "12"), if any.
fn section_id(text: &str) -> Option<&str> {
    let end = text
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '.'))
        .unwrap_or(text.len());
    let id = text[..end].trim_end_matches('.');
    id.starts_with(|c: char| c.is_ascii_digit()).then_some(id)
}

/// Every section `text` cites as `PREFIX §N`, with the ones chained after it
/// (`theory §2, §4 and §7`, `conventions §4–§6`).
fn citations<'a>(text: &'a str, prefix: &str) -> Vec<&'a str> {
    let needle = format!("{prefix} §");
    let mut out = Vec::new();
    for (at, _) in text.match_indices(&needle) {
        let mut rest = &text[at + needle.len()..];
        while let Some(id) = section_id(rest) {
            out.push(id);
            rest = &rest[id.len()..];
            let next = ["–§", "-§", ", §", " and §", "/§", " or §", " to §"]
                .iter()
                .find_map(|sep| rest.strip_prefix(sep));
            match next {
                Some(after) => rest = after,
                None => break,
            }
        }
    }
    out
}

#[test]
fn citation_parsing_follows_chains() {
    let text = "see theory §2, §4 and §7.1; conventions §4–§6. Also theory §6.2a.";
    assert_eq!(citations(text, "theory"), ["2", "4", "7.1", "6.2a"]);
    assert_eq!(citations(text, "conventions"), ["4", "6"]);
}

#[test]
fn every_cited_section_exists() {
    let root = root();
    let docs = [
        ("theory", sections(&root.join("docs/theory.md"))),
        ("conventions", sections(&root.join("docs/conventions.md"))),
    ];
    // This file cites sections only as examples for the parser's test.
    let mut readers: Vec<_> = code_files()
        .into_iter()
        .filter(|f| !f.ends_with(file!()))
        .collect();
    readers.push(root.join("README.md"));
    files(&root.join("data"), &["md", "toml"], &mut readers);
    let mut missing = Vec::new();
    let mut count = 0;
    for (rel, _, text) in texts(readers) {
        for (prefix, ids) in &docs {
            for id in citations(&text, prefix) {
                count += 1;
                if !ids.contains(id) {
                    missing.push(format!("{rel}: {prefix} §{id}"));
                }
            }
        }
    }
    assert!(count > 300, "only {count} citations found");
    assert!(
        missing.is_empty(),
        "cited sections that do not exist:\n{}",
        missing.join("\n")
    );
}
