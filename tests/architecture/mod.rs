//! The module graph of ARCHITECTURE.md ("Layers") holds for `src/`: every top-level module
//! is in exactly one layer, and every `crate::m` path in a module's files (doc links
//! included, as `../shared/tools/module-cycles` counts them) names a module of a lower layer.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The layer of each module, from the `layer N  a b c` lines of ARCHITECTURE.md's block.
fn documented_layers() -> BTreeMap<String, u32> {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let section = text
        .split("## Layers")
        .nth(1)
        .expect("ARCHITECTURE.md has a \"## Layers\" section");
    let mut layers = BTreeMap::new();
    for line in section.lines().take_while(|l| !l.starts_with("## ")) {
        let mut words = line.split_whitespace();
        if words.next() != Some("layer") {
            continue;
        }
        let n: u32 = words.next().and_then(|w| w.parse().ok()).unwrap();
        for m in words {
            assert!(
                layers.insert(m.to_string(), n).is_none(),
                "{m} is listed twice in ARCHITECTURE.md"
            );
        }
    }
    assert!(!layers.is_empty(), "no `layer N` lines in ARCHITECTURE.md");
    layers
}

/// The top-level modules of `src/` (a `name.rs` or a `name/` folder; not lib.rs, main.rs
/// or the binary's `cli/`) with their files.
fn modules() -> BTreeMap<String, Vec<PathBuf>> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut mods = BTreeMap::new();
    for e in std::fs::read_dir(root().join("src")).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_stem().unwrap().to_string_lossy().to_string();
        if p.is_dir() {
            if name == "cli" {
                continue;
            }
            let mut files = Vec::new();
            walk(&p, &mut files);
            files.sort();
            mods.insert(name, files);
        } else if p.extension().is_some_and(|x| x == "rs") && name != "lib" && name != "main" {
            mods.insert(name, vec![p]);
        }
    }
    mods
}

/// Every `crate::name` in `text`, with its line number.
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut rest = line;
        while let Some(k) = rest.find("crate::") {
            let before = rest[..k].chars().next_back();
            let tail = &rest[k + "crate::".len()..];
            let name: String = tail
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') && !name.is_empty() {
                out.push((i + 1, name));
            }
            rest = tail;
        }
    }
    out
}

#[test]
fn every_module_is_in_one_documented_layer() {
    let layers = documented_layers();
    let mods = modules();
    let missing: Vec<&String> = mods.keys().filter(|m| !layers.contains_key(*m)).collect();
    let stale: Vec<&String> = layers.keys().filter(|m| !mods.contains_key(*m)).collect();
    assert!(
        missing.is_empty() && stale.is_empty(),
        "ARCHITECTURE.md's layers and src/ disagree: not listed {missing:?}, listed but absent {stale:?}"
    );
}

#[test]
fn imports_only_point_down_the_layers() {
    let layers = documented_layers();
    let mods = modules();
    let mut violations = Vec::new();
    for (m, files) in &mods {
        let Some(&own) = layers.get(m) else { continue };
        for f in files {
            let text = std::fs::read_to_string(f).unwrap();
            for (line, dep) in crate_paths(&text) {
                if &dep == m || !mods.contains_key(&dep) {
                    continue;
                }
                let theirs = layers.get(&dep).copied().unwrap_or(u32::MAX);
                if theirs >= own {
                    violations.push(format!(
                        "{}:{line}: {m} (layer {own}) uses crate::{dep} (layer {theirs})",
                        f.strip_prefix(root()).unwrap().display()
                    ));
                }
            }
        }
    }
    assert!(
        violations.is_empty(),
        "imports against ARCHITECTURE.md's layers:\n{}",
        violations.join("\n")
    );
}

#[test]
fn the_path_scanner_sees_doc_links_and_skips_longer_names() {
    let found = crate_paths("use crate::a::b;\n/// see [`crate::report`]\nmy_crate::x");
    assert_eq!(found, vec![(1, "a".to_string()), (2, "report".to_string())]);
}
