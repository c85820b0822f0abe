//! Shared by the output-directory tests: an independent reading of `manifest.json`
//! (FNV-1a 64 written out here, not the crate's), resealing a directory after a test
//! damages a file on purpose, and listing leftovers.
#![allow(dead_code)]

use std::path::Path;

/// FNV-1a, 64 bit (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
pub fn fnv1a64(bytes: &[u8]) -> String {
    let mut h: u64 = 14695981039346656037;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(1099511628211);
    }
    format!("{h:016x}")
}

fn manifest(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("manifest.json")).expect("manifest.json");
    serde_json::from_str(&text).expect("manifest.json is JSON")
}

/// The file names the manifest lists.
pub fn listed(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = manifest(dir)["files"]
        .as_array()
        .expect("files")
        .iter()
        .map(|e| e["name"].as_str().expect("name").to_string())
        .collect();
    v.sort();
    v
}

/// Every listed file is there with the recorded size and hash.
pub fn complete(dir: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(dir.join("manifest.json")) else {
        return false;
    };
    let Ok(m) = serde_json::from_str::<serde_json::Value>(&text) else {
        return false;
    };
    m["files"].as_array().is_some_and(|files| {
        files.iter().all(|e| {
            let Some(name) = e["name"].as_str() else {
                return false;
            };
            std::fs::read(dir.join(name)).is_ok_and(|b| {
                Some(b.len() as u64) == e["bytes"].as_u64() && Some(fnv1a64(&b).as_str()) == e["fnv1a64"].as_str()
            })
        })
    })
}

/// Record the current size and hash of every listed file (after a deliberate edit).
pub fn reseal(dir: &Path) {
    let mut m = manifest(dir);
    for e in m["files"].as_array_mut().expect("files") {
        let name = e["name"].as_str().expect("name").to_string();
        let b = std::fs::read(dir.join(&name)).expect("listed file");
        e["bytes"] = serde_json::json!(b.len());
        e["fnv1a64"] = serde_json::json!(fnv1a64(&b));
    }
    std::fs::write(dir.join("manifest.json"), serde_json::to_string_pretty(&m).unwrap()).unwrap();
}

/// The directory's entries, sorted.
pub fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Hidden entries (temporaries) in `dir`.
pub fn hidden(dir: &Path) -> Vec<String> {
    entries(dir).into_iter().filter(|n| n.starts_with('.')).collect()
}

/// Replace line `line` (1-based) of `file` by `f(old line)`.
pub fn edit_line(file: &Path, line: usize, f: impl Fn(&str) -> String) {
    let text = std::fs::read_to_string(file).unwrap();
    let mut out = String::new();
    for (k, l) in text.split_inclusive('\n').enumerate() {
        if k + 1 == line {
            let nl = l.ends_with('\n');
            out.push_str(&f(l.trim_end_matches('\n')));
            if nl {
                out.push('\n');
            }
        } else {
            out.push_str(l);
        }
    }
    std::fs::write(file, out).unwrap();
}

/// Field `col` (0-based) of a CSV line set to `v`.
pub fn set_field(l: &str, col: usize, v: &str) -> String {
    let mut c: Vec<&str> = l.split(',').collect();
    c[col] = v;
    c.join(",")
}
