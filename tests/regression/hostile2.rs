//! Regressions of issue 20 (hostile input, second round), one module per finding. Each
//! runs the command line (or the library) as a user would and checks that the error
//! names the file, field or row, and that nothing outside platoon's outputs changed.

use crate::common::platoon;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// A path as a test argument.
fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Make a FIFO at `p` (with the system's mkfifo, as a user would).
fn mkfifo(p: &Path) {
    let st = Command::new("mkfifo").arg(p).status().expect("run mkfifo");
    assert!(st.success(), "mkfifo {}", p.display());
}

fn is_fifo(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_fifo())
}

fn is_link(p: &Path) -> bool {
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_symlink())
}

/// Run `platoon ARGS`, killed if it has not ended after a generous minute (a hang
/// guard, not a timing check: the finding was a read that never returned).
fn platoon_bounded(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_platoon"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run the platoon binary");
    for _ in 0..600 {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("collect output");
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    // ignored: the child is being killed because it hung
    let _ = child.kill();
    panic!("platoon {args:?} did not return (blocked on a read?)");
}

/// A short excitation trial in `dir/ex` (trial.csv, trial.json).
fn trial_dir(dir: &Path) -> PathBuf {
    let out = dir.join("ex");
    let o = platoon(&[
        "trial",
        "vessels/huster-0.3.ron",
        "--maneuver",
        "excitation",
        "--duration",
        "30",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    out
}

/// Finding 1: outputs never replace a device, FIFO or link, nor an input.
mod outputs {
    use super::*;

    #[test]
    fn identify_out_on_a_fifo_or_link_is_refused_and_both_stay() {
        let dir = tempfile::tempdir().unwrap();
        let ex = trial_dir(dir.path());
        let fifo = dir.path().join("fifo");
        mkfifo(&fifo);
        let link = dir.path().join("link");
        std::os::unix::fs::symlink("/dev/full", &link).unwrap();
        let log = ex.join("trial.csv");
        for (out, kind) in [(&fifo, "a FIFO"), (&link, "a symbolic link")] {
            let o = platoon(&["identify", s(&log), "--out", s(out)]);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{err}");
            assert!(
                err.contains(&format!("{}: --out: exists and is {kind}", out.display())),
                "{err}"
            );
        }
        assert!(is_fifo(&fifo), "the FIFO was replaced");
        assert!(is_link(&link), "the link was replaced");
        assert_eq!(std::fs::read_link(&link).unwrap(), Path::new("/dev/full"));
    }

    #[test]
    fn identify_out_on_dev_full_is_refused() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let ex = trial_dir(dir.path());
        let o = platoon(&["identify", s(&ex.join("trial.csv")), "--out", "/dev/full"]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains("/dev/full: --out: exists and is a character device"),
            "{err}"
        );
        let md = std::fs::symlink_metadata("/dev/full").unwrap();
        assert!(md.file_type().is_char_device(), "/dev/full is no longer a device");
    }

    #[test]
    fn directory_outs_on_a_link_are_refused_for_every_subcommand() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real");
        std::fs::create_dir(&real).unwrap();
        let link = dir.path().join("link");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        let fifo = dir.path().join("fifo");
        mkfifo(&fifo);
        for out in [&link, &fifo] {
            for args in [
                vec!["run", "worlds/si-circle.ron", "--quiet", "--out", s(out)],
                vec![
                    "trial",
                    "vessels/huster-0.3.ron",
                    "--maneuver",
                    "acceleration",
                    "--out",
                    s(out),
                ],
                vec![
                    "sweep",
                    "worlds/sweep-si-disturbance.ron",
                    "--shard",
                    "1/100000",
                    "--quiet",
                    "--out",
                    s(out),
                ],
            ] {
                let o = platoon(&args);
                let err = stderr(&o);
                assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
                assert!(err.contains("--out: exists and is a"), "{args:?}: {err}");
            }
        }
        assert!(is_link(&link) && is_fifo(&fifo));
        assert_eq!(
            std::fs::read_dir(&real).unwrap().count(),
            0,
            "the link's directory was written"
        );
    }

    #[test]
    fn run_out_holding_the_world_file_is_refused_and_the_world_kept() {
        let dir = tempfile::tempdir().unwrap();
        let w = dir.path().join("world.ron");
        let text = std::fs::read_to_string("worlds/si-circle.ron").unwrap();
        std::fs::write(&w, &text).unwrap();
        let o = platoon(&["run", s(&w), "--quiet", "--out", s(dir.path())]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("--out: holds the world file"), "{err}");
        assert_eq!(std::fs::read_to_string(&w).unwrap(), text);
    }
}

/// Finding 2: every input is a regular file under a size limit, read with a bound.
mod reads {
    use super::*;

    #[test]
    fn devices_and_fifos_are_refused_by_every_reader() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        mkfifo(&fifo);
        for f in [Path::new("/dev/zero"), fifo.as_path()] {
            for args in [
                vec!["check", s(f)],
                vec!["run", s(f), "--quiet"],
                vec!["sweep", s(f), "--quiet", "--out", s(&dir.path().join("sw"))],
                vec!["trial", s(f), "--maneuver", "acceleration"],
                vec!["identify", s(f)],
            ] {
                let o = platoon_bounded(&args);
                let err = stderr(&o);
                assert!(matches!(o.status.code(), Some(1 | 2)), "{args:?}: {err}");
                assert!(
                    err.contains(&format!("{}: cannot read: is a", f.display())) && err.contains("not a regular file"),
                    "{args:?}: {err}"
                );
            }
        }
        assert!(is_fifo(&fifo));
    }

    #[test]
    fn a_grid_file_that_is_a_device_or_fifo_is_refused_by_check() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("grid.csv");
        mkfifo(&fifo);
        let root = env!("CARGO_MANIFEST_DIR");
        let text = std::fs::read_to_string("tests/fuzz/seed-pool-currents.ron")
            .unwrap()
            .replace(
                "\"../vessels/huster-0.3.ron\"",
                &format!("\"{root}/vessels/huster-0.3.ron\""),
            );
        for grid in ["/dev/zero", s(&fifo)] {
            let w = dir.path().join("w.ron");
            let with = text.replace("Grid(file: \"fuzz-current.csv\")", &format!("Grid(file: \"{grid}\")"));
            assert_ne!(with, text);
            std::fs::write(&w, with).unwrap();
            let o = platoon_bounded(&["check", s(&w)]);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{err}");
            assert!(err.contains(&format!("{grid}: cannot read: is a")), "{err}");
        }
    }

    #[test]
    fn a_file_over_the_input_limit_is_refused_naming_the_flag() {
        let dir = tempfile::tempdir().unwrap();
        let big = dir.path().join("big.ron");
        std::fs::write(&big, vec![b' '; 3 << 20]).unwrap();
        let o = platoon(&["check", s(&big), "--max-input-mb", "2"]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(
            err.contains("over the input limit of 2 MiB") && err.contains("--max-input-mb"),
            "{err}"
        );
        // raised, the same file is read (and then found empty of a world)
        let o = platoon(&["check", s(&big), "--max-input-mb", "4"]);
        assert!(!stderr(&o).contains("input limit"), "{}", stderr(&o));
    }

    #[test]
    fn replay_and_plot_refuse_a_run_file_linked_to_dev_zero() {
        let dir = tempfile::tempdir().unwrap();
        let run = dir.path().join("run");
        let o = platoon(&["run", "worlds/si-circle.ron", "--quiet", "--out", s(&run)]);
        assert!(o.status.success(), "{}", stderr(&o));
        let t = run.join("trajectory.csv");
        std::fs::remove_file(&t).unwrap();
        std::os::unix::fs::symlink("/dev/zero", &t).unwrap();
        for cmd in ["replay", "plot"] {
            let o = platoon_bounded(&[cmd, s(&run)]);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
            assert!(
                err.contains("trajectory.csv: cannot read: is a character device"),
                "{cmd}: {err}"
            );
        }
        assert!(is_link(&t));
    }
}

/// Findings 3 and 4: `check` judges the tank's currents and refuses what `run` cannot
/// simulate or what is physically absurd, naming the file and field.
mod check {
    use super::*;

    /// tank-disturbance.ron in `dir` with its vehicle copied beside it, both edited.
    fn tank(dir: &Path, vehicle: impl Fn(String) -> String, world: impl Fn(String) -> String) -> PathBuf {
        let v = std::fs::read_to_string("vessels/bluerov2-heavy.ron").unwrap();
        std::fs::write(dir.join("v.ron"), vehicle(v)).unwrap();
        let w = std::fs::read_to_string("worlds/tank-disturbance.ron")
            .unwrap()
            .replace("\"../vessels/bluerov2-heavy.ron\"", "\"v.ron\"");
        let p = dir.join("w.ron");
        std::fs::write(&p, world(w)).unwrap();
        p
    }

    fn refused(w: &Path, expect: &[&str]) {
        for cmd in ["check", "run"] {
            let o = platoon(&[cmd, s(w), "--quiet"][..if cmd == "run" { 3 } else { 2 }]);
            // check prints a failed condition in its report, other refusals on stderr
            let err = stderr(&o) + &String::from_utf8_lossy(&o.stdout);
            assert!(matches!(o.status.code(), Some(1 | 2)), "{cmd}: {err}");
            for e in expect {
                assert!(err.contains(e), "{cmd}: {err} lacks {e:?}");
            }
            assert!(!err.contains("panicked"), "{err}");
        }
    }

    #[test]
    fn a_current_the_vehicle_cannot_hold_against_fails_c5() {
        let dir = tempfile::tempdir().unwrap();
        for (cur, what) in [
            ("Uniform(velocity: (8.0, 0.0))", "the water moves 8.0000 m/s"),
            (
                "Uniform(velocity: (0.0, 0.0), vertical: 5.0)",
                "the water moves 5.0000 m/s",
            ),
        ] {
            let w = tank(dir.path(), |v| v, |w| w.replace("Uniform(velocity: (0.1, 0.0))", cur));
            let o = platoon(&["check", s(&w)]);
            let out = String::from_utf8_lossy(&o.stdout);
            assert_eq!(o.status.code(), Some(1), "{out}");
            assert!(
                out.contains("C5 FAIL  [plant.Tank.currents]") && out.contains(what),
                "{out}"
            );
            assert!(out.contains("valid: no"), "{out}");
            let o = platoon(&["run", s(&w), "--quiet"]);
            assert_eq!(o.status.code(), Some(2));
            assert!(
                stderr(&o).contains("plant.Tank.currents: condition C5 fails"),
                "{}",
                stderr(&o)
            );
        }
    }

    #[test]
    fn shipped_tank_worlds_report_their_currents_in_c5_and_feasibility() {
        for w in ["worlds/tank-disturbance.ron", "worlds/tank-depth-shear.ron"] {
            let o = platoon(&["check", w]);
            let out = String::from_utf8_lossy(&o.stdout);
            assert_eq!(o.status.code(), Some(0), "{out}");
            assert!(
                out.contains("C5 ok    [plant.Tank.currents] currents: sup |V| ≤"),
                "{w}: {out}"
            );
            assert!(out.contains("counted in the speeds above"), "{w}: {out}");
        }
    }

    #[test]
    fn quadratic_damping_unresolved_by_the_step_is_refused_without_currents() {
        let dir = tempfile::tempdir().unwrap();
        let w = tank(
            dir.path(),
            |v| v.replace("quadratic_damping: (141.0,", "quadratic_damping: (1000000.0,"),
            |w| w.replace("currents: [Uniform(velocity: (0.1, 0.0))],", ""),
        );
        refused(
            &w,
            &[
                "plant.Tank.physics_hz",
                "quadratic damping",
                "rate × dt must stay ≤ 0.5",
            ],
        );
    }

    #[test]
    fn implausible_vehicles_are_refused_naming_the_vehicle_field() {
        let dir = tempfile::tempdir().unwrap();
        for (from, to, field) in [
            (
                "center_of_buoyancy: (0.0, 0.0, -0.01)",
                "center_of_buoyancy: (0.0, 0.0, -10.0)",
                "v.ron: center_of_buoyancy[2]",
            ),
            ("gravity: 9.81", "gravity: 0.0", "v.ron: gravity: 0 m/s²"),
            (
                "inertia: (0.26, 0.23, 0.37)",
                "inertia: (0.26, 0.23, 1000000.0)",
                "v.ron: inertia[2]",
            ),
        ] {
            let w = tank(dir.path(), |v| v.replace(from, to), |w| w);
            refused(&w, &[field]);
        }
    }

    #[test]
    fn guidance_too_slow_for_t_end_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let w = tank(
            dir.path(),
            |v| v,
            |w| {
                w.replace("t_end: 200.0", "t_end: 20.0")
                    .replace("guidance_hz: 10.0", "guidance_hz: 0.01")
            },
        );
        refused(&w, &["plant.Tank.guidance_hz", "guidance ticks in time.t_end = 20 s"]);
    }

    #[test]
    fn a_grid_wholly_outside_the_basin_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let grid = dir.path().join("g.csv");
        let mut text = String::from("x,y,vx,vy\n");
        for y in [500.0, 501.0] {
            for x in [500.0, 501.0] {
                text.push_str(&format!("{x},{y},0.1,0\n"));
            }
        }
        std::fs::write(&grid, text).unwrap();
        let w = tank(
            dir.path(),
            |v| v,
            |w| w.replace("Uniform(velocity: (0.1, 0.0))", "Grid(file: \"g.csv\")"),
        );
        refused(&w, &["plant.Tank.currents[0].Grid.file", "wholly outside the basin"]);
    }

    #[test]
    fn a_tracker_cap_far_above_the_vehicle_is_a_warning() {
        let dir = tempfile::tempdir().unwrap();
        let w = tank(dir.path(), |v| v.replace("max_speed: 0.7", "max_speed: 3.0"), |w| w);
        let o = platoon(&["check", s(&w)]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            out.contains("warning: the tracker's speed cap 3.0000 m/s is more than twice"),
            "{out}"
        );
    }
}

/// Finding 5: `identify` refuses corrupt logs naming the row, checks every used cell
/// and trial.json's schema_version, and prints no "inf".
mod identify {
    use super::*;

    /// `dir/NAME` written from the trial.csv of `ex` with `edit` applied to its rows.
    fn edited(ex: &Path, dir: &Path, name: &str, edit: impl Fn(&[String], &mut Vec<Vec<String>>)) -> PathBuf {
        let text = std::fs::read_to_string(ex.join("trial.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let mut rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(String::from).collect()).collect();
        edit(&header, &mut rows);
        let mut out = header.join(",") + "\n";
        for r in rows {
            out += &(r.join(",") + "\n");
        }
        let p = dir.join(name);
        std::fs::write(&p, out).unwrap();
        p
    }

    fn col(h: &[String], name: &str) -> usize {
        h.iter().position(|c| c == name).unwrap()
    }

    #[test]
    fn a_position_jump_is_refused_naming_its_row() {
        let dir = tempfile::tempdir().unwrap();
        let ex = trial_dir(dir.path());
        let log = edited(&ex, dir.path(), "jump.csv", |h, rows| {
            let x = col(h, "x");
            for r in rows.iter_mut().skip(1000) {
                r[x] = (r[x].parse::<f64>().unwrap() + 2.4).to_string();
            }
        });
        let o = platoon(&["identify", s(&log)]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        // row 1000 of the data is line 1002 (header on line 1)
        assert!(err.contains("jump.csv:1002:2: the position jumps"), "{err}");
    }

    #[test]
    fn a_huge_heading_and_bad_thrust_cells_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let ex = trial_dir(dir.path());
        let log = edited(&ex, dir.path(), "h.csv", |h, rows| {
            rows[500][col(h, "heading")] = "1e308".into()
        });
        let err = stderr(&platoon(&["identify", s(&log)]));
        assert!(
            err.contains("h.csv:502:4: column 4 (`heading`): 1e308 is beyond"),
            "{err}"
        );
        for bad in ["NaN", "inf", "abc", ""] {
            for c in ["thrust_left", "thrust_right"] {
                let log = edited(&ex, dir.path(), "t.csv", |h, rows| rows[300][col(h, c)] = bad.into());
                let o = platoon(&["identify", s(&log)]);
                let err = stderr(&o);
                assert_eq!(o.status.code(), Some(2), "{err}");
                assert!(
                    err.contains(&format!("(`{c}`): `{bad}` is not a finite number")),
                    "{err}"
                );
            }
        }
    }

    #[test]
    fn trial_json_schema_version_and_its_vessel_are_checked_and_blamed_on_it() {
        let dir = tempfile::tempdir().unwrap();
        let ex = trial_dir(dir.path());
        let json = ex.join("trial.json");
        let text = std::fs::read_to_string(&json).unwrap();
        std::fs::write(&json, text.replace("\"schema_version\": 1", "\"schema_version\": 99")).unwrap();
        let err = stderr(&platoon(&["identify", s(&ex.join("trial.csv"))]));
        assert!(err.contains("trial.json: schema_version: 99"), "{err}");
        let bad = text.replacen("\"mass\": ", "\"mass\": -", 1);
        assert_ne!(bad, text);
        std::fs::write(&json, bad).unwrap();
        let out = dir.path().join("v.ron");
        let err = stderr(&platoon(&["identify", s(&ex.join("trial.csv")), "--out", s(&out)]));
        assert!(err.contains("trial.json: vessel.mass"), "{err}");
        assert!(!out.exists());
    }

    #[test]
    fn no_inf_in_the_report_of_a_clean_trial() {
        let dir = tempfile::tempdir().unwrap();
        let ex = trial_dir(dir.path());
        let o = platoon(&["identify", s(&ex.join("trial.csv"))]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(!out.contains("inf"), "{out}");
    }
}

/// Finding 6: `trial` ranges keep every metric finite; flags that do not apply are
/// refused by name.
mod trial {
    use super::*;

    fn refused(args: &[&str], expect: &str) {
        let o = platoon(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!String::from_utf8_lossy(&o.stdout).contains("inf"));
    }

    #[test]
    fn tiny_differential_and_duration_are_refused() {
        let v = "vessels/huster-0.3.ron";
        refused(
            &["trial", v, "--maneuver", "turning-circle", "--differential", "1e-300"],
            "huster-0.3.ron: --differential: 1e-300 N is below 0.001 of the largest",
        );
        refused(
            &["trial", v, "--maneuver", "acceleration", "--duration", "1e-300"],
            "--duration: 1e-300 is out of range; allowed 1 ≤ duration ≤ 600",
        );
    }

    #[test]
    fn vessels_with_vanishing_thrust_mass_or_offset_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let text = std::fs::read_to_string("vessels/huster-0.3.ron").unwrap();
        for (field, key) in [
            ("thrusters.max_thrust", "max_thrust: "),
            ("model.l3", "l3: "),
            ("model.l5", "l5: "),
            ("thrusters.lateral_offset", "lateral_offset: "),
        ] {
            let i = text.find(key).unwrap_or_else(|| panic!("{key} in the vessel")) + key.len();
            let j = i + text[i..].find([',', ')', '\n']).unwrap();
            let edited = format!("{}1e-300{}", &text[..i], &text[j..]);
            let p = dir.path().join("v.ron");
            std::fs::write(&p, edited).unwrap();
            refused(
                &["trial", s(&p), "--maneuver", "acceleration"],
                &format!("v.ron: {field}"),
            );
        }
    }

    #[test]
    fn flags_that_do_not_apply_are_refused_by_name() {
        let v = "vessels/huster-0.3.ron";
        for (kind, flag, value) in [
            ("stopping", "--angle", "10"),
            ("turning-circle", "--stop-thrust", "0"),
            ("zigzag", "--hold", "5"),
            ("acceleration", "--differential", "0.5"),
            ("excitation", "--approach", "1"),
            ("excitation", "--thrust", "0.5"),
        ] {
            refused(
                &["trial", v, "--maneuver", kind, flag, value],
                &format!("{flag}: does not apply to --maneuver {kind}"),
            );
        }
    }
}

/// Finding 8: `replay` and `plot` check summary.json against its schema and the ranges
/// of what they draw, even in a directory whose manifest was re-hashed.
mod rundir {
    use super::*;

    fn fnv(bytes: &[u8]) -> String {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for &b in bytes {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        format!("{h:016x}")
    }

    /// Replace `name` in the run directory and re-hash the manifest, as a tamperer would.
    fn replace_rehashed(dir: &Path, name: &str, bytes: &[u8]) {
        std::fs::write(dir.join(name), bytes).unwrap();
        let mp = dir.join("manifest.json");
        let mut m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&mp).unwrap()).unwrap();
        for e in m["files"].as_array_mut().unwrap() {
            if e["name"] == name {
                e["bytes"] = (bytes.len() as u64).into();
                e["fnv1a64"] = fnv(bytes).into();
            }
        }
        std::fs::write(&mp, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    }

    fn run_dir(dir: &Path) -> PathBuf {
        let run = dir.join("run");
        let o = platoon(&["run", "worlds/si-circle.ron", "--quiet", "--out", s(&run)]);
        assert!(o.status.success(), "{}", stderr(&o));
        run
    }

    #[test]
    fn a_trial_json_in_place_of_summary_json_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let run = run_dir(dir.path());
        let ex = trial_dir(dir.path());
        replace_rehashed(&run, "summary.json", &std::fs::read(ex.join("trial.json")).unwrap());
        for cmd in ["replay", "plot"] {
            let o = platoon(&[cmd, s(&run)]);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
            assert!(
                err.contains("summary.json: alive: missing: not a platoon run's summary.json"),
                "{cmd}: {err}"
            );
        }
    }

    #[test]
    fn a_position_of_1e308_is_refused_with_file_and_row() {
        let dir = tempfile::tempdir().unwrap();
        let run = run_dir(dir.path());
        let text = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let x = header.iter().position(|h| *h == "x").unwrap();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut cells: Vec<String> = lines[5].split(',').map(String::from).collect();
        cells[x] = "1e308".into();
        lines[5] = cells.join(",");
        replace_rehashed(&run, "trajectory.csv", (lines.join("\n") + "\n").as_bytes());
        for cmd in ["replay", "plot"] {
            let o = platoon(&[cmd, s(&run)]);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
            assert!(
                err.contains("trajectory.csv:6:1: column `x`: 1e308 is beyond ±1e7"),
                "{cmd}: {err}"
            );
        }
    }

    #[test]
    fn a_bad_robot_id_says_which_and_what_is_allowed() {
        let dir = tempfile::tempdir().unwrap();
        let run = run_dir(dir.path());
        let text = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let r = header.iter().position(|h| *h == "robot").unwrap();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut cells: Vec<String> = lines[1].split(',').map(String::from).collect();
        cells[r] = "77".into();
        lines[1] = cells.join(",");
        replace_rehashed(&run, "trajectory.csv", (lines.join("\n") + "\n").as_bytes());
        let err = stderr(&platoon(&["replay", s(&run)]));
        assert!(
            err.contains("column `robot`: `77` is not a robot id; allowed whole numbers 1 to"),
            "{err}"
        );
    }
}

/// Finding 9: errors name the section the value was read from, and say what is wrong.
mod errors {
    use super::*;

    fn tank_world(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
        let root = env!("CARGO_MANIFEST_DIR");
        let w = std::fs::read_to_string("worlds/tank-disturbance.ron")
            .unwrap()
            .replace("\"../vessels/", &format!("\"{root}/vessels/"));
        let p = dir.join("w.ron");
        std::fs::write(&p, edit(w)).unwrap();
        p
    }

    fn check_err(w: &Path) -> String {
        let o = platoon(&["check", s(w)]);
        assert_eq!(o.status.code(), Some(1));
        stderr(&o)
    }

    #[test]
    fn tank_mocap_errors_name_the_tank() {
        let dir = tempfile::tempdir().unwrap();
        let w = tank_world(dir.path(), |w| w.replace("latency_s: 0.02", "latency_s: -1.0"));
        let err = check_err(&w);
        assert!(err.contains("plant.Tank.mocap.latency_s"), "{err}");
    }

    #[test]
    fn a_random_start_that_finds_no_place_names_the_random_section() {
        let dir = tempfile::tempdir().unwrap();
        let w = tank_world(dir.path(), |w| {
            w.replace("box_min: [-17.0, -7.0, -3.0]", "box_min: [500.0, 500.0, 500.0]")
                .replace("box_max: [17.0, 7.0, 3.0]", "box_max: [501.0, 501.0, 501.0]")
        });
        let err = check_err(&w);
        assert!(err.contains("robots.Random") && !err.contains("Explicit"), "{err}");
    }

    #[test]
    fn a_negative_sweep_tolerance_is_called_negative() {
        let dir = tempfile::tempdir().unwrap();
        let root = env!("CARGO_MANIFEST_DIR");
        let text = std::fs::read_to_string("worlds/sweep-si-disturbance.ron").unwrap();
        let text = text.replace("tolerance: 0.05", "tolerance: -0.05");
        let text = text.replace("base: \"", &format!("base: \"{root}/worlds/"));
        let p = dir.path().join("s.ron");
        std::fs::write(&p, text).unwrap();
        let o = platoon(&[
            "sweep",
            s(&p),
            "--shard",
            "1/100000",
            "--quiet",
            "--out",
            s(&dir.path().join("o")),
        ]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("thresholds.tolerance: -0.05 m/s is negative"), "{err}");
    }

    #[test]
    fn a_huge_vehicle_field_prints_as_1e308() {
        let dir = tempfile::tempdir().unwrap();
        let v = std::fs::read_to_string("vessels/bluerov2-heavy.ron").unwrap();
        std::fs::write(dir.path().join("v.ron"), v.replace("mass: 13.5", "mass: 1e308")).unwrap();
        let w = std::fs::read_to_string("worlds/tank-disturbance.ron")
            .unwrap()
            .replace("\"../vessels/bluerov2-heavy.ron\"", "\"v.ron\"");
        std::fs::write(dir.path().join("w.ron"), w).unwrap();
        let err = check_err(&dir.path().join("w.ron"));
        assert!(err.contains("mass: 1e308 is out of range"), "{err}");
        assert!(!err.contains("00000000000000000000"), "{err}");
    }
}
