//! `merge` trusts nothing: each shard row is checked as `sweep` would have written it
//! (header, width, types, ranges, the columns that identify the job), a row repeated
//! inside one shard is named as such, and `--out` may not be, contain or lie inside an
//! input.

mod common;
mod outdir_util;
use common::platoon;
use outdir_util::{complete, edit_line, reseal, set_field};

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

struct Shards {
    _dir: tempfile::TempDir,
    root: PathBuf,
    sweep: String,
}

impl Shards {
    fn d(&self, n: &str) -> PathBuf {
        self.root.join(n)
    }
    fn merge(&self, shards: &[&Path], out: &Path) -> (Option<i32>, String) {
        let mut a = vec!["merge".to_string(), self.sweep.clone()];
        a.extend(shards.iter().map(|s| s.to_str().unwrap().to_string()));
        a.extend(["--out".into(), out.to_str().unwrap().into()]);
        let a: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
        let t = Instant::now();
        let o = platoon(&a);
        assert!(t.elapsed() < Duration::from_secs(2), "merge took {:?}", t.elapsed());
        (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
    }
}

fn shards() -> Shards {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().to_path_buf();
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/si-circle.ron");
    let s = root.join("s.ron");
    std::fs::write(
        &s,
        format!(
            "Sweep(name: \"m\", base: {:?}, current_speed: List([0.0, 0.5]), seeds: [0, 1], thresholds: (max_speed: 1.0, tolerance: 0.25))",
            base.to_str().unwrap()
        ),
    )
    .unwrap();
    let sweep = s.to_str().unwrap().to_string();
    for k in 1..=2 {
        let out = root.join(format!("shard{k}"));
        let o = platoon(&[
            "sweep",
            &sweep,
            "--quiet",
            "--shard",
            &format!("{k}/2"),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    Shards { _dir: dir, root, sweep }
}

#[test]
fn merge_refuses_damaged_rows_with_file_and_line() {
    let s = shards();
    let (a, b) = (s.d("shard1"), s.d("shard2"));
    let (code, err) = s.merge(&[&a, &b], &s.d("merged"));
    assert_eq!(code, Some(0), "{err}");
    let good = std::fs::read(a.join("results.csv")).unwrap();
    // results.csv header: case,controller,kind,speed_m_s,direction_deg,seed,perturbation,
    // path_convergence(7),…,platoon(11),contacts(12),success(13),convergence_time_s(14),
    // final_max_abs_phi_m(15),final_rms_phi_m(16),min_hull_clearance_m(17),stopped(18),
    // start_fingerprint(19)
    type Edit = Box<dyn Fn(&str) -> String>;
    let cases: Vec<(Edit, &str)> = vec![
        (
            Box::new(|l| set_field(l, 7, "NaN")),
            "`path_convergence`: `NaN` must be 0 or 1",
        ),
        (Box::new(|l| format!("{l},extra")), "21 fields, the header has 20"),
        (
            Box::new(|l| set_field(l, 15, "NaN")),
            "`final_max_abs_phi_m`: `NaN` must be a finite number",
        ),
        (Box::new(|l| set_field(l, 16, "inf")), "`final_rms_phi_m`: `inf`"),
        (Box::new(|l| set_field(l, 12, "-1")), "`contacts`: `-1` is not a count"),
        (Box::new(|l| set_field(l, 3, "0.25")), "does not match job"),
        (Box::new(|l| set_field(l, 0, "99")), "job 99 does not belong"),
        (
            Box::new(|l| {
                let flipped = if l.split(',').nth(13) == Some("1") { "0" } else { "1" };
                set_field(l, 13, flipped)
            }),
            "does not follow the sweep's success definition",
        ),
    ];
    for (edit, want) in cases {
        std::fs::write(a.join("results.csv"), &good).unwrap();
        edit_line(&a.join("results.csv"), 2, |l| edit(l));
        reseal(&a);
        let (code, err) = s.merge(&[&a, &b], &s.d("merged"));
        assert_eq!(code, Some(2), "{want}: {err}");
        assert!(err.contains("results.csv:2:") && err.contains(want), "{want}: {err}");
        assert!(!err.contains("panicked"));
    }
    // a threshold beyond the bracket, and a NaN threshold
    std::fs::write(a.join("results.csv"), &good).unwrap();
    let tgood = std::fs::read(a.join("thresholds.csv")).unwrap();
    for (v, want) in [
        ("NaN", "must be a finite number"),
        ("7.5", "above the sweep's max_speed"),
    ] {
        std::fs::write(a.join("thresholds.csv"), &tgood).unwrap();
        edit_line(&a.join("thresholds.csv"), 2, |l| set_field(l, 5, v));
        reseal(&a);
        let (code, err) = s.merge(&[&a, &b], &s.d("merged"));
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains("thresholds.csv:2:") && err.contains(want), "{v}: {err}");
    }
    // an edit without resealing is caught by the manifest
    std::fs::write(a.join("thresholds.csv"), &tgood).unwrap();
    reseal(&a);
    edit_line(&a.join("results.csv"), 2, |l| {
        let flipped = if l.split(',').nth(7) == Some("1") { "0" } else { "1" };
        set_field(l, 7, flipped)
    });
    let (code, err) = s.merge(&[&a, &b], &s.d("merged"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("results.csv") && err.contains("manifest.json"), "{err}");
}

#[test]
fn a_row_repeated_within_one_shard_is_named_as_such() {
    let s = shards();
    let (a, b) = (s.d("shard1"), s.d("shard2"));
    let p = a.join("results.csv");
    let text = std::fs::read_to_string(&p).unwrap();
    let second = text.lines().nth(1).unwrap().to_string();
    std::fs::write(&p, format!("{text}{second}\n")).unwrap();
    reseal(&a);
    let (code, err) = s.merge(&[&a, &b], &s.d("merged"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("appears twice in this shard (first on line 2)"), "{err}");
    assert!(!err.contains("more than one shard"), "{err}");
    // the same shard given twice: a job in two shards, named
    std::fs::write(&p, &text).unwrap();
    reseal(&a);
    let (code, err) = s.merge(&[&a, &a, &b], &s.d("merged"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("appears in two shards"), "{err}");
}

#[test]
fn out_may_not_be_contain_or_lie_inside_an_input() {
    let s = shards();
    let (a, b) = (s.d("shard1"), s.d("shard2"));
    let before = std::fs::read(a.join("results.csv")).unwrap();
    let dotted = a.join("..").join("shard1");
    for out in [a.clone(), dotted, a.join("sub"), s.root.clone()] {
        let (code, err) = s.merge(&[&a, &b], &out);
        assert_eq!(code, Some(2), "{}: {err}", out.display());
        // the root also holds the sweep file, which may be named first
        assert!(
            err.contains("--out") && (err.contains("shard") || err.contains("sweep file")),
            "{err}"
        );
    }
    assert_eq!(std::fs::read(a.join("results.csv")).unwrap(), before);
    assert!(complete(&a) && !a.join("sub").exists());
    let (code, err) = s.merge(&[&a, &b], &s.d("merged"));
    assert_eq!(code, Some(0), "{err}");
    assert!(complete(&s.d("merged")));
}
