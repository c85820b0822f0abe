//! Seeded mutation fuzzer over the shipped worlds, vessel and sweep files (issue 14).
//!
//! Each case takes one corpus file (worlds/*.ron, vessels/*.ron, worlds/sweep-*.ron and
//! the extra seeds in tests/fuzz/), applies one to three seeded mutations (dropped or
//! duplicated tokens, extreme numbers, swapped enum variants, truncation, line and
//! bracket edits, hostile strings) and runs the release binary on it inside a temporary
//! copy of the repository layout, so relative references (vessels, sweep bases, grids)
//! keep working. Every case runs `check` (sweeps: `sweep` on a shard with no jobs); every
//! `PLATOON_FUZZ_RUN_EVERY`-th case also runs a short `run --quiet --json --out` (t_end
//! capped at 1 s; sweeps: one job). A case fails on a panic, a signal (an allocation
//! abort included), a hang past the per-case budget, a non-finite number in a successful
//! output (stdout, or any file of `--out`), or an exit code other than 0, 1, 2 (3 only
//! with `--fail-on-contact`). Failing cases are minimised by dropping mutation steps,
//! printed, and saved with a report under target/tmp/fuzz/.
//!
//! Environment: PLATOON_FUZZ_CASES (default 3000), PLATOON_FUZZ_SEED (14),
//! PLATOON_FUZZ_RUN_EVERY (5), PLATOON_FUZZ_TIMEOUT_S (CPU seconds, 5; runs and sweeps
//! get twice; a child is also killed after six times its budget of wall time),
//! PLATOON_FUZZ_THREADS (2), PLATOON_FUZZ_MEM_MB (address-space limit per child, 4096).

use std::collections::BTreeMap;
use std::ffi::OsString;
use std::fmt::Write as _;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

// ---------------------------------------------------------------- configuration

struct Config {
    cases: usize,
    seed: u64,
    run_every: usize,
    budget: Duration,
    threads: usize,
    mem_mb: u64,
}

fn env_num(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v:?} is not a non-negative integer")),
        Err(_) => default,
    }
}

impl Config {
    fn from_env() -> Config {
        Config {
            cases: env_num("PLATOON_FUZZ_CASES", 3000) as usize,
            seed: env_num("PLATOON_FUZZ_SEED", 14),
            run_every: env_num("PLATOON_FUZZ_RUN_EVERY", 5).max(1) as usize,
            budget: Duration::from_secs(env_num("PLATOON_FUZZ_TIMEOUT_S", 5).max(1)),
            threads: env_num("PLATOON_FUZZ_THREADS", 2).max(1) as usize,
            mem_mb: env_num("PLATOON_FUZZ_MEM_MB", 4096).max(64),
        }
    }
}

// ---------------------------------------------------------------- random numbers

/// SplitMix64: tiny, seedable, the same on every platform.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in 0..n (n > 0).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }
    fn chance(&mut self, num: u64, den: u64) -> bool {
        self.next() % den < num
    }
}

fn mix(a: u64, b: u64) -> u64 {
    Rng::new(a ^ b.wrapping_mul(0xD6E8_FEB8_6659_FD93)).next()
}

// ---------------------------------------------------------------- RON tokens

#[derive(Clone, Copy, PartialEq, Debug)]
enum Kind {
    Ident,
    Number,
    Str,
    Punct,
}

#[derive(Clone, Copy, Debug)]
struct Tok {
    kind: Kind,
    start: usize,
    end: usize,
}

/// A forgiving RON lexer: comments and whitespace are skipped, anything unknown is a
/// one-character punctuation token, so it works on already-mutated text.
fn tokens(s: &str) -> Vec<Tok> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if b[i..].starts_with(b"//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if b[i..].starts_with(b"/*") {
            i = s[i + 2..].find("*/").map_or(b.len(), |k| i + 2 + k + 2);
        } else if c == b'"' {
            let start = i;
            i += 1;
            while i < b.len() && b[i] != b'"' {
                i += if b[i] == b'\\' { 2 } else { 1 };
            }
            i = (i + 1).min(b.len());
            out.push(Tok {
                kind: Kind::Str,
                start,
                end: i,
            });
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push(Tok {
                kind: Kind::Ident,
                start,
                end: i,
            });
        } else if c.is_ascii_digit()
            || ((c == b'-' || c == b'+' || c == b'.') && b.get(i + 1).is_some_and(|d| d.is_ascii_digit() || *d == b'.'))
        {
            let start = i;
            i += 1;
            while i < b.len() {
                let d = b[i];
                let exp_sign = (d == b'-' || d == b'+') && matches!(b[i - 1], b'e' | b'E');
                if d.is_ascii_alphanumeric() || d == b'.' || d == b'_' || exp_sign {
                    i += 1;
                } else {
                    break;
                }
            }
            out.push(Tok {
                kind: Kind::Number,
                start,
                end: i,
            });
        } else {
            let len = s[i..].chars().next().map_or(1, char::len_utf8);
            out.push(Tok {
                kind: Kind::Punct,
                start: i,
                end: i + len,
            });
            i += len;
        }
    }
    out
}

fn splice(s: &str, start: usize, end: usize, with: &str) -> String {
    let mut t = String::with_capacity(s.len() + with.len());
    t.push_str(&s[..start]);
    t.push_str(with);
    t.push_str(&s[end..]);
    t
}

fn short(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let head: String = s.chars().take(n).collect();
        format!("{head}… ({} bytes)", s.len())
    }
}

// ---------------------------------------------------------------- mutations

/// Numbers that stress ranges, products, squares and integer widths.
const EXTREME: &[&str] = &[
    "1e308",
    "-1e308",
    "1e-308",
    "-1e-308",
    "1e20",
    "-1e20",
    "1e300",
    "1e-300",
    "1e9",
    "1e12",
    "1e16",
    "1e6",
    "0",
    "0.0",
    "-0.0",
    "-0",
    "-1",
    "1",
    "1.5",
    "2147483648",
    "4294967296",
    "-2147483649",
    "9223372036854775807",
    "9223372036854775808",
    "18446744073709551615",
    "18446744073709551616",
    "340282366920938463463374607431768211456",
    "5e-324",
    "1e309",
    "-1e309",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "+inf",
    "infinity",
    "1e",
    "-",
    "0x10",
    "1_000",
    "1e+308",
    "3.4028236e38",
    "1.1754942e-38",
];

/// Enum variants that can stand in for one another.
const FAMILIES: &[&[&str]] = &[
    &["Circle", "Lemniscate", "Lissajous3d", "Expression", "Waypoints"],
    &["Explicit", "Random"],
    &["Dgvf", "FixedOrdering", "DgvfObserver"],
    &["Ring", "Chain", "Complete", "Edges"],
    &["Exact", "Distributed"],
    &["Auto", "Increasing", "Decreasing"],
    &["All", "Only"],
    &["Constant", "Sinusoid"],
    &["SingleIntegrator", "Pool"],
    &["Uniform", "Shear", "Vortex", "Gust", "Grid"],
    &["Box", "Points"],
    &["Shape", "Vessel"],
    &["List", "Range"],
    &["Some", "None"],
    &["true", "false"],
];

/// Strings for any string field: paths, names, and expressions.
const STRINGS: &[&str] = &[
    "",
    "/",
    ".",
    "..",
    "nonexistent.ron",
    "../worlds",
    "../vessels/huster-0.3.ron",
    "pool-circle.ron",
    "sweep-si-disturbance.ron",
    "fuzz-current.csv",
    "a,b",
    "with \\\"quote",
    "cos(ω)",
    "w",
    "1",
    "cos(w)",
    "1e308*cos(w)",
    "1e-308*cos(w)",
    "cos(w)/0",
    "sqrt(-1)",
    "ln(0)",
    "w/0",
    "cos(w)^1e308",
    "(cos(w))^0.5",
    "atan(tan(w))",
    "sqrt(cos(w)^2)",
    "cos(1e308*w)",
    "exp(w)",
    "exp(exp(exp(w)))",
    "a",
];

fn family_of(word: &str) -> Option<&'static [&'static str]> {
    FAMILIES.iter().copied().find(|f| f.contains(&word))
}

/// A hostile expression of `n` terms or depth `n`.
fn long_expression(rng: &mut Rng) -> (String, String) {
    let n = *rng.pick(&[10usize, 200, 2000, 30000]);
    match rng.below(4) {
        0 => (
            "cos(w)".to_string() + &"+0*w".repeat(n),
            format!("cos(w)+0*w… ({n} terms)"),
        ),
        1 => (
            "cos(w)".to_string() + &"*1".repeat(n),
            format!("cos(w)*1… ({n} factors)"),
        ),
        2 => (
            "(".repeat(n) + "cos(w)" + &")".repeat(n),
            format!("cos(w) in {n} parentheses"),
        ),
        _ => ("-".repeat(n) + "cos(w)", format!("cos(w) under {n} unary minuses")),
    }
}

/// One mutation step: a pure function of (text, seed), so a step can be dropped and the
/// others replayed when minimising.
fn mutate(text: &str, seed: u64) -> (String, String) {
    let mut rng = Rng::new(seed);
    let toks = tokens(text);
    if toks.is_empty() {
        return (format!("{text}x"), "append `x`".into());
    }
    let of = |k: Kind| -> Vec<Tok> { toks.iter().copied().filter(|t| t.kind == k).collect() };
    // "N, in FIELD": the line and the nearest field name before `pos`
    let line_of = |pos: usize| {
        let line = text[..pos].matches('\n').count() + 1;
        let field = toks
            .windows(2)
            .rev()
            .find(|w| w[0].start < pos && w[0].kind == Kind::Ident && &text[w[1].start..w[1].end] == ":")
            .map_or("(top)", |w| &text[w[0].start..w[0].end]);
        format!("{line}, in {field}")
    };
    for _ in 0..8 {
        match rng.below(100) {
            0..=11 => {
                let t = *rng.pick(&toks);
                let s = &text[t.start..t.end];
                return (
                    splice(text, t.start, t.end, ""),
                    format!("drop token `{}` (line {})", short(s, 40), line_of(t.start)),
                );
            }
            12..=21 => {
                let t = *rng.pick(&toks);
                let s = &text[t.start..t.end];
                let with = format!("{s} {s}");
                return (
                    splice(text, t.start, t.end, &with),
                    format!("duplicate token `{}` (line {})", short(s, 40), line_of(t.start)),
                );
            }
            22..=46 => {
                let nums = of(Kind::Number);
                if nums.is_empty() {
                    continue;
                }
                let t = *rng.pick(&nums);
                let with = *rng.pick(EXTREME);
                return (
                    splice(text, t.start, t.end, with),
                    format!(
                        "number `{}` → `{with}` (line {})",
                        &text[t.start..t.end],
                        line_of(t.start)
                    ),
                );
            }
            47..=54 => {
                let nums = of(Kind::Number);
                if nums.is_empty() {
                    continue;
                }
                let t = *rng.pick(&nums);
                let Ok(v) = text[t.start..t.end].replace('_', "").parse::<f64>() else {
                    continue;
                };
                let k = *rng.pick(&[3i32, 6, 9, 12, 16, 20, 100, 300, -3, -6, -9, -12, -16, -20, -100, -300]);
                let flip = rng.chance(1, 4);
                let w = if v == 0.0 { 10f64.powi(k) } else { v * 10f64.powi(k) };
                let w = if flip { -w } else { w };
                let with = if w.is_finite() {
                    format!("{w:e}")
                } else {
                    format!("{v}e{k}")
                };
                return (
                    splice(text, t.start, t.end, &with),
                    format!(
                        "number `{}` → `{with}` (×1e{k}{}, line {})",
                        &text[t.start..t.end],
                        if flip { ", sign flipped" } else { "" },
                        line_of(t.start)
                    ),
                );
            }
            55..=66 => {
                let swappable: Vec<Tok> = of(Kind::Ident)
                    .into_iter()
                    .filter(|t| family_of(&text[t.start..t.end]).is_some())
                    .collect();
                if swappable.is_empty() {
                    continue;
                }
                let t = *rng.pick(&swappable);
                let word = &text[t.start..t.end];
                let fam = family_of(word).unwrap_or(&[]);
                let others: Vec<&str> = fam.iter().copied().filter(|w| *w != word).collect();
                let with = *rng.pick(&others);
                return (
                    splice(text, t.start, t.end, with),
                    format!("variant `{word}` → `{with}` (line {})", line_of(t.start)),
                );
            }
            67..=70 => {
                let ids = of(Kind::Ident);
                if ids.len() < 2 {
                    continue;
                }
                let (a, b) = (*rng.pick(&ids), *rng.pick(&ids));
                let with = text[b.start..b.end].to_string();
                return (
                    splice(text, a.start, a.end, &with),
                    format!(
                        "identifier `{}` → `{with}` (line {})",
                        &text[a.start..a.end],
                        line_of(a.start)
                    ),
                );
            }
            71..=78 => {
                let mut at = rng.below(text.len().max(1));
                while !text.is_char_boundary(at) {
                    at -= 1;
                }
                return (
                    text[..at].to_string(),
                    format!("truncate at byte {at} of {}", text.len()),
                );
            }
            79..=84 => {
                let strs = of(Kind::Str);
                if strs.is_empty() {
                    continue;
                }
                let t = *rng.pick(&strs);
                let (with, what) = if rng.chance(1, 5) {
                    long_expression(&mut rng)
                } else {
                    let s = *rng.pick(STRINGS);
                    (s.to_string(), s.to_string())
                };
                return (
                    splice(text, t.start, t.end, &format!("\"{with}\"")),
                    format!(
                        "string {} → \"{what}\" (line {})",
                        &text[t.start..t.end],
                        line_of(t.start)
                    ),
                );
            }
            85..=99 => {
                let lines: Vec<&str> = text.split_inclusive('\n').collect();
                let code: Vec<usize> = (0..lines.len())
                    .filter(|&k| {
                        let l = lines[k].trim();
                        !l.is_empty() && !l.starts_with("//")
                    })
                    .collect();
                if code.is_empty() {
                    continue;
                }
                let k = *rng.pick(&code);
                let mut ls: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
                let what = match rng.below(5) {
                    0 => {
                        ls.remove(k);
                        format!("delete line {}", k + 1)
                    }
                    1 => {
                        let times = *rng.pick(&[1usize, 2, 10, 100]);
                        let l = if ls[k].ends_with('\n') {
                            ls[k].clone()
                        } else {
                            ls[k].clone() + "\n"
                        };
                        ls[k] = l.repeat(times + 1);
                        format!("repeat line {} {} more times", k + 1, times)
                    }
                    2 if k + 1 < ls.len() => {
                        ls.swap(k, k + 1);
                        format!("swap lines {} and {}", k + 1, k + 2)
                    }
                    3 => {
                        // empty a bracketed list that starts on this line
                        let Some(open) = ls[k].find('[') else { continue };
                        let rest = ls[k][open..].to_string();
                        let mut depth = 0;
                        let mut close = None;
                        for (j, ch) in rest.char_indices() {
                            match ch {
                                '[' => depth += 1,
                                ']' => {
                                    depth -= 1;
                                    if depth == 0 {
                                        close = Some(j);
                                        break;
                                    }
                                }
                                _ => {}
                            }
                        }
                        let Some(c) = close else { continue };
                        ls[k] = format!("{}[{}", &ls[k][..open], &rest[c..]);
                        format!("empty the list on line {}", k + 1)
                    }
                    _ => {
                        let t = *rng.pick(&toks);
                        let ch = *rng.pick(&["(", ")", "[", "]", ",", ":", "{", "}", "\"", "-"]);
                        return (
                            splice(text, t.start, t.start, ch),
                            format!(
                                "insert `{ch}` before `{}` (line {})",
                                short(&text[t.start..t.end], 40),
                                line_of(t.start)
                            ),
                        );
                    }
                };
                return (ls.concat(), what);
            }
            _ => unreachable!(),
        }
    }
    let t = toks[toks.len() / 2];
    (
        splice(text, t.start, t.end, ""),
        format!("drop token at line {}", line_of(t.start)),
    )
}

fn apply(text: &str, steps: &[u64]) -> (String, Vec<String>) {
    let mut t = text.to_string();
    let mut what = Vec::new();
    for &s in steps {
        let (n, w) = mutate(&t, s);
        t = n;
        what.push(w);
    }
    (t, what)
}

/// Cap t_end at 1 s, final_window_s at 0.5 s and rate_window_s (at most the final
/// window) at 0.25 s, so a run stays short.
fn cap_time(text: &str) -> String {
    let toks = tokens(text);
    let mut edits: Vec<(usize, usize, &str)> = Vec::new();
    for w in toks.windows(3) {
        let name = &text[w[0].start..w[0].end];
        let (limit, with) = match name {
            "t_end" => (1.0, "1.0"),
            "final_window_s" => (0.5, "0.5"),
            "rate_window_s" => (0.25, "0.25"),
            _ => continue,
        };
        if &text[w[1].start..w[1].end] != ":" {
            continue;
        }
        let v = &text[w[2].start..w[2].end];
        let keep = v.replace('_', "").parse::<f64>().is_ok_and(|x| x <= limit);
        if !keep && matches!(w[2].kind, Kind::Number | Kind::Ident) {
            edits.push((w[2].start, w[2].end, with));
        }
    }
    let mut t = text.to_string();
    for (a, b, with) in edits.into_iter().rev() {
        t = splice(&t, a, b, with);
    }
    t
}

// ---------------------------------------------------------------- corpus and layout

#[derive(Clone, Copy, PartialEq, Debug)]
enum FileKind {
    World,
    Vessel,
    Sweep,
}

struct Seed {
    name: String,
    kind: FileKind,
    text: String,
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("read {}: {e}", p.display()))
}

fn ron_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("list {}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    v.sort();
    v
}

fn corpus(root: &Path) -> Vec<Seed> {
    let mut out = Vec::new();
    for dir in [root.join("worlds"), root.join("tests/fuzz")] {
        for p in ron_files(&dir) {
            let name = p.file_name().unwrap_or_default().to_string_lossy().to_string();
            let kind = if name.starts_with("sweep-") {
                FileKind::Sweep
            } else {
                FileKind::World
            };
            out.push(Seed {
                name,
                kind,
                text: read(&p),
            });
        }
    }
    for p in ron_files(&root.join("vessels")) {
        // 6-DOF vehicle files (`Vehicle(..)`) are not pool vessels: a pool host world
        // would refuse them for their type, which says nothing about robustness
        if read(&p).lines().any(|l| l.starts_with("Vehicle(")) {
            continue;
        }
        out.push(Seed {
            name: p.file_name().unwrap_or_default().to_string_lossy().to_string(),
            kind: FileKind::Vessel,
            text: read(&p),
        });
    }
    out
}

/// A temporary repository layout: worlds/ (shipped worlds with short times, the fuzz
/// seeds, their grid CSV) and vessels/. Cases add uniquely named files and remove them.
fn layout(root: &Path, corpus: &[Seed]) -> tempfile::TempDir {
    let dir = tempfile::Builder::new()
        .prefix("platoon-fuzz-")
        .tempdir()
        .expect("temporary directory");
    let w = dir.path().join("worlds");
    let v = dir.path().join("vessels");
    std::fs::create_dir_all(&w).expect("worlds/");
    std::fs::create_dir_all(&v).expect("vessels/");
    for s in corpus {
        let (d, text) = match s.kind {
            FileKind::Vessel => (&v, s.text.clone()),
            _ => (&w, cap_time(&s.text)),
        };
        std::fs::write(d.join(&s.name), text).expect("write corpus copy");
    }
    // 6-DOF vehicle files are not seeds (see `corpus`), but tank worlds refer to them
    for p in ron_files(&root.join("vessels")) {
        let text = std::fs::read_to_string(&p).expect("read vehicle file");
        if text.lines().any(|l| l.starts_with("Vehicle(")) {
            std::fs::write(v.join(p.file_name().expect("file name")), text).expect("copy vehicle file");
        }
    }
    for e in std::fs::read_dir(root.join("tests/fuzz"))
        .expect("tests/fuzz")
        .flatten()
    {
        let p = e.path();
        if p.extension().is_some_and(|x| x != "ron") {
            std::fs::copy(&p, w.join(e.file_name())).expect("copy fuzz support file");
        }
    }
    dir
}

// ---------------------------------------------------------------- running the binary

/// User + system CPU time of a running process, from /proc (Linux; 100 ticks a second).
fn cpu_time(pid: u32) -> Option<Duration> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let rest = &stat[stat.rfind(')')? + 1..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // fields 14 and 15 of stat(5); `rest` starts at field 3
    let ticks: u64 = f.get(11)?.parse::<u64>().ok()? + f.get(12)?.parse::<u64>().ok()?;
    Some(Duration::from_millis(ticks * 10))
}

struct Exec {
    args: Vec<String>,
    cpu: Duration,
    code: Option<i32>,
    signal: Option<i32>,
    timed_out: bool,
    wall: Duration,
    stdout: String,
    stderr: String,
}

fn exec(cfg: &Config, cwd: &Path, tag: &str, args: &[String], budget: Duration) -> Exec {
    let out_f = cwd.join(format!("{tag}.stdout"));
    let err_f = cwd.join(format!("{tag}.stderr"));
    let stdout = std::fs::File::create(&out_f).expect("stdout file");
    let stderr = std::fs::File::create(&err_f).expect("stderr file");
    // `ulimit -v` so a runaway allocation aborts the child instead of swapping the host.
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg(format!("ulimit -v {} && exec \"$@\"", cfg.mem_mb * 1024))
        .arg("sh")
        .arg(env!("CARGO_BIN_EXE_platoon"))
        .args(args.iter().map(OsString::from))
        .current_dir(cwd)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(stderr);
    let started = Instant::now();
    let mut child = cmd.spawn().expect("spawn the platoon binary");
    let mut timed_out = false;
    let mut cpu = Duration::ZERO;
    let mut polls = 0u32;
    // The budget is CPU time (the machine is shared, wall time is not the program's),
    // with a wall-clock backstop for a child that sleeps or waits.
    let status = loop {
        match child.try_wait().expect("poll the child") {
            Some(s) => break s,
            None => {
                polls += 1;
                if polls.is_multiple_of(16) {
                    cpu = cpu_time(child.id()).unwrap_or(cpu);
                }
                if cpu > budget || started.elapsed() > budget * 6 {
                    timed_out = true;
                    let _ = child.kill();
                    break child.wait().expect("reap the killed child");
                }
                std::thread::sleep(Duration::from_millis(3));
            }
        }
    };
    let wall = started.elapsed();
    let text = |p: &Path| {
        let b = std::fs::read(p).unwrap_or_default();
        let _ = std::fs::remove_file(p);
        String::from_utf8_lossy(&b).into_owned()
    };
    Exec {
        args: args.to_vec(),
        cpu,
        code: status.code(),
        signal: status.signal(),
        timed_out,
        wall,
        stdout: text(&out_f),
        stderr: text(&err_f),
    }
}

// ---------------------------------------------------------------- findings

/// JSON keys whose value may be `null` (Option fields of the summary and assessment);
/// a `null` anywhere else is a NaN or an infinity that serde_json wrote as `null`.
const NULLABLE: &[&str] = &[
    "stopped",
    "convergence_time_s",
    "min_virtual_gap",
    "window_min_gap",
    "window_max_gap",
    "min_hull_clearance_m",
    "min_hull_clearance_pair",
    "min_hull_clearance_t",
    "min_wall_clearance_m",
    "end",
    "period",
    "path_length_m",
    "estimator",
    "hull_guarantee",
    "heading",
    "max_step",
    "observer",
];

/// Words that spell a non-finite float in Rust's, RON's and CSV output.
fn nonfinite_word(text: &str) -> Option<String> {
    for (ln, line) in text.lines().enumerate() {
        for w in line.split(|c: char| !(c.is_alphanumeric() || c == '_')) {
            if matches!(w, "NaN" | "nan" | "inf" | "Infinity" | "infinity" | "INF" | "NAN") {
                return Some(format!("`{w}` in line {}: {}", ln + 1, short(line.trim(), 160)));
            }
        }
    }
    None
}

fn json_nonfinite(v: &serde_json::Value, path: &str) -> Option<String> {
    use serde_json::Value;
    match v {
        Value::Null => {
            let key = path.rsplit('.').next().unwrap_or("");
            (!NULLABLE.contains(&key)).then(|| format!("null at {path}"))
        }
        Value::String(s) => nonfinite_word(s).map(|w| format!("{w} (string at {path})")),
        Value::Array(xs) => xs
            .iter()
            .enumerate()
            .find_map(|(k, x)| json_nonfinite(x, &format!("{path}[{k}]"))),
        Value::Object(m) => m.iter().find_map(|(k, x)| json_nonfinite(x, &format!("{path}.{k}"))),
        _ => None,
    }
}

/// A non-finite number in text that may be JSON.
fn scan_output(text: &str) -> Option<String> {
    let t = text.trim_start();
    if t.starts_with('{') || t.starts_with('[') {
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(t) {
            return json_nonfinite(&v, "$");
        }
    }
    nonfinite_word(text)
}

fn scan_dir(dir: &Path) -> Option<String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir).ok()?.flatten().map(|e| e.path()).collect();
    files.sort();
    for p in files {
        let ext = p
            .extension()
            .map(|x| x.to_string_lossy().to_string())
            .unwrap_or_default();
        if !matches!(ext.as_str(), "csv" | "json" | "ron" | "txt" | "id" | "html") {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(&p) else {
            continue;
        };
        let name = p.file_name().unwrap_or_default().to_string_lossy();
        let hit = if ext == "json" {
            match serde_json::from_str::<serde_json::Value>(&text) {
                Ok(v) => json_nonfinite(&v, "$"),
                Err(_) => nonfinite_word(&text),
            }
        } else if ext == "html" {
            None // replay pages are not written by these commands
        } else {
            nonfinite_word(&text)
        };
        if let Some(h) = hit {
            return Some(format!("{name}: {h}"));
        }
    }
    None
}

/// Failure classes, in report order.
const CLASSES: &[&str] = &["panic", "signal", "alloc-abort", "timeout", "non-finite", "exit-code"];

/// The failure of one command, or None.
fn judge(e: &Exec, out_dir: Option<&Path>, contact_flag: bool) -> Option<(&'static str, String)> {
    let tail = |s: &str| {
        let lines: Vec<&str> = s.lines().collect();
        lines[lines.len().saturating_sub(2)..].join(" | ")
    };
    if e.timed_out {
        return Some((
            "timeout",
            format!(
                "killed after {:.1} s CPU, {:.1} s wall",
                e.cpu.as_secs_f64(),
                e.wall.as_secs_f64()
            ),
        ));
    }
    // an allocation failure aborts (SIGABRT) after printing the backtrace hint
    if e.stderr.contains("memory allocation of") {
        return Some((
            "alloc-abort",
            format!(
                "exit {:?}, signal {:?}; {}",
                e.code,
                e.signal,
                short(&tail(&e.stderr), 300)
            ),
        ));
    }
    if e.code == Some(101) || e.stderr.contains("panicked") || e.stderr.contains("RUST_BACKTRACE") {
        return Some(("panic", short(&tail(&e.stderr), 300)));
    }
    if e.code.is_none() {
        return Some((
            "signal",
            format!("signal {:?}; {}", e.signal, short(&tail(&e.stderr), 300)),
        ));
    }
    let code = e.code.unwrap_or(-1);
    if !(matches!(code, 0..=2) || (code == 3 && contact_flag)) {
        return Some(("exit-code", format!("exit {code}; {}", short(&tail(&e.stderr), 300))));
    }
    if code == 0 {
        if let Some(h) = scan_output(&e.stdout) {
            return Some(("non-finite", format!("stdout: {h}")));
        }
    }
    if let Some(h) = out_dir.and_then(scan_dir) {
        return Some(("non-finite", format!("--out {h}")));
    }
    None
}

/// A simulating command: `run`, or `sweep` on a shard that holds a job.
fn is_run(args: &[String]) -> bool {
    args[0] == "run" || (args[0] == "sweep" && args.get(3).is_some_and(|a| a != "4000000000/4000000000"))
}

struct Step {
    exec: Exec,
    failure: Option<(&'static str, String)>,
}

/// What one case did.
struct Report {
    steps: Vec<Step>,
    /// Informational: `check` accepted the capped world that `run` refused.
    disagreement: Option<String>,
    /// Informational: a clean command that used more than 1 s of CPU.
    slow: Option<String>,
}

impl Report {
    fn failure(&self) -> Option<(&'static str, &Step)> {
        self.steps.iter().find_map(|s| s.failure.as_ref().map(|f| (f.0, s)))
    }
}

/// (case index, report, mutation descriptions, mutated text)
type Outcome = (usize, Report, Vec<String>, String);

struct Case<'a> {
    index: usize,
    seed: &'a Seed,
    steps: Vec<u64>,
    run: bool,
}

fn plan<'a>(cfg: &Config, corpus: &'a [Seed], index: usize) -> Case<'a> {
    let mut rng = Rng::new(mix(cfg.seed, index as u64));
    let of = |k: FileKind| -> Vec<&Seed> { corpus.iter().filter(|s| s.kind == k).collect() };
    let (worlds, vessels, sweeps) = (of(FileKind::World), of(FileKind::Vessel), of(FileKind::Sweep));
    // worlds 70 %, vessels 15 %, sweeps 15 %
    let r = rng.below(100);
    let pool = if r < 70 || (vessels.is_empty() && sweeps.is_empty()) {
        &worlds
    } else if (r < 85 && !vessels.is_empty()) || sweeps.is_empty() {
        &vessels
    } else {
        &sweeps
    };
    let seed = *rng.pick(pool);
    let n = match rng.below(10) {
        0..=5 => 1,
        6..=8 => 2,
        _ => 3,
    };
    let steps = (0..n).map(|_| rng.next()).collect();
    Case {
        index,
        seed,
        steps,
        run: index.is_multiple_of(cfg.run_every),
    }
}

/// Run one case (mutated `text` of `case.seed`) in the layout `dir`.
fn run_case(cfg: &Config, dir: &Path, case: &Case, text: &str, host: &BTreeMap<&str, String>) -> Report {
    let id = format!("fuzz-{}", case.index);
    let s = |x: &str| x.to_string();
    let mut steps = Vec::new();
    let mut disagreement = None;
    let mut cleanup: Vec<PathBuf> = Vec::new();
    let long = cfg.budget * 2;
    let world_rel = format!("worlds/{id}.ron");
    let out_rel = format!("out-{id}");
    let out_abs = dir.join(&out_rel);
    let push = |steps: &mut Vec<Step>, e: Exec, out: Option<&Path>, flag: bool| {
        let failure = judge(&e, out, flag);
        steps.push(Step { exec: e, failure });
    };
    match case.seed.kind {
        FileKind::World | FileKind::Vessel => {
            // a vessel is loaded through a host world that refers to the mutated copy
            let (check_text, run_text) = if case.seed.kind == FileKind::Vessel {
                let vessel_rel = format!("vessels/{id}.ron");
                std::fs::write(dir.join(&vessel_rel), text).expect("write vessel");
                cleanup.push(dir.join(&vessel_rel));
                let which = if case.index.is_multiple_of(3) {
                    "contact-self-intersection.ron"
                } else {
                    "pool-circle.ron"
                };
                let h = host[which].replace("../vessels/huster-0.3.ron", &format!("../{vessel_rel}"));
                (h.clone(), h)
            } else {
                (text.to_string(), cap_time(text))
            };
            let p = dir.join(&world_rel);
            std::fs::write(&p, &check_text).expect("write world");
            cleanup.push(p.clone());
            let mut args = vec![s("check"), world_rel.clone()];
            if case.index % 2 == 1 {
                args.push(s("--json"));
            }
            let e = exec(cfg, dir, &id, &args, cfg.budget);
            push(&mut steps, e, None, false);
            if case.run && steps[0].failure.is_none() {
                std::fs::write(&p, &run_text).expect("write capped world");
                let check_code = if run_text != check_text {
                    let e = exec(cfg, dir, &id, &[s("check"), world_rel.clone()], cfg.budget);
                    let c = e.code;
                    push(&mut steps, e, None, false);
                    c
                } else {
                    steps[0].exec.code
                };
                let contact = case.index % 10 == 5;
                let mut args = vec![
                    s("run"),
                    world_rel.clone(),
                    s("--quiet"),
                    s("--json"),
                    s("--out"),
                    out_rel.clone(),
                ];
                if contact {
                    args.push(s("--fail-on-contact"));
                }
                if steps.iter().all(|s| s.failure.is_none()) {
                    let e = exec(cfg, dir, &id, &args, long);
                    if check_code == Some(0) && e.code == Some(2) {
                        disagreement = Some(short(e.stderr.lines().next().unwrap_or(""), 200));
                    }
                    push(&mut steps, e, Some(&out_abs), contact);
                }
            }
        }
        FileKind::Sweep => {
            let p = dir.join(&world_rel);
            std::fs::write(&p, text).expect("write sweep");
            cleanup.push(p);
            // a shard far beyond the job count: load and validate only
            let none = s("4000000000/4000000000");
            let args = vec![
                s("sweep"),
                world_rel.clone(),
                s("--shard"),
                none,
                s("--threads"),
                s("1"),
                s("--quiet"),
                s("--out"),
                out_rel.clone(),
            ];
            let e = exec(cfg, dir, &id, &args, cfg.budget);
            push(&mut steps, e, Some(&out_abs), false);
            let jobs: Option<u64> = std::fs::read_to_string(out_abs.join("sweep.id"))
                .ok()
                .and_then(|t| t.split_whitespace().nth(1).and_then(|n| n.parse().ok()));
            if case.run && steps[0].failure.is_none() {
                if let Some(n) = jobs.filter(|n| (1..4_000_000_000).contains(n)) {
                    let _ = std::fs::remove_dir_all(&out_abs);
                    // the first job (a case) or the last (a bisection when thresholds are set)
                    let k = if case.index.is_multiple_of(2) { 1 } else { n };
                    let mut a = args.clone();
                    a[3] = format!("{k}/4000000000");
                    let e = exec(cfg, dir, &id, &a, long);
                    push(&mut steps, e, Some(&out_abs), false);
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&out_abs);
    for p in cleanup {
        let _ = std::fs::remove_file(p);
    }
    let slow = steps
        .iter()
        .find(|s| s.failure.is_none() && s.exec.cpu > Duration::from_secs(1))
        .map(|s| {
            format!(
                "{:.1} s CPU, {:.1} s wall: platoon {}",
                s.exec.cpu.as_secs_f64(),
                s.exec.wall.as_secs_f64(),
                s.exec.args.join(" ")
            )
        });
    Report {
        steps,
        disagreement,
        slow,
    }
}

/// Lines that differ between `a` and `b` (common head and tail trimmed).
fn diff(a: &str, b: &str) -> String {
    let (la, lb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    let head = la.iter().zip(&lb).take_while(|(x, y)| x == y).count();
    let tail = la[head..]
        .iter()
        .rev()
        .zip(lb[head..].iter().rev())
        .take_while(|(x, y)| x == y)
        .count();
    let mut s = String::new();
    let (ra, rb) = (&la[head..la.len() - tail], &lb[head..lb.len() - tail]);
    for (k, l) in ra.iter().enumerate().take(12) {
        let _ = writeln!(s, "    -{:>4} {}", head + k + 1, short(l, 200));
    }
    if ra.len() > 12 {
        let _ = writeln!(s, "    -     … {} more lines", ra.len() - 12);
    }
    for (k, l) in rb.iter().enumerate().take(12) {
        let _ = writeln!(s, "    +{:>4} {}", head + k + 1, short(l, 200));
    }
    if rb.len() > 12 {
        let _ = writeln!(s, "    +     … {} more lines", rb.len() - 12);
    }
    if ra.is_empty() && rb.is_empty() {
        s.push_str("    (only whitespace or line ends differ)\n");
    }
    s
}

struct Failure {
    index: usize,
    file: String,
    class: &'static str,
    what: Vec<String>,
    text: String,
    original: String,
    command: String,
    code: Option<i32>,
    detail: String,
    stderr_tail: String,
    minimised: bool,
}

fn failure_of(case: &Case, what: Vec<String>, text: String, r: &Report, minimised: bool) -> Option<Failure> {
    let (class, step) = r.failure()?;
    let lines: Vec<&str> = step.exec.stderr.lines().collect();
    Some(Failure {
        index: case.index,
        file: case.seed.name.clone(),
        class,
        what,
        text,
        original: case.seed.text.clone(),
        command: format!("platoon {}", step.exec.args.join(" ")),
        code: step.exec.code,
        detail: step.failure.as_ref().map(|f| f.1.clone()).unwrap_or_default(),
        stderr_tail: lines[lines.len().saturating_sub(4)..]
            .iter()
            .map(|l| short(l, 300))
            .collect::<Vec<_>>()
            .join("\n      "),
        minimised,
    })
}

/// Drop mutation steps one at a time while the case still fails in the same class.
fn minimise(
    cfg: &Config,
    dir: &Path,
    case: &Case,
    class: &str,
    host: &BTreeMap<&str, String>,
) -> Option<(Vec<String>, String, Report)> {
    let mut steps = case.steps.clone();
    let mut best = None;
    let mut k = 0;
    while steps.len() > 1 && k < steps.len() {
        let mut fewer = steps.clone();
        fewer.remove(k);
        let (text, what) = apply(&case.seed.text, &fewer);
        let c = Case {
            index: case.index,
            seed: case.seed,
            steps: fewer.clone(),
            run: case.run,
        };
        let r = run_case(cfg, dir, &c, &text, host);
        if r.failure().is_some_and(|(cl, _)| cl == class) {
            steps = fewer;
            best = Some((what, text, r));
        } else {
            k += 1;
        }
    }
    best
}

fn render(f: &Failure) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "[{}] case {} on {}{}: {}",
        f.class,
        f.index,
        f.file,
        if f.minimised { " (minimised)" } else { "" },
        f.detail
    );
    let _ = writeln!(s, "  mutations: {}", f.what.join("; "));
    let _ = writeln!(s, "  command:   {}   (exit {:?})", f.command, f.code);
    if !f.stderr_tail.is_empty() {
        let _ = writeln!(s, "  stderr:    {}", f.stderr_tail);
    }
    let _ = writeln!(s, "  diff against {}:", f.file);
    s.push_str(&diff(&f.original, &f.text));
    s
}

#[test]
fn mutated_inputs_never_crash_hang_or_print_non_finite_numbers() {
    let cfg = Config::from_env();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let corpus = corpus(root);
    assert!(
        corpus.iter().any(|s| s.kind == FileKind::Vessel) && corpus.iter().any(|s| s.kind == FileKind::Sweep),
        "the corpus needs worlds, a vessel and a sweep"
    );
    let tmp = layout(root, &corpus);
    let dir = tmp.path();
    let host: BTreeMap<&str, String> = ["pool-circle.ron", "contact-self-intersection.ron"]
        .into_iter()
        .map(|n| {
            (
                n,
                std::fs::read_to_string(dir.join("worlds").join(n)).expect("host world"),
            )
        })
        .collect();

    // The harness itself: every unmutated file is clean, checks and runs, else a finding
    // below could be the harness's fault.
    for (k, seed) in corpus.iter().enumerate() {
        let case = Case {
            index: 1_000_000_000 + k,
            seed,
            steps: vec![],
            run: true,
        };
        let r = run_case(&cfg, dir, &case, &seed.text, &host);
        for st in &r.steps {
            assert!(
                st.failure.is_none()
                    && (st.exec.code == Some(0)
                        || (st.exec.code == Some(3) && st.exec.args.iter().any(|a| a == "--fail-on-contact"))),
                "unmutated {} is not clean: platoon {} → exit {:?}, {:?}\n{}",
                seed.name,
                st.exec.args.join(" "),
                st.exec.code,
                st.failure,
                st.exec.stderr
            );
        }
        assert!(r.steps.len() >= 2, "unmutated {} was not run", seed.name);
    }

    let started = Instant::now();
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Outcome>> = Mutex::new(Vec::new());
    std::thread::scope(|sc| {
        for _ in 0..cfg.threads {
            sc.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= cfg.cases {
                    break;
                }
                let case = plan(&cfg, &corpus, i);
                let (text, what) = apply(&case.seed.text, &case.steps);
                let r = run_case(&cfg, dir, &case, &text, &host);
                results.lock().expect("results").push((i, r, what, text));
            });
        }
    });
    let mut results = results.into_inner().expect("results");
    results.sort_by_key(|r| r.0);
    let fuzz_wall = started.elapsed();

    let mut commands = 0usize;
    let mut runs = 0usize;
    let mut per_class: BTreeMap<&str, usize> = BTreeMap::new();
    let mut failures = Vec::new();
    let mut disagreements = Vec::new();
    let mut slow = Vec::new();
    for (i, r, what, text) in &results {
        commands += r.steps.len();
        runs += r.steps.iter().filter(|s| is_run(&s.exec.args)).count();
        let case = plan(&cfg, &corpus, *i);
        if let Some(d) = &r.disagreement {
            disagreements.push(format!("case {i} on {}: {} — {d}", case.seed.name, what.join("; ")));
        }
        if let Some(s) = &r.slow {
            slow.push(format!("case {i} on {}: {s}", case.seed.name));
        }
        if let Some(f) = failure_of(&case, what.clone(), text.clone(), r, false) {
            *per_class.entry(f.class).or_default() += 1;
            failures.push((case, f));
        }
    }
    // minimise the first two failures of each class (bounded cost)
    let mut shown: BTreeMap<&str, usize> = BTreeMap::new();
    let mut out = Vec::new();
    for (case, f) in failures {
        let n = shown.entry(f.class).or_default();
        *n += 1;
        let f = if *n <= 2 && case.steps.len() > 1 {
            match minimise(&cfg, dir, &case, f.class, &host) {
                Some((what, text, r)) => failure_of(&case, what, text, &r, true).unwrap_or(f),
                None => f,
            }
        } else {
            f
        };
        out.push(f);
    }

    let mut report = String::new();
    let _ = writeln!(
        report,
        "fuzz: {} cases (seed {}), {commands} commands of which {runs} runs, in {:.1} s on {} threads; budget {} s CPU per check, {} s per run",
        cfg.cases,
        cfg.seed,
        fuzz_wall.as_secs_f64(),
        cfg.threads,
        cfg.budget.as_secs(),
        cfg.budget.as_secs() * 2
    );
    for c in CLASSES {
        let _ = writeln!(report, "  {c:<12} {}", per_class.get(c).copied().unwrap_or(0));
    }
    let _ = writeln!(
        report,
        "  (informational) check accepted what run refused: {}; clean but over 1 s CPU: {}",
        disagreements.len(),
        slow.len()
    );
    let save = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz");
    let _ = std::fs::remove_dir_all(&save);
    let _ = std::fs::create_dir_all(&save);
    let mut full = report.clone();
    for f in &out {
        full.push('\n');
        full.push_str(&render(f));
        let _ = std::fs::write(save.join(format!("case-{}-{}", f.index, f.file)), &f.text);
    }
    full.push_str("\ncheck accepted, run refused:\n");
    for d in &disagreements {
        let _ = writeln!(full, "  {d}");
    }
    full.push_str("\nslow:\n");
    for d in &slow {
        let _ = writeln!(full, "  {d}");
    }
    let _ = std::fs::write(save.join("report.txt"), &full);
    eprintln!("{report}");
    if !out.is_empty() {
        let mut msg = report.clone();
        for f in &out {
            msg.push('\n');
            msg.push_str(&render(f));
        }
        let _ = writeln!(
            msg,
            "\nmutated files and the full report are in {} (each mutated file belongs in \
             worlds/ or vessels/ of the repository; sweeps refer to short-time copies of their base)",
            save.display()
        );
        panic!("{} of {} fuzz cases failed\n{msg}", out.len(), cfg.cases);
    }
}

// ---------------------------------------------------------------- hostile surfaces (issue 20)

/// Extreme and malformed values for a flag or a CSV cell.
const HOSTILE: &[&str] = &[
    "0", "-0", "1e-300", "-1e-300", "1e308", "-1e308", "NaN", "inf", "-inf", "abc", "", "0.5", "-0.5", "2", "1e3",
];

/// Seeded cases over the surfaces the world mutator does not reach: `trial` flags,
/// `identify` logs (cells replaced, rows dropped, duplicated or jumped), 6-DOF vehicle
/// files through a tank world, and special files (a FIFO, a device, links, a
/// directory) as every input and `--out`. Each is judged as the world cases are (no
/// panic, signal, hang, non-finite output, exit 0–2); a FIFO or link named as `--out`
/// must still be one afterwards. PLATOON_FUZZ_HOSTILE_CASES (default 300).
#[test]
fn hostile_surfaces_never_crash_hang_or_print_non_finite_numbers() {
    let cfg = Config::from_env();
    let cases = env_num("PLATOON_FUZZ_HOSTILE_CASES", 300) as usize;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::Builder::new()
        .prefix("platoon-hostile-")
        .tempdir()
        .expect("temporary directory");
    let dir = tmp.path();
    for d in ["worlds", "vessels"] {
        std::fs::create_dir_all(dir.join(d)).expect("layout");
    }
    for f in [
        "vessels/huster-0.3.ron",
        "vessels/bluerov2-heavy.ron",
        "worlds/tank-disturbance.ron",
        "worlds/si-circle.ron",
    ] {
        std::fs::write(dir.join(f), cap_time(&read(&root.join(f)))).expect("copy");
    }
    let s = |x: &str| x.to_string();
    // a short clean trial: the log identify cases mutate
    let e = exec(
        &cfg,
        dir,
        "seed",
        &[
            s("trial"),
            s("vessels/huster-0.3.ron"),
            s("--maneuver"),
            s("excitation"),
            s("--duration"),
            s("20"),
            s("--out"),
            s("ex"),
        ],
        cfg.budget * 4,
    );
    assert_eq!(e.code, Some(0), "seed trial: {}", e.stderr);
    let log = std::fs::read_to_string(dir.join("ex/trial.csv")).expect("trial.csv");
    let vehicle = read(&dir.join("vessels/bluerov2-heavy.ron"));
    let fifo = dir.join("fifo");
    assert!(
        Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success()),
        "mkfifo"
    );
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero-link")).expect("symlink");
    std::os::unix::fs::symlink("/dev/null", dir.join("null-link")).expect("symlink");
    let specials = ["fifo", "zero-link", "/dev/zero", "/dev/null", "worlds", "missing"];
    let maneuvers = [
        "turning-circle",
        "zigzag",
        "spiral",
        "reverse-spiral",
        "acceleration",
        "stopping",
        "free-decay",
        "excitation",
        "warp",
    ];
    let flags = [
        "--thrust",
        "--differential",
        "--angle",
        "--stop-thrust",
        "--hold",
        "--approach",
        "--duration",
        "--physics-hz",
        "--current",
        "--noise",
        "--seed",
    ];
    let mut failures = Vec::new();
    let mut rng = Rng::new(mix(cfg.seed, 20));
    for i in 0..cases {
        let id = format!("h{i}");
        let pick = |rng: &mut Rng, v: &[&str]| v[(rng.next() % v.len() as u64) as usize].to_string();
        let args: Vec<String> = match i % 4 {
            0 => {
                let mut a = vec![
                    s("trial"),
                    s("vessels/huster-0.3.ron"),
                    s("--maneuver"),
                    pick(&mut rng, &maneuvers),
                ];
                for _ in 0..1 + rng.next() % 3 {
                    let f = pick(&mut rng, &flags);
                    let v = pick(&mut rng, HOSTILE);
                    let v = if f == "--current" || f == "--noise" {
                        format!("{v},{}", pick(&mut rng, HOSTILE))
                    } else {
                        v
                    };
                    a.push(f);
                    a.push(v);
                }
                if !a.iter().any(|x| x == "--duration") {
                    a.extend([s("--duration"), s("5")]);
                }
                a
            }
            1 => {
                let mut lines: Vec<String> = log.lines().map(String::from).collect();
                for _ in 0..1 + rng.next() % 3 {
                    let r = 1 + (rng.next() % (lines.len() as u64 - 1)) as usize;
                    match rng.next() % 4 {
                        0 => {
                            let mut c: Vec<String> = lines[r].split(',').map(String::from).collect();
                            let k = (rng.next() % c.len() as u64) as usize;
                            c[k] = pick(&mut rng, HOSTILE);
                            lines[r] = c.join(",");
                        }
                        1 => {
                            lines.remove(r);
                        }
                        2 => {
                            let l = lines[r].clone();
                            lines.insert(r, l);
                        }
                        _ => {
                            for l in lines.iter_mut().skip(r) {
                                let mut c: Vec<String> = l.split(',').map(String::from).collect();
                                c[1] = c[1].parse::<f64>().map_or(c[1].clone(), |x| (x + 2.4).to_string());
                                *l = c.join(",");
                            }
                        }
                    }
                }
                std::fs::write(dir.join(format!("{id}.csv")), lines.join("\n") + "\n").expect("log");
                vec![
                    s("identify"),
                    format!("{id}.csv"),
                    s("--vessel"),
                    s("vessels/huster-0.3.ron"),
                ]
            }
            2 => {
                let (text, _) = mutate(&vehicle, mix(cfg.seed, i as u64));
                std::fs::write(dir.join(format!("vessels/{id}.ron")), text).expect("vehicle");
                let w =
                    read(&dir.join("worlds/tank-disturbance.ron")).replace("bluerov2-heavy.ron", &format!("{id}.ron"));
                std::fs::write(dir.join(format!("worlds/{id}.ron")), w).expect("tank world");
                vec![s("check"), format!("worlds/{id}.ron")]
            }
            _ => {
                let sp = pick(&mut rng, &specials);
                match rng.next() % 7 {
                    0 => vec![s("check"), sp],
                    1 => vec![s("run"), sp, s("--quiet")],
                    2 => vec![s("trial"), sp, s("--maneuver"), s("acceleration")],
                    3 => vec![s("identify"), sp],
                    4 => vec![s("replay"), sp],
                    5 => vec![s("identify"), s("ex/trial.csv"), s("--out"), sp],
                    _ => vec![s("run"), s("worlds/si-circle.ron"), s("--quiet"), s("--out"), sp],
                }
            }
        };
        let e = exec(&cfg, dir, &id, &args, cfg.budget);
        if let Some((class, msg)) = judge(&e, None, false) {
            failures.push(format!("case {i} [{class}] platoon {}: {msg}", args.join(" ")));
        }
        use std::os::unix::fs::FileTypeExt;
        let fifo_ok = std::fs::symlink_metadata(&fifo).is_ok_and(|m| m.file_type().is_fifo());
        let links_ok = ["zero-link", "null-link"]
            .iter()
            .all(|l| std::fs::symlink_metadata(dir.join(l)).is_ok_and(|m| m.file_type().is_symlink()));
        let null_ok = std::fs::symlink_metadata("/dev/null").is_ok_and(|m| m.file_type().is_char_device());
        assert!(
            fifo_ok && links_ok && null_ok,
            "case {i}: platoon {} replaced a special file",
            args.join(" ")
        );
        for p in [
            format!("{id}.csv"),
            format!("vessels/{id}.ron"),
            format!("worlds/{id}.ron"),
        ] {
            let _ = std::fs::remove_file(dir.join(p));
        }
    }
    eprintln!("hostile surfaces: {cases} cases, {} failures", failures.len());
    assert!(
        failures.is_empty(),
        "{} hostile cases failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
