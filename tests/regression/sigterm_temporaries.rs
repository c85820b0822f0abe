//! SIGTERM during a run's writes left 45–71 MB hidden temporary files, and a kill
//! between renames mixed a new trajectory.csv with an old summary.json. Now a signal
//! mid-write removes the temporaries and leaves the previous outputs (or, if it came
//! after the swap, complete new ones).

use crate::common::platoon;
use crate::outdir_util::{complete, entries, hidden};

use std::path::Path;
use std::time::{Duration, Instant};

fn run(world: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut a = vec!["run", world, "--quiet", "--out", out.to_str().unwrap()];
    a.extend_from_slice(extra);
    platoon(&a)
}

/// Start `platoon run WORLD --out OUT`, wait until it stages its files, send `sig`.
fn kill_mid_write(world: &Path, out: &Path, sig: i32) -> (bool, std::process::ExitStatus) {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_platoon"))
        .args([
            "run",
            world.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let parent = out.parent().unwrap();
    let t = Instant::now();
    let mut seen = false;
    while t.elapsed() < Duration::from_secs(120) {
        if hidden(parent).iter().any(|n| n.contains("platoon-tmp")) {
            seen = true;
            break;
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_micros(300));
    }
    // SAFETY: the child's pid, a plain signal number
    unsafe {
        libc::kill(child.id() as i32, sig);
    }
    (seen, child.wait().unwrap())
}

fn long_world(dir: &Path) -> std::path::PathBuf {
    // 100 vessels, 60 s at 20 Hz: a 35 MB trajectory.csv takes a while to write
    let text = std::fs::read_to_string("worlds/basin-100.ron")
        .unwrap()
        .replace("sample_rate_hz: 2.0", "sample_rate_hz: 20.0")
        .replace("../vessels/", &format!("{}/vessels/", env!("CARGO_MANIFEST_DIR")));
    let w = dir.join("long.ron");
    std::fs::write(&w, text).unwrap();
    w
}

#[test]
fn sigterm_or_sigint_mid_write_leaves_no_temporaries_and_the_previous_outputs() {
    use std::os::unix::process::ExitStatusExt;
    let d = tempfile::tempdir().unwrap();
    let work = d.path().join("work");
    std::fs::create_dir(&work).unwrap();
    let world = long_world(d.path());
    let out = work.join("o");
    assert!(run("worlds/si-circle.ron", &out, &[]).status.success());
    let before: Vec<(String, Vec<u8>)> = entries(&out)
        .into_iter()
        .map(|n| (n.clone(), std::fs::read(out.join(&n)).unwrap()))
        .collect();
    for sig in [libc::SIGTERM, libc::SIGINT] {
        let (seen, status) = kill_mid_write(&world, &out, sig);
        assert!(seen, "signal {sig}: the run never staged its outputs ({status:?})");
        assert!(
            status.signal() == Some(sig) || status.code() == Some(128 + sig),
            "signal {sig}: {status:?}"
        );
        assert!(
            hidden(&work).is_empty(),
            "signal {sig}: temporaries left: {:?}",
            hidden(&work)
        );
        let now: Vec<(String, Vec<u8>)> = entries(&out)
            .into_iter()
            .map(|n| (n.clone(), std::fs::read(out.join(&n)).unwrap()))
            .collect();
        // either the previous outputs, byte for byte, or complete new ones
        if now != before {
            assert!(
                complete(&out),
                "signal {sig}: a mixed or partial directory: {:?}",
                entries(&out)
            );
            println!("signal {sig} came after the swap: the new outputs are complete");
            return;
        }
    }
    // the old directory still reads as a complete run
    assert!(complete(&out));
    assert!(platoon(&["replay", out.to_str().unwrap()]).status.success());
}
