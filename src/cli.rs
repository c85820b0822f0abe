//! The `platoon` command line (clap): parses the arguments, runs one subcommand through
//! the library, prints its report and returns the exit status. It holds no simulation,
//! file format or figure code of its own; those live in [`crate::sim`],
//! [`crate::output`] and [`crate::sweep`].
//!
//! Exit status: 0 success (whatever the claims say), 1 `check` found the world invalid,
//! 2 an error (message on stderr), 3 `run --fail-on-contact` and a hull touched another
//! hull or a wall.

use crate::error::Result;
use clap::Parser;
use std::io::IsTerminal;
use std::path::PathBuf;

/// Simulate robot and vessel platoons steered by distributed guiding vector fields.
#[derive(Parser, Debug)]
#[command(name = "platoon", version, about, long_about = None)]
pub struct Cli {
    /// The subcommand and its arguments.
    #[command(subcommand)]
    pub command: Subcommand,
    /// Largest input file read, in MiB (default 1024); inputs must be regular files
    #[arg(long, global = true, value_name = "MIB")]
    pub max_input_mb: Option<u64>,
}

/// The subcommands: `run`, `plot`, `replay`, `sweep`, `merge`, `check`, `trial`, `identify`.
#[derive(clap::Subcommand, Debug)]
pub enum Subcommand {
    /// Simulate a world and report Definition 2's claims (exit 0 whatever they say).
    Run {
        /// World file (RON), e.g. worlds/lissajous3d.ron
        world: PathBuf,
        /// Write trajectory.csv, summary.json and world.ron into this directory
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Print the summary as one JSON object on stdout instead of the readable report
        #[arg(long)]
        json: bool,
        /// Override the world's seed (random starts, noise)
        #[arg(long, value_name = "N")]
        seed: Option<u64>,
        /// No progress bar
        #[arg(long, short)]
        quiet: bool,
        /// Exit with status 3 when any hull touches another hull or a wall
        #[arg(long)]
        fail_on_contact: bool,
        /// Also draw the figures into the output directory (needs --out)
        #[arg(long, requires = "out")]
        plot: bool,
        /// Largest solver work, in solver steps × bodies (default 1e9); raise it for long runs
        #[arg(long, value_name = "N")]
        max_steps: Option<u64>,
        /// Largest memory for the recorded trajectory, in MiB (default 2048)
        #[arg(long, value_name = "MIB")]
        max_memory: Option<u64>,
        /// Switch on the barrier safety filter with its defaults (a world's own
        /// `safety_filter` is kept)
        #[arg(long)]
        safety_filter: bool,
        /// Start from a log's first poses (and ω if logged) instead of the world's start
        #[arg(long, value_name = "LOG")]
        start_from: Option<PathBuf>,
        /// Also write the run as MCAP (Foxglove schemas, JSON) to this file (needs --out)
        #[arg(long, value_name = "FILE", requires = "out")]
        mcap: Option<PathBuf>,
    },
    /// Judge a recorded experiment (CSV, Motive CSV, ROS 2 bag in MCAP) by Definition 2
    /// and hull clearance, with the same code that judges a run.
    Assess(AssessArgs),
    /// Compare a recorded experiment with a run directory: position differences, claims.
    Compare(CompareArgs),
    /// Write a run directory as MCAP (Foxglove schemas, JSON encoding).
    Export {
        /// A directory written by `run --out`
        dir: PathBuf,
        /// The MCAP file to write
        #[arg(long, value_name = "FILE")]
        mcap: PathBuf,
    },
    /// Draw the figures (SVG and PNG) of a run directory or a sweep output directory.
    Plot {
        /// A directory written by `run --out` or by `sweep`
        dir: PathBuf,
    },
    /// Write a self-contained replay.html animating a run directory.
    Replay {
        /// A directory written by `run --out`
        dir: PathBuf,
    },
    /// Run a robustness sweep (cases in parallel) and write results.csv, thresholds.csv, table.txt.
    Sweep {
        /// Sweep file (RON), e.g. worlds/sweep-pool-circle-currents.ron
        sweep: PathBuf,
        /// Output directory
        #[arg(long, value_name = "DIR", default_value = "sweep-out")]
        out: PathBuf,
        /// Run only part K of N of the jobs (1-based), e.g. 2/8; join with `merge`
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Worker threads (default: all cores; at most 4 × cores, and 256)
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// No progress bar
        #[arg(long, short)]
        quiet: bool,
        /// Print the cases per cell and the interval half-width they give, and run nothing
        #[arg(long)]
        plan: bool,
        /// Draw the figures (SVG and PNG) of the sweep directory afterwards
        #[arg(long)]
        plot: bool,
    },
    /// Join shard directories of one sweep into the files a whole run writes.
    Merge {
        /// The sweep file the shards ran
        sweep: PathBuf,
        /// Shard output directories
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Output directory
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Validate a world: conditions C1–C5 and what the world implies, with the path
    /// against the vessel's envelope for pool and tank worlds (exit 1 if invalid).
    Check {
        /// World file (RON)
        world: PathBuf,
        /// Override the world's seed
        #[arg(long, value_name = "N")]
        seed: Option<u64>,
        /// Print the assessment as JSON
        #[arg(long)]
        json: bool,
        /// Largest solver work, in solver steps × bodies (default 1e9); raise it for long runs
        #[arg(long, value_name = "N")]
        max_steps: Option<u64>,
        /// Largest memory for the recorded trajectory, in MiB (default 2048)
        #[arg(long, value_name = "MIB")]
        max_memory: Option<u64>,
    },
    /// Run a manoeuvring trial of one vessel in open water (no guidance) and report its metrics.
    Trial(TrialArgs),
    /// Identify a vessel's model l1…l7 from a log (trial.csv, a run's trajectory.csv, a lab CSV).
    Identify(IdentifyArgs),
}

/// The arguments of `platoon trial` (ranges: docs/model.md, "Trials and identification").
#[derive(clap::Args, Debug)]
pub struct TrialArgs {
    /// Vessel file (RON), e.g. vessels/huster-0.3.ron
    pub vessel: PathBuf,
    /// turning-circle, zigzag, spiral, reverse-spiral, acceleration, stopping, free-decay, excitation (or prbs)
    #[arg(long, value_name = "KIND")]
    pub maneuver: String,
    /// Write trial.csv and trial.json (and with --plot the figures) into this directory
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also draw SVG figures into the output directory (needs --out)
    #[arg(long, requires = "out")]
    pub plot: bool,
    /// Uniform current VX,VY (m/s), each within ±10
    #[arg(long, value_name = "VX,VY", allow_hyphen_values = true)]
    pub current: Option<String>,
    /// Motion-capture noise σ on the logged position (m) and heading (rad), each in [0, 1]
    #[arg(long, value_name = "M,RAD")]
    pub noise: Option<String>,
    /// Simulated time (s), at most 600 (default: per manoeuvre)
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Seed of the excitation and the noise (default 1)
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Common thrust per motor (N) of the approach or acceleration, within the motor limits
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub thrust: Option<f64>,
    /// Differential T_R − T_L (N) of the turn, zig-zag or spiral (positive turns to port)
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub differential: Option<f64>,
    /// Zig-zag heading threshold (degrees), in (0, 90] (default 20)
    #[arg(long, value_name = "DEG")]
    pub angle: Option<f64>,
    /// Thrust per motor after the stopping order (N; default min_thrust, full astern)
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub stop_thrust: Option<f64>,
    /// Hold of each spiral level (s), in [0.5, 60] (default 10)
    #[arg(long, value_name = "S")]
    pub hold: Option<f64>,
    /// Straight approach before the order (s), in [0, 60] (default 2)
    #[arg(long, value_name = "S")]
    pub approach: Option<f64>,
    /// Physics and log rate (Hz), in [20, 1000] (default 200)
    #[arg(long, value_name = "HZ")]
    pub physics_hz: Option<f64>,
    /// Print trial.json on stdout instead of the readable report
    #[arg(long)]
    pub json: bool,
}

/// How a log is read (`assess`, `compare`).
#[derive(clap::Args, Debug)]
pub struct LogArgs {
    /// Rigid-body names to robot ids, e.g. usv_a=1,usv_b=2 (default: by order)
    #[arg(long, value_name = "NAME=ID,...")]
    pub map: Option<String>,
    /// Largest gap (s) a pose is interpolated across, in (0, 10] (default 0.1)
    #[arg(long, value_name = "S")]
    pub max_gap: Option<f64>,
    /// Up axis of a Motive export: y (Motive's default) or z
    #[arg(long, value_name = "AXIS", default_value = "y")]
    pub up: String,
}

/// The arguments of `platoon assess`.
#[derive(clap::Args, Debug)]
pub struct AssessArgs {
    /// The log: a CSV (t, robot, x, y, heading[, z, omega, omega_dot, alive]), a Motive CSV export, or an MCAP bag
    pub log: PathBuf,
    /// The world the experiment ran (path, radii, hulls, pool, metrics)
    #[arg(long, value_name = "W.ron")]
    pub world: PathBuf,
    /// Print the summary as one JSON object instead of the readable report
    #[arg(long)]
    pub json: bool,
    /// No progress output (as `run --quiet`; assess shows no progress bar, so the
    /// report is printed either way)
    #[arg(long, short)]
    pub quiet: bool,
    /// Write trajectory.csv, summary.json, world.ron, contacts.csv into this directory
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also draw the run figures into the output directory (needs --out and a logged ω)
    #[arg(long, requires = "out")]
    pub plot: bool,
    /// How the log is read.
    #[command(flatten)]
    pub read: LogArgs,
}

/// The arguments of `platoon compare`.
#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    /// The log
    pub log: PathBuf,
    /// A directory written by `run --out` (its world judges the log)
    pub run_dir: PathBuf,
    /// Compare from this time on (s; default 0)
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub after: f64,
    /// Print the comparison as JSON
    #[arg(long)]
    pub json: bool,
    /// Write compare.csv (t, robot, distance_m) here
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Write compare.csv, compare.json and the overlay figures into this directory
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// How the log is read.
    #[command(flatten)]
    pub read: LogArgs,
}

/// The arguments of `platoon identify`.
#[derive(clap::Args, Debug)]
pub struct IdentifyArgs {
    /// The log: trial.csv, a pool run's trajectory.csv, or a CSV with t,x,y,heading,tau1,tau2
    pub log: PathBuf,
    /// Vessel file whose other fields the identified vessel keeps (default: the trial.json beside a trial.csv)
    #[arg(long, value_name = "BASE.ron")]
    pub vessel: Option<PathBuf>,
    /// The vessel of a trajectory.csv (1-based)
    #[arg(long, value_name = "N")]
    pub robot: Option<usize>,
    /// Uniform current VX,VY (m/s) the log ran in (default: the trial's, else none)
    #[arg(long, value_name = "VX,VY", allow_hyphen_values = true)]
    pub current: Option<String>,
    /// Write the identified vessel file here
    #[arg(long, value_name = "VESSEL.ron")]
    pub out: Option<PathBuf>,
    /// Velocities from `positions` (default) or the log's `logged` surge/sway (or vx/vy) and yaw rate
    #[arg(long, value_name = "FROM", default_value = "positions")]
    pub velocities: String,
    /// Width of the velocity window (s), in [0.005, 2] and at most --window (default max(0.1, 6 sample spacings))
    #[arg(long, value_name = "S")]
    pub smooth: Option<f64>,
    /// Width of the equation kernel (s), in [0.05, 20] (default max(1, 20 sample spacings))
    #[arg(long, value_name = "S")]
    pub window: Option<f64>,
    /// Print the identification as JSON instead of the readable report
    #[arg(long)]
    pub json: bool,
}

fn parse_shard(s: &str) -> Option<(usize, usize)> {
    let (k, n) = s.split_once('/')?;
    let (k, n) = (k.trim().parse().ok()?, n.trim().parse().ok()?);
    (1 <= k && k <= n).then_some((k, n))
}

fn write_sweep(out: &std::path::Path, sw: &crate::sweep::Sweep, res: &crate::sweep::Results) -> Result<()> {
    let mut st = crate::output::outdir::Staging::new(out, "sweep")?;
    let (cases, thresholds, timing) = crate::sweep::csv(res);
    st.write("results.csv", "sweep", cases.as_bytes())?;
    st.write("thresholds.csv", "sweep", thresholds.as_bytes())?;
    st.write("timing.csv", "sweep", timing.as_bytes())?;
    st.write("table.txt", "sweep", crate::sweep::table(sw, res).as_bytes())?;
    st.write("rates.csv", "sweep", crate::sweep::rates_csv(sw, res).as_bytes())?;
    st.write("compare.csv", "sweep", crate::sweep::compare_csv(sw, res).as_bytes())?;
    st.write(
        "threshold_stats.csv",
        "sweep",
        crate::sweep::threshold_stats_csv(sw, res).as_bytes(),
    )?;
    st.write("sweep.id", "sweep", (sw.fingerprint()? + "\n").as_bytes())?;
    st.commit()
}

/// The worker threads `--threads` asks for: 1..=min(MAX_THREADS, 4 × cores); 0 for rayon's default.
fn thread_count(sweep: &std::path::Path, n: Option<usize>) -> Result<usize> {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let cap = crate::sweep::MAX_THREADS.min(4 * cores);
    match n {
        None => Ok(0), // rayon's default: all cores (or RAYON_NUM_THREADS)
        Some(n) if (1..=cap).contains(&n) => Ok(n),
        Some(n) => Err(crate::Error::invalid(
            sweep,
            "--threads",
            format!(
                "{n}: 1 to {cap} worker threads are allowed (4 × the {cores} cores, at most {})",
                crate::sweep::MAX_THREADS
            ),
        )),
    }
}

/// Refuse an output directory that is, or lies inside, a directory holding `input`'s
/// file (it would be replaced whole), or an output file that is `input`.
fn out_not_over_input(out: &std::path::Path, input: &std::path::Path, what: &str) -> Result<()> {
    let abs = |p: &std::path::Path| p.canonicalize().or_else(|_| std::path::absolute(p));
    // an unresolvable path cannot be compared; writing it then fails with its own error
    let (Ok(o), Ok(i)) = (abs(out), abs(input)) else {
        return Ok(());
    };
    if o == i || i.starts_with(&o) {
        return Err(crate::Error::invalid(
            out,
            "--out",
            format!(
                "{} the {what} {}: writing it would replace an input; give another name",
                if o == i { "is" } else { "holds" },
                input.display()
            ),
        ));
    }
    Ok(())
}

/// Refuse an output directory that is, contains or lies inside one of the inputs.
fn out_apart_from_inputs(out: &std::path::Path, inputs: &[PathBuf]) -> Result<()> {
    let abs = |p: &std::path::Path| p.canonicalize().or_else(|_| std::path::absolute(p));
    // a path that cannot be resolved cannot be compared; writing or reading it then
    // fails with its own error
    let Ok(o) = abs(out) else {
        return Ok(());
    };
    for d in inputs {
        let Ok(i) = abs(d) else {
            continue;
        };
        if o == i || o.starts_with(&i) || i.starts_with(&o) {
            return Err(crate::Error::invalid(
                out,
                "--out",
                format!(
                    "is {} shard directory {}: merge would replace what it reads; give another directory",
                    if o == i {
                        "the"
                    } else if o.starts_with(&i) {
                        "inside the"
                    } else {
                        "a parent of the"
                    },
                    d.display()
                ),
            ));
        }
    }
    Ok(())
}

/// Print to stdout; a closed pipe (`| head`) is not an error worth a panic.
fn say(s: &str) {
    use std::io::Write;
    // ignored on purpose: a reader that went away (EPIPE) ends the output, not the run
    let _ = std::io::stdout().lock().write_all(s.as_bytes());
}

/// Parse arguments, run, and return the process exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    crate::output::outdir::install_signal_cleanup();
    if let Some(mb) = cli.max_input_mb {
        crate::config::set_max_input_mb(mb);
    }
    match dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}

/// Work limits from `--max-steps` and `--max-memory` (MiB), defaults otherwise.
fn limits(max_steps: Option<u64>, max_memory_mib: Option<u64>) -> crate::config::WorkLimits {
    let d = crate::config::WorkLimits::default();
    crate::config::WorkLimits {
        max_steps: max_steps.unwrap_or(d.max_steps),
        max_memory_bytes: max_memory_mib.map_or(d.max_memory_bytes, |m| m.saturating_mul(1 << 20)),
    }
}

/// Run the subcommand; returns the exit code (errors become status 2 in [`main`]).
fn dispatch(cli: Cli) -> Result<i32> {
    match cli.command {
        Subcommand::Run {
            world,
            out,
            json,
            seed,
            quiet,
            fail_on_contact,
            plot,
            max_steps,
            max_memory,
            safety_filter,
            start_from,
            mcap,
        } => cmd_run(RunArgs {
            world,
            out,
            json,
            seed,
            quiet,
            fail_on_contact,
            plot,
            safety_filter,
            start_from,
            mcap,
            limits: limits(max_steps, max_memory),
        }),
        Subcommand::Assess(a) => cmd_assess(a),
        Subcommand::Compare(a) => cmd_compare(a),
        Subcommand::Export { dir, mcap } => cmd_export(&dir, &mcap),
        Subcommand::Sweep {
            sweep,
            out,
            shard,
            threads,
            quiet,
            plan,
            plot,
        } => cmd_sweep(&sweep, &out, shard, threads, quiet, (plan, plot)),
        Subcommand::Merge { sweep, shards, out } => cmd_merge(&sweep, &shards, &out),
        Subcommand::Plot { dir } => cmd_plot(&dir),
        Subcommand::Replay { dir } => cmd_replay(&dir),
        Subcommand::Check {
            world,
            seed,
            json,
            max_steps,
            max_memory,
        } => cmd_check(&world, seed, json, &limits(max_steps, max_memory)),
        Subcommand::Trial(a) => cmd_trial(a),
        Subcommand::Identify(a) => cmd_identify(a),
    }
}

/// The arguments of `run`, with the work limits already built.
struct RunArgs {
    world: PathBuf,
    out: Option<PathBuf>,
    json: bool,
    seed: Option<u64>,
    quiet: bool,
    fail_on_contact: bool,
    plot: bool,
    safety_filter: bool,
    start_from: Option<PathBuf>,
    mcap: Option<PathBuf>,
    limits: crate::config::WorkLimits,
}

/// A progress bar on stderr with `template`, when it is a terminal and not `--quiet`.
fn progress_bar(quiet: bool, len: u64, template: &str, msg: String) -> Option<indicatif::ProgressBar> {
    (!quiet && std::io::stderr().is_terminal()).then(|| {
        let pb = indicatif::ProgressBar::new(len);
        pb.set_style(
            indicatif::ProgressStyle::with_template(template)
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        pb.set_message(msg);
        pb
    })
}

/// `platoon run`: simulate, write the outputs (and figures) if asked, print the report.
fn cmd_run(a: RunArgs) -> Result<i32> {
    if let Some(out) = &a.out {
        out_not_over_input(out, &a.world, "world file")?;
    }
    let mut w = crate::world::LoadOptions::new()
        .seed(a.seed)
        .limits(a.limits)
        .load(&a.world)?;
    if a.safety_filter {
        w = crate::world::with_safety_filter(&w)?;
    }
    if let Some(log) = &a.start_from {
        let rec = crate::log::read(log, &crate::log::ReadOptions::default())?;
        w = crate::log::start_world(&rec, &w)?;
    }
    let bar = progress_bar(
        a.quiet,
        1000,
        "{msg} [{bar:40}] {percent:>3}% {elapsed_precise} (eta {eta})",
        format!("simulating {}", w.name),
    );
    let t_end = w.time.t_end;
    let mut last = 0u64;
    let mut progress = |t: f64| {
        if let Some(pb) = &bar {
            let p = ((t / t_end) * 1000.0) as u64;
            if p != last {
                last = p;
                pb.set_position(p);
            }
        }
    };
    let started = std::time::Instant::now();
    let run = crate::sim::run(&w, &mut progress)?;
    let wall = started.elapsed().as_secs_f64();
    if let Some(pb) = &bar {
        pb.finish_and_clear();
    }
    let metrics = crate::analysis::metrics::evaluate(&run.trajectory, &w.metrics, w.safety_radius, w.sensing_radius);
    let s = crate::output::report::summary(&w, &run, metrics);
    let figures = match &a.out {
        Some(dir) => write_run(dir, &w, &run, &s, a.plot)?,
        None => 0,
    };
    if a.json {
        say(&(crate::output::report::to_json(&s) + "\n"));
    } else {
        say(&crate::output::report::text(&w, &s));
        say(&format!("wall time: {wall:.3} s\n"));
        if let Some(dir) = &a.out {
            say(&format!("outputs in {}\n", dir.display()));
        }
    }
    if let (true, Some(dir)) = (a.plot, &a.out) {
        say(&format!("{figures} figures in {}\n", dir.display()));
    }
    if let (Some(file), Some(dir)) = (&a.mcap, &a.out) {
        cmd_export(dir, file)?;
    }
    let touched = s.safety.as_ref().is_some_and(|sf| sf.contacts_total() > 0);
    Ok(if a.fail_on_contact && touched { 3 } else { 0 })
}

/// Stage the run's files and, with `plot`, its figures, and put them in place together;
/// returns the number of figure files.
fn write_run(
    dir: &std::path::Path,
    w: &crate::World,
    run: &crate::sim::Run,
    s: &crate::output::report::Summary,
    plot: bool,
) -> Result<usize> {
    let mut st = crate::output::outdir::Staging::new(dir, "run")?;
    crate::output::report::stage_outputs(&mut st, w, &run.trajectory, s)?;
    let mut figures = 0;
    if plot {
        let d = crate::output::rundir::RunData::load_unverified(st.dir())?;
        figures = crate::output::plot::render_run(&d, &mut st)?.len();
    }
    st.commit()?;
    Ok(figures)
}

/// `platoon sweep`: run this shard's jobs on the worker threads and write the results.
fn cmd_sweep(
    sweep: &std::path::Path,
    out: &std::path::Path,
    shard: Option<String>,
    threads: Option<usize>,
    quiet: bool,
    (plan, plot): (bool, bool),
) -> Result<i32> {
    out_not_over_input(out, sweep, "sweep file")?;
    let sw = crate::sweep::load(sweep)?;
    if plan {
        say(&crate::sweep::plan(&sw));
        return Ok(0);
    }
    let shard = match shard {
        None => (1, 1),
        Some(s) => parse_shard(&s).ok_or_else(|| {
            crate::Error::invalid(
                sweep,
                "--shard",
                format!("`{s}`: expected K/N with 1 ≤ K ≤ N, e.g. 2/8"),
            )
        })?,
    };
    let threads_n = thread_count(sweep, threads)?;
    let mine = sw.jobs(shard).len() as u64;
    let bar = progress_bar(
        quiet,
        mine,
        "{msg} [{bar:40}] {pos}/{len} cases {elapsed_precise} (eta {eta})",
        format!("sweep {}", sw.file.name),
    );
    let tick = || {
        if let Some(pb) = &bar {
            pb.inc(1);
        }
    };
    let started = std::time::Instant::now();
    let res = run_on_threads(threads_n, || crate::sweep::run(&sw, shard, &tick))?;
    let wall = started.elapsed().as_secs_f64();
    if let Some(pb) = &bar {
        pb.finish_and_clear();
    }
    write_sweep(out, &sw, &res)?;
    say(&crate::sweep::table(&sw, &res));
    say(&format!(
        "{} jobs in {wall:.2} s ({:.1} jobs/s); outputs in {}\n",
        mine,
        mine as f64 / wall.max(1e-9),
        out.display()
    ));
    if plot {
        let files = crate::output::plot::plot_sweep(out)?;
        say(&format!("{} figures in {}\n", files.len(), out.display()));
    }
    Ok(0)
}

/// Run `f` on a pool of `threads` workers (0: rayon's default).
#[cfg(feature = "parallel")]
fn run_on_threads<T: Send>(threads: usize, f: impl FnOnce() -> Result<T> + Send) -> Result<T> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| crate::Error::Simulation {
            t: 0.0,
            msg: format!("cannot start worker threads: {e}"),
        })?;
    pool.install(f)
}

/// Without the `parallel` feature the jobs run one after another on this thread
/// (`--threads` is still checked, then has no effect).
#[cfg(not(feature = "parallel"))]
fn run_on_threads<T: Send>(_threads: usize, f: impl FnOnce() -> Result<T> + Send) -> Result<T> {
    f()
}

/// `platoon merge`: join shard directories, each job exactly once, into one sweep output.
fn cmd_merge(sweep: &std::path::Path, shards: &[PathBuf], out: &std::path::Path) -> Result<i32> {
    out_not_over_input(out, sweep, "sweep file")?;
    let sw = crate::sweep::load(sweep)?;
    out_apart_from_inputs(out, shards)?;
    let mut all = crate::sweep::Results::default();
    let mut owner: std::collections::HashMap<usize, usize> = Default::default();
    for (k, d) in shards.iter().enumerate() {
        let r = crate::sweep::read(d, &sw)?;
        for &(j, _) in r.cases.iter().chain(&r.thresholds) {
            if let Some(o) = owner.insert(j, k) {
                return Err(crate::Error::invalid(
                    sweep,
                    "shards",
                    format!(
                        "job {j} appears in two shards: {} and {}",
                        shards[o].display(),
                        d.display()
                    ),
                ));
            }
        }
        all.cases.extend(r.cases);
        all.thresholds.extend(r.thresholds);
        all.timing.extend(r.timing);
    }
    let total = sw.cases.len() + sw.bisections.len();
    if owner.len() != total {
        let missing: Vec<String> = (0..total)
            .filter(|j| !owner.contains_key(j))
            .take(10)
            .map(|j| j.to_string())
            .collect();
        return Err(crate::Error::invalid(
            sweep,
            "shards",
            format!(
                "{} of {total} jobs present; missing e.g. {}",
                owner.len(),
                missing.join(", ")
            ),
        ));
    }
    write_sweep(out, &sw, &all)?;
    say(&crate::sweep::table(&sw, &all));
    Ok(0)
}

/// `platoon plot`: the figures of a run or sweep directory; prints the files written.
fn cmd_plot(dir: &std::path::Path) -> Result<i32> {
    let files = if crate::output::outdir::verify(dir, None)?.kind == "sweep" {
        crate::output::plot::plot_sweep(dir)?
    } else {
        crate::output::plot::plot_run(dir)?
    };
    for f in &files {
        say(&format!("{}\n", f.display()));
    }
    Ok(0)
}

/// `platoon replay`: write replay.html into a run directory; prints its path.
fn cmd_replay(dir: &std::path::Path) -> Result<i32> {
    let f = crate::output::replay::write(dir)?;
    say(&format!("{}\n", f.display()));
    Ok(0)
}

/// The read options of `--map`, `--max-gap`, `--up`.
fn read_options(log: &std::path::Path, a: &LogArgs) -> Result<crate::log::ReadOptions> {
    let mut o = crate::log::ReadOptions::default();
    if let Some(m) = &a.map {
        for part in m.split(',').filter(|p| !p.trim().is_empty()) {
            let parsed = part
                .split_once('=')
                .and_then(|(n, i)| Some((n.trim().to_string(), i.trim().parse().ok()?)));
            let Some(p) = parsed else {
                return Err(crate::Error::invalid(
                    log,
                    "--map",
                    format!("`{part}`: expected NAME=ID, e.g. usv_a=1"),
                ));
            };
            o.map.push(p);
        }
    }
    if let Some(g) = a.max_gap {
        o.max_gap_s = g;
    }
    o.up = match a.up.as_str() {
        "y" | "Y" => 'y',
        "z" | "Z" => 'z',
        u => return Err(crate::Error::invalid(log, "--up", format!("`{u}`: y or z"))),
    };
    Ok(o)
}

/// `platoon assess`: read the log, judge it against the world, report.
fn cmd_assess(a: AssessArgs) -> Result<i32> {
    if let Some(out) = &a.out {
        out_not_over_input(out, &a.log, "log")?;
        out_not_over_input(out, &a.world, "world file")?;
    }
    let opt = read_options(&a.log, &a.read)?;
    let w = crate::world::load(&a.world, None)?;
    let rec = crate::log::read(&a.log, &opt)?;
    let judged = crate::log::assess(&rec, &w, opt.max_gap_s)?;
    let s = crate::output::assess_summary(&w, &judged);
    let figures = match &a.out {
        Some(dir) => crate::output::write_assess(dir, &w, &judged, &s, a.plot)?,
        None => 0,
    };
    if a.json {
        say(&(crate::output::report::to_json(&s) + "\n"));
    } else {
        say(&crate::output::report::log_text(&w, &s));
        if let Some(dir) = &a.out {
            say(&format!("outputs in {}\n", dir.display()));
        }
        if a.plot {
            say(&format!("{figures} figures\n"));
        }
    }
    Ok(0)
}

/// `platoon compare`: the log against a run directory.
fn cmd_compare(a: CompareArgs) -> Result<i32> {
    let opt = read_options(&a.log, &a.read)?;
    let d = crate::output::RunData::load(&a.run_dir)?;
    let rec = crate::log::read(&a.log, &opt)?;
    let c = crate::log::compare(&rec, &d.times, &d.pos, d.dim, a.after)?;
    let judged = crate::log::assess(&rec, &d.world, opt.max_gap_s)?;
    let s = crate::output::assess_summary(&d.world, &judged);
    if let Some(f) = &a.csv {
        out_not_over_input(f, &a.log, "log")?;
        crate::output::write_atomic(f, &crate::output::compare_csv(&c))?;
    }
    let log: serde_json::Value = serde_json::from_str(&crate::output::report::to_json(&s)).unwrap_or_default();
    let text = json_text(&serde_json::json!({"comparison": c, "log": log, "run": d.summary}))? + "\n";
    if let Some(dir) = &a.out {
        out_not_over_input(dir, &a.log, "log")?;
        out_not_over_input(dir, &a.run_dir.join("trajectory.csv"), "run directory's trajectory")?;
        let n = crate::output::write_compare(dir, &d, &rec, &c, &text)?;
        if !a.json {
            say(&format!("outputs in {} ({n} figures)\n", dir.display()));
        }
    }
    if a.json {
        say(&text);
    } else {
        say(&crate::output::compare_text(&c, &s, &d.summary));
    }
    Ok(0)
}

/// `platoon export`: a run directory as MCAP.
fn cmd_export(dir: &std::path::Path, file: &std::path::Path) -> Result<i32> {
    out_not_over_input(file, &dir.join("trajectory.csv"), "run directory's trajectory")?;
    let d = crate::output::RunData::load(dir)?;
    let st = crate::output::export_mcap(&d, file)?;
    say(&format!(
        "{}: {} messages on {} channels, {} samples\n",
        file.display(),
        st.messages,
        st.channels,
        st.samples
    ));
    Ok(0)
}

/// `platoon check`: assess the world; 0 when valid, 1 when not (or it cannot be loaded).
/// A path beyond the vessel's or vehicle's steady envelope is a warning with its
/// margin, not a failure: the envelope is steady state, and a run decides.
fn cmd_check(
    world: &std::path::Path,
    seed: Option<u64>,
    json: bool,
    limits: &crate::config::WorkLimits,
) -> Result<i32> {
    let w = match crate::world::LoadOptions::new()
        .seed(seed)
        .limits(*limits)
        .check(false)
        .load(world)
    {
        Ok(w) => w,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(1);
        }
    };
    let a = crate::world::conditions::assess(&w);
    if json {
        let text = serde_json::to_string_pretty(&a).map_err(|e| crate::Error::Write {
            path: PathBuf::from("<stdout>"),
            source: std::io::Error::other(format!("cannot encode the assessment as JSON: {e}")),
        })?;
        say(&(text + "\n"));
    } else {
        say(&crate::output::report::check_text(&w, &a));
    }
    Ok(if a.ok() { 0 } else { 1 })
}

/// `VX,VY`-style pair of numbers for `flag`; errors name `path` and the flag.
fn pair(path: &std::path::Path, flag: &str, s: &str) -> Result<[f64; 2]> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let nums: Option<Vec<f64>> = parts.iter().map(|p| p.parse::<f64>().ok()).collect();
    match nums.as_deref() {
        Some([a, b]) => Ok([*a, *b]),
        _ => Err(crate::Error::invalid(
            path,
            flag,
            format!("`{s}`: expected two numbers separated by a comma, e.g. 0.1,-0.05"),
        )),
    }
}

/// JSON text of `x` for stdout.
fn json_text<T: serde::Serialize>(x: &T) -> Result<String> {
    serde_json::to_string_pretty(x).map_err(|e| crate::Error::Write {
        path: PathBuf::from("<stdout>"),
        source: std::io::Error::other(format!("cannot encode as JSON: {e}")),
    })
}

/// `platoon trial`: run the manoeuvre, write the directory if asked, print the report.
fn cmd_trial(a: TrialArgs) -> Result<i32> {
    use crate::trial::{ManeuverKind, TrialSpec};
    let p = a.vessel.as_path();
    let kind: ManeuverKind = a
        .maneuver
        .parse()
        .map_err(|m: String| crate::Error::invalid(p, "--maneuver", m))?;
    if let Some(out) = &a.out {
        out_not_over_input(out, p, "vessel file")?;
    }
    let vessel = crate::vessel::Vessel::load(p, None, p)?;
    let mut spec = TrialSpec::new(kind);
    spec.duration_s = a.duration;
    spec.thrust = a.thrust;
    spec.differential = a.differential;
    spec.angle_deg = a.angle;
    spec.stop_thrust = a.stop_thrust;
    spec.hold_s = a.hold;
    spec.approach_s = a.approach;
    if let Some(c) = &a.current {
        spec.current = pair(p, "--current", c)?;
    }
    if let Some(n) = &a.noise {
        [spec.position_noise_m, spec.heading_noise_rad] = pair(p, "--noise", n)?;
    }
    spec.seed = a.seed.unwrap_or(spec.seed);
    spec.physics_hz = a.physics_hz.unwrap_or(spec.physics_hz);
    let started = std::time::Instant::now();
    let tr = crate::trial::run_trial(&vessel, &spec)?;
    let wall = started.elapsed().as_secs_f64();
    let figures = match &a.out {
        Some(dir) => crate::output::write_trial(dir, &tr, a.plot)?,
        None => Vec::new(),
    };
    if a.json {
        say(&(crate::output::trial_json(&tr)? + "\n"));
        return Ok(0);
    }
    say(&crate::trial::trial_text(&tr));
    say(&format!("wall time: {wall:.3} s\n"));
    if let Some(dir) = &a.out {
        say(&format!("outputs in {}", dir.display()));
        say(&if figures.is_empty() {
            "\n".into()
        } else {
            format!(" ({} figures)\n", figures.len())
        });
    }
    Ok(0)
}

/// `platoon identify`: read the log, fit l1…l7, write the vessel file if asked, report.
fn cmd_identify(a: IdentifyArgs) -> Result<i32> {
    use crate::trial::{IdentifyOptions, VelocitySource};
    let p = a.log.as_path();
    let velocities = match a.velocities.as_str() {
        "positions" => VelocitySource::Positions,
        "logged" => VelocitySource::Logged,
        other => {
            return Err(crate::Error::invalid(
                p,
                "--velocities",
                format!("`{other}`: `positions` or `logged`"),
            ))
        }
    };
    let same = |x: &std::path::Path, y: &std::path::Path| {
        x.canonicalize().ok().is_some_and(|c| y.canonicalize().ok() == Some(c))
    };
    if let Some(out) = &a.out {
        if same(out, p) {
            return Err(crate::Error::invalid(
                out,
                "--out",
                "is the log being identified: give another name",
            ));
        }
    }
    let log = crate::trial::read_log(p, a.robot)?;
    let head = crate::trial::trial_beside(p)?;
    // checked even without --out: a bad --vessel is not silently ignored
    let given = match &a.vessel {
        Some(v) => Some((crate::vessel::Vessel::load(v, None, v)?.file, v.clone())),
        None => None,
    };
    let current = match (&a.current, &head) {
        (Some(c), _) => pair(p, "--current", c)?,
        (None, Some(h)) => h.parameters.current,
        (None, None) => [0.0; 2],
    };
    let opt = IdentifyOptions {
        current,
        velocities,
        smooth_s: a.smooth,
        window_s: a.window,
    };
    let id = crate::trial::identify(&log, &opt)?;
    if let Some(out) = &a.out {
        let (base, base_path) = match (given, head) {
            (Some((file, v)), _) => {
                if same(out, &v) {
                    return Err(crate::Error::invalid(
                        out,
                        "--out",
                        "is the --vessel file: give another name",
                    ));
                }
                (file, v)
            }
            (None, Some(h)) => (h.vessel, PathBuf::from(h.vessel_file)),
            (None, None) => return Err(crate::Error::invalid(
                p,
                "--vessel",
                "needed with --out: the identified vessel takes its hull, mass, thrusters and tracker from BASE.ron",
            )),
        };
        let text = crate::trial::vessel_ron(&base, &base_path, &id, out)?;
        crate::output::write_atomic(out, &text)?;
    }
    if a.json {
        say(&(json_text(&id)? + "\n"));
    } else {
        say(&crate::trial::identify_text(&id));
        if let Some(out) = &a.out {
            say(&format!("vessel written to {}\n", out.display()));
        }
    }
    Ok(0)
}
