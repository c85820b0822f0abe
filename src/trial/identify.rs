//! Identification of l₁…l₇ from a log (docs/model.md, "Trials and identification"):
//!
//! 1. Body velocities through the water at each row: for each step between rows, the
//!    displacement less the current's, turned into the body frame at the step's mean
//!    heading, and the heading's change; averaged over ±h with the kernel of the
//!    Savitzky–Golay slope ([`super::filter::step_kernel`]), and the wrench through the
//!    same kernel. Or, with [`VelocitySource::Logged`], the log's own surge/sway (or
//!    ground velocity less the current) and yaw rate, and the wrench as held.
//! 2. Each equation filtered by the modulating kernel g ([`super::filter::Modulator`]):
//!    D[u] = l₁ F[u] + l₂ F[vr] + l₃ F[τ₁], D[r] = l₄ F[r] + l₅ F[τ₂],
//!    D[v] = l₆ F[v] + l₇ F[ur], at centres every H/5, with D[x] = ∫ g′ x (the filtered
//!    derivative, exact for the filtered signal) and F[x] = ∫ g x.
//! 3. Linear least squares per equation on equilibrated columns. The rows overlap, so
//!    their residuals are correlated over the kernels' span: the standard error is the
//!    larger of a heteroscedasticity- and autocorrelation-consistent one (every lag up to
//!    that span) and a delete-a-block jackknife's (blocks of four spans, when there are
//!    at least 8).
//! 4. A term is refused when its column is zero, collinear with the others, stands less
//!    than [`MIN_SIGNAL_TO_NOISE`] times above what the measurement noise puts into it
//!    (measured by adding fresh noise of the log's own level, from its fourth
//!    differences, and filtering again), or is known to worse than [`MAX_RELATIVE_ERROR`].

use super::filter::{step_kernel, Hold, Modulator};
use super::log::{Log, LogFormat};
use crate::error::{fixed, num, Error, Result};
use crate::vessel::{Model, VesselFile};
use serde::Serialize;
use std::path::Path;

/// A term is not identified when its standard error exceeds this fraction of its value.
pub const MAX_RELATIVE_ERROR: f64 = 0.1;

/// A term is not excited when its column's independent part stands less than this many
/// times above the measurement noise's part in it: errors in a regressor bias its
/// coefficient toward zero by about 1/(1 + SNR²), 1 % at 10.
pub const MIN_SIGNAL_TO_NOISE: f64 = 10.0;

/// A column is collinear with the others when the part of it they do not explain is
/// below this fraction of its norm.
pub const MIN_INDEPENDENCE: f64 = 1e-4;

/// Where the body velocities come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum VelocitySource {
    /// Differentiated from the logged positions and heading (what motion capture gives).
    #[default]
    Positions,
    /// The log's surge and sway (or vx, vy over ground less the current) and yaw rate.
    Logged,
}

/// Options of `platoon identify`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IdentifyOptions {
    /// Uniform current (m/s) the log ran in: ground velocity minus it is the velocity
    /// through the water. Each component within ±10 m/s.
    pub current: [f64; 2],
    /// Where the velocities come from.
    pub velocities: VelocitySource,
    /// Width 2h of the velocity window (the Savitzky–Golay slope's kernel) (s),
    /// [`crate::trial::trial_bounds::SMOOTH`]; default max(0.1 s, 6 sample spacings).
    pub smooth_s: Option<f64>,
    /// Width 2H of the modulating kernel (s), [`crate::trial::trial_bounds::WINDOW`]; default
    /// max(1 s, 20 sample spacings).
    pub window_s: Option<f64>,
}

/// One identified coefficient.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Estimate {
    /// l1 … l7.
    pub name: &'static str,
    /// The estimate.
    pub value: f64,
    /// Its standard error (same unit).
    pub std_error: f64,
    /// Fraction of its filtered column that the equation's other columns do not explain
    /// (1: orthogonal to them, 0: collinear).
    pub independence: f64,
    /// Norm of that independent part over the norm of what the log's measurement noise
    /// puts into the column (infinite for a noiseless log).
    pub signal_to_noise: f64,
}

/// The fit of one of the model's equations.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Equation {
    /// `surge`, `yaw` or `sway`.
    pub name: &'static str,
    /// Unit of its derivative and residual.
    pub unit: &'static str,
    /// RMS of the filtered derivative D\[x\].
    pub derivative_rms: f64,
    /// RMS of the residual D\[x\] − Σ l F\[·\].
    pub residual_rms: f64,
}

/// The result of `platoon identify`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Identification {
    /// The log file.
    pub source: String,
    /// Its kind.
    pub format: LogFormat,
    /// The vessel chosen from a trajectory.csv.
    pub robot: Option<usize>,
    /// Rows of the log.
    pub rows: usize,
    /// Time the log spans (s).
    pub duration_s: f64,
    /// Median sample rate (Hz).
    pub rate_hz: f64,
    /// Where the velocities came from.
    pub velocities: VelocitySource,
    /// The current taken out (m/s).
    pub current: [f64; 2],
    /// Width of the velocity window (s).
    pub smooth_s: f64,
    /// Width of the modulating kernel (s).
    pub window_s: f64,
    /// Filtered rows of each equation's least squares.
    pub fit_rows: usize,
    /// Lags (rows) of the autocorrelation allowed for in the standard errors.
    pub lag_rows: usize,
    /// The identified model.
    pub model: Model,
    /// l₁…l₇ with their standard errors.
    pub estimates: Vec<Estimate>,
    /// Surge, yaw and sway equations.
    pub equations: Vec<Equation>,
}

/// Body velocities through the water and the wrench, on the rows with a whole velocity
/// window.
struct Body {
    t: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    r: Vec<f64>,
    tau1: Vec<f64>,
    tau2: Vec<f64>,
    /// Whether tau1, tau2 are held between rows (else sampled, smoothed).
    held: bool,
}

/// Over which interval a row's wrench acts, by the kind of log.
fn hold(log: &Log) -> Hold {
    match log.format {
        LogFormat::Plain => Hold::Forward,
        LogFormat::Trajectory => Hold::Backward,
    }
}

fn median_spacing(t: &[f64]) -> f64 {
    let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}

/// The body-frame velocity through the water of each step (from row j to j + 1), its
/// turn rate, and the wrench acting over it.
fn steps(log: &Log, c: [f64; 2]) -> [Vec<f64>; 5] {
    let n = log.t.len();
    let mut out: [Vec<f64>; 5] = std::array::from_fn(|_| Vec::with_capacity(n - 1));
    let back = hold(log) == Hold::Backward;
    for j in 0..n - 1 {
        let d = log.t[j + 1] - log.t[j];
        let dpsi = log.heading[j + 1] - log.heading[j];
        let (s, co) = (log.heading[j] + 0.5 * dpsi).sin_cos();
        let wx = (log.x[j + 1] - log.x[j]) / d - c[0];
        let wy = (log.y[j + 1] - log.y[j]) / d - c[1];
        let k = if back { j + 1 } else { j };
        for (q, x) in [co * wx + s * wy, -s * wx + co * wy, dpsi / d, log.tau1[k], log.tau2[k]]
            .into_iter()
            .enumerate()
        {
            out[q].push(x);
        }
    }
    out
}

fn body(log: &Log, opt: &IdentifyOptions, half: f64) -> Result<Body> {
    let st = steps(log, opt.current);
    let (a, [u, v, r, tau1, tau2]) =
        step_kernel(&log.t, [&st[0], &st[1], &st[2], &st[3], &st[4]], half).map_err(|i| Error::Parse {
            path: log.source.clone(),
            line: log.lines.get(i).copied().unwrap_or(1),
            col: 1,
            msg: format!(
                "fewer than {} steps within ±{} s of this row: the velocity window needs denser rows here or a wider --smooth",
                super::filter::MIN_WINDOW_STEPS,
                num(half)
            ),
        })?;
    let m = u.len();
    let mut b = Body {
        t: log.t[a..a + m].to_vec(),
        u,
        v,
        r,
        tau1,
        tau2,
        held: false,
    };
    if opt.velocities == VelocitySource::Logged {
        logged(log, opt.current, a, &mut b)?;
    }
    Ok(b)
}

/// The log's own velocities and yaw rate (if given) on the body's rows, and its wrench
/// as held: nothing of them is smoothed.
fn logged(log: &Log, c: [f64; 2], a: usize, b: &mut Body) -> Result<()> {
    let m = b.t.len();
    match (&log.surge, &log.sway, &log.vx, &log.vy) {
        (Some(u), Some(v), _, _) => {
            b.u.copy_from_slice(&u[a..a + m]);
            b.v.copy_from_slice(&v[a..a + m]);
        }
        (_, _, Some(x), Some(y)) => {
            for j in 0..m {
                let (s, co) = log.heading[a + j].sin_cos();
                let (wx, wy) = (x[a + j] - c[0], y[a + j] - c[1]);
                b.u[j] = co * wx + s * wy;
                b.v[j] = -s * wx + co * wy;
            }
        }
        _ => {
            return Err(Error::invalid(
                &log.source,
                "--velocities",
                "logged: the log has neither surge and sway nor vx and vy columns",
            ))
        }
    }
    if let Some(r) = &log.yaw_rate {
        b.r.copy_from_slice(&r[a..a + m]);
    }
    b.tau1.copy_from_slice(&log.tau1[a..a + m]);
    b.tau2.copy_from_slice(&log.tau2[a..a + m]);
    b.held = true;
    Ok(())
}

/// Least squares of one equation.
struct Fit<const P: usize> {
    beta: [f64; P],
    se: [f64; P],
    independence: [f64; P],
    norm: [f64; P],
    resid_rms: f64,
    y_rms: f64,
}

fn fit<const P: usize>(x: &[[f64; P]], y: &[f64], lag: usize) -> Fit<P> {
    let n = x.len();
    let mut norm = [0.0; P];
    for row in x {
        for j in 0..P {
            norm[j] += row[j] * row[j];
        }
    }
    let norm = norm.map(f64::sqrt);
    let scale = norm.map(|v| if v > 0.0 { 1.0 / v } else { 0.0 });
    let mut g = nalgebra::SMatrix::<f64, P, P>::zeros();
    let mut xty = nalgebra::SVector::<f64, P>::zeros();
    for (row, &yk) in x.iter().zip(y) {
        for i in 0..P {
            let xi = row[i] * scale[i];
            xty[i] += xi * yk;
            for j in 0..P {
                g[(i, j)] += xi * row[j] * scale[j];
            }
        }
    }
    let mut out = Fit {
        beta: [0.0; P],
        se: [f64::INFINITY; P],
        independence: [0.0; P],
        norm,
        resid_rms: f64::NAN,
        y_rms: (y.iter().map(|v| v * v).sum::<f64>() / n.max(1) as f64).sqrt(),
    };
    // a zero column leaves its row and column of g zero: a unit diagonal there solves
    // the others' problem alone (and gives the dead coefficient 0)
    for j in 0..P {
        if norm[j] == 0.0 {
            g[(j, j)] = 1.0;
        }
    }
    let Some(gi) = g.try_inverse() else {
        return out;
    };
    let bs = gi * xty;
    for j in 0..P {
        out.independence[j] = (1.0 / gi[(j, j)]).max(0.0).sqrt();
        out.beta[j] = bs[j] * scale[j];
    }
    let e: Vec<f64> = x
        .iter()
        .zip(y)
        .map(|(row, &yk)| yk - (0..P).map(|j| row[j] * out.beta[j]).sum::<f64>())
        .collect();
    out.resid_rms = (e.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    let cov = gi * hac(x, &e, &scale, lag) * gi * (n as f64 / n.saturating_sub(P).max(1) as f64);
    // the HAC sum can nearly cancel (the derivative's noise has negative lags): the
    // jackknife over blocks guards it, and the larger of the two is stated
    let jk = jackknife(x, y, &scale, &g, &xty, lag);
    for j in 0..P {
        let h = cov[(j, j)].max(0.0);
        let v = jk.map_or(h, |c| h.max(c[(j, j)]));
        out.se[j] = v.sqrt() * scale[j];
    }
    out
}

/// Delete-a-block jackknife covariance of the scaled coefficients over contiguous blocks
/// of rows at least four correlation spans long (`lag` rows each span); None for fewer
/// than 8 blocks.
fn jackknife<const P: usize>(
    x: &[[f64; P]],
    y: &[f64],
    scale: &[f64; P],
    g: &nalgebra::SMatrix<f64, P, P>,
    xty: &nalgebra::SVector<f64, P>,
    lag: usize,
) -> Option<nalgebra::SMatrix<f64, P, P>> {
    let len = 4 * lag.max(1);
    let blocks = (x.len() / len).min(20);
    if blocks < 8 {
        return None;
    }
    let mut betas = Vec::with_capacity(blocks);
    for b in 0..blocks {
        let (lo, hi) = (b * x.len() / blocks, (b + 1) * x.len() / blocks);
        let (mut gb, mut hb) = (*g, *xty);
        for (row, &yk) in x[lo..hi].iter().zip(&y[lo..hi]) {
            for i in 0..P {
                let xi = row[i] * scale[i];
                hb[i] -= xi * yk;
                for j in 0..P {
                    gb[(i, j)] -= xi * row[j] * scale[j];
                }
            }
        }
        betas.push(gb.try_inverse()? * hb);
    }
    let mean = betas.iter().fold(nalgebra::SVector::<f64, P>::zeros(), |a, b| a + b) / blocks as f64;
    let k = (blocks - 1) as f64 / blocks as f64;
    Some(betas.iter().fold(nalgebra::SMatrix::<f64, P, P>::zeros(), |a, b| {
        let d = b - mean;
        a + d * d.transpose() * k
    }))
}

/// Σ over lags |k| ≤ L of Σₜ zₜ zₜ₊ₖᵀ, zₜ = xₜ eₜ (scaled columns): the long-run
/// covariance of the score. The rows' correlation has a finite span (the kernel's and
/// the velocity fit's), so the lags are weighted alike up to it; if that is not
/// positive definite, Bartlett weights over twice the span are used.
fn hac<const P: usize>(x: &[[f64; P]], e: &[f64], scale: &[f64; P], lag: usize) -> nalgebra::SMatrix<f64, P, P> {
    let z: Vec<[f64; P]> = x
        .iter()
        .zip(e)
        .map(|(row, &ek)| std::array::from_fn(|j| row[j] * scale[j] * ek))
        .collect();
    let sum = |weight: &dyn Fn(usize) -> f64, l: usize| {
        let mut s = nalgebra::SMatrix::<f64, P, P>::zeros();
        for k in 0..=l.min(z.len().saturating_sub(1)) {
            let w = weight(k);
            for t in 0..z.len() - k {
                for i in 0..P {
                    for j in 0..P {
                        let c = z[t][i] * z[t + k][j];
                        s[(i, j)] += w * c;
                        if k > 0 {
                            s[(j, i)] += w * c;
                        }
                    }
                }
            }
        }
        s
    };
    let s = sum(&|_| 1.0, lag);
    if s.cholesky().is_some() {
        return s;
    }
    let l2 = 2 * lag;
    sum(&|k| 1.0 - k as f64 / (l2 + 1) as f64, l2)
}

/// Names and units of the three equations and their terms.
const SURGE: (&str, &str, [&str; 3]) = ("surge", "m/s²", ["l1", "l2", "l3"]);
const YAW: (&str, &str, [&str; 2]) = ("yaw", "rad/s²", ["l4", "l5"]);
const SWAY: (&str, &str, [&str; 2]) = ("sway", "m/s²", ["l6", "l7"]);

/// What each term multiplies, for messages.
fn regressor(name: &str) -> &'static str {
    match name {
        "l1" => "u in the surge equation (surge speed)",
        "l2" => "v·r in the surge equation (sway while turning)",
        "l3" => "τ₁ in the surge equation (thrust)",
        "l4" => "r in the yaw equation (turning)",
        "l5" => "τ₂ in the yaw equation (differential thrust)",
        "l6" => "v in the sway equation (sway)",
        _ => "u·r in the sway equation (turning at speed)",
    }
}

/// Check the options and choose the windows: (smooth, window) widths in seconds.
fn windows(log: &Log, opt: &IdentifyOptions) -> Result<(f64, f64, f64)> {
    let p = log.source.as_path();
    for (k, c) in opt.current.iter().enumerate() {
        super::maneuver::trial_bounds::CURRENT.check(p, &format!("--current[{k}]"), *c)?;
    }
    let n = log.t.len();
    if n < 20 {
        return Err(Error::invalid(
            p,
            "rows",
            format!("{n} rows: identification needs at least 20"),
        ));
    }
    let h = median_spacing(&log.t);
    let smooth = match opt.smooth_s {
        Some(s) => super::maneuver::trial_bounds::SMOOTH.check(p, "--smooth", s)?,
        None => (6.0 * h).max(0.1),
    };
    let window = match opt.window_s {
        Some(w) => super::maneuver::trial_bounds::WINDOW.check(p, "--window", w)?,
        None => (20.0 * h).max(1.0),
    };
    if smooth > window {
        return Err(Error::invalid(
            p,
            "--smooth",
            format!(
                "{} s is wider than the equation kernel's {} s (--window): the velocity window must be the narrower",
                num(smooth),
                num(window)
            ),
        ));
    }
    // the kernel cannot bridge a hole wider than itself, and the fit's rows (one every
    // tenth of a kernel) stay at most 10 per log row
    if let Some(j) = (1..n).find(|&j| !(log.t[j] - log.t[j - 1] <= window)) {
        return Err(Error::Parse {
            path: log.source.clone(),
            line: log.lines.get(j).copied().unwrap_or(1),
            col: 1,
            msg: format!(
                "t = {} is {} s after the previous row's {}: a gap between rows must be at most the equation kernel's width {} s (--window, at most {} s); split the log at the gap",
                num(log.t[j]),
                num(log.t[j] - log.t[j - 1]),
                num(log.t[j - 1]),
                num(window),
                num(super::maneuver::trial_bounds::WINDOW.hi)
            ),
        });
    }
    let span = log.t[n - 1] - log.t[0];
    let need = smooth + 4.0 * window;
    if span < need {
        return Err(Error::invalid(
            p,
            "rows",
            format!(
                "{n} rows over {} s: the fit needs at least {} s (the velocity window {} s and four kernel widths of {} s)",
                fixed(span, 3),
                fixed(need, 3),
                num(smooth),
                num(window)
            ),
        ));
    }
    Ok((smooth, window, h))
}

/// The three filtered equations of a log: each row's regressors and filtered derivative.
struct Equations {
    /// Surge: F[u], F[vr], F[τ₁]; D[u].
    xs: Vec<[f64; 3]>,
    ys: Vec<f64>,
    /// Yaw: F[r], F[τ₂]; D[r].
    xr: Vec<[f64; 2]>,
    yr: Vec<f64>,
    /// Sway: F[v], F[ur]; D[v].
    xv: Vec<[f64; 2]>,
    yv: Vec<f64>,
}

/// The filters of the module doc, steps 1 and 2, on `log`; rows every `stride` s.
fn equations(log: &Log, opt: &IdentifyOptions, smooth: f64, window: f64, stride: f64) -> Result<Equations> {
    let b = body(log, opt, 0.5 * smooth)?;
    let m = Modulator { half: 0.5 * window };
    let (t0, t1) = (b.t[0] + m.half, b.t[b.t.len() - 1] - m.half);
    let count = ((t1 - t0) / stride).floor() as usize + 1;
    let centres: Vec<f64> = (0..count).map(|k| t0 + k as f64 * stride).collect();
    let vr: Vec<f64> = b.v.iter().zip(&b.r).map(|(v, r)| v * r).collect();
    let ur: Vec<f64> = b.u.iter().zip(&b.r).map(|(u, r)| u * r).collect();
    let f = m.apply(
        &b.t,
        [&b.u, &b.v, &b.r, &vr, &ur],
        ([&b.tau1, &b.tau2], if b.held { Some(hold(log)) } else { None }),
        [&b.u, &b.v, &b.r],
        &centres,
    );
    let dy = |q: usize| f.ders.iter().map(|d| d[q]).collect::<Vec<f64>>();
    Ok(Equations {
        xs: f.vals.iter().zip(&f.held).map(|(a, h)| [a[0], a[3], h[0]]).collect(),
        ys: dy(0),
        xr: f.vals.iter().zip(&f.held).map(|(a, h)| [a[2], h[1]]).collect(),
        yr: dy(2),
        xv: f.vals.iter().map(|a| [a[1], a[4]]).collect(),
        yv: dy(1),
    })
}

/// White-noise σ of a signal from its fourth differences (variance 70σ² each; the
/// median of their magnitudes is robust to the signal's rare fast changes).
fn noise_sigma(x: &[f64]) -> f64 {
    let mut d: Vec<f64> = x
        .windows(5)
        .map(|w| (w[0] - 4.0 * w[1] + 6.0 * w[2] - 4.0 * w[3] + w[4]).abs())
        .collect();
    if d.is_empty() {
        return 0.0;
    }
    let mid = d.len() / 2;
    let (_, m, _) = d.select_nth_unstable_by(mid, f64::total_cmp);
    *m / (0.6745 * 70f64.sqrt())
}

/// The log with fresh white noise added to each measured signal at the level its own
/// fourth differences show (seeded: the same log gives the same noise).
fn renoised(log: &Log) -> Log {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x6964_656e_7400_0001);
    let mut gauss = move || {
        let u1: f64 = rng.random::<f64>().max(1e-300);
        let u2: f64 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let mut out = log.clone();
    let sp = noise_sigma(&log.x).max(noise_sigma(&log.y));
    let mut add = |x: &mut Vec<f64>, s: f64| x.iter_mut().for_each(|v| *v += s * gauss());
    add(&mut out.x, sp);
    add(&mut out.y, sp);
    add(&mut out.heading, noise_sigma(&log.heading));
    for col in [
        &mut out.surge,
        &mut out.sway,
        &mut out.yaw_rate,
        &mut out.vx,
        &mut out.vy,
    ]
    .into_iter()
    .flatten()
    {
        let s = noise_sigma(col);
        add(col, s);
    }
    out
}

/// Per column of each equation, the norm of its change when fresh noise of the log's own
/// level is added: what the measurement noise alone puts into it.
fn noise_floor(
    log: &Log,
    opt: &IdentifyOptions,
    smooth: f64,
    window: f64,
    stride: f64,
    eq: &Equations,
) -> Result<[f64; 7]> {
    let e = equations(&renoised(log), opt, smooth, window, stride)?;
    let mut f = [0.0; 7];
    for (a, b) in e.xs.iter().zip(&eq.xs) {
        (0..3).for_each(|j| f[j] += (a[j] - b[j]).powi(2));
    }
    for (a, b) in e.xr.iter().zip(&eq.xr) {
        (0..2).for_each(|j| f[3 + j] += (a[j] - b[j]).powi(2));
    }
    for (a, b) in e.xv.iter().zip(&eq.xv) {
        (0..2).for_each(|j| f[5 + j] += (a[j] - b[j]).powi(2));
    }
    Ok(f.map(f64::sqrt))
}

/// Identify l₁…l₇ from `log`. Errors name the log file and, for a log that does not
/// excite some terms, each of them ([`Error::NotExcited`]).
pub fn identify(log: &Log, opt: &IdentifyOptions) -> Result<Identification> {
    let (smooth, window, h) = windows(log, opt)?;
    let stride = (0.1 * window).max(h);
    let eq = equations(log, opt, smooth, window, stride)?;
    let floor = noise_floor(log, opt, smooth, window, stride, &eq)?;
    let lag = ((window + smooth) / stride).ceil() as usize;
    let fs = fit(&eq.xs, &eq.ys, lag);
    let fr = fit(&eq.xr, &eq.yr, lag);
    let fw = fit(&eq.xv, &eq.yv, lag);
    let mut estimates = Vec::with_capacity(7);
    let mut equations = Vec::with_capacity(3);
    let mut weak = Vec::new();
    collect(
        &fs,
        SURGE,
        [floor[0], floor[1], floor[2]],
        &mut estimates,
        &mut equations,
        &mut weak,
    );
    collect(
        &fr,
        YAW,
        [floor[3], floor[4]],
        &mut estimates,
        &mut equations,
        &mut weak,
    );
    collect(
        &fw,
        SWAY,
        [floor[5], floor[6]],
        &mut estimates,
        &mut equations,
        &mut weak,
    );
    if !weak.is_empty() {
        return Err(not_excited(&log.source, &weak));
    }
    let l = |name: &str| {
        estimates
            .iter()
            .find(|e: &&Estimate| e.name == name)
            .map_or(f64::NAN, |e| e.value)
    };
    let model = Model {
        l1: l("l1"),
        l2: l("l2"),
        l3: l("l3"),
        l4: l("l4"),
        l5: l("l5"),
        l6: l("l6"),
        l7: l("l7"),
    };
    estimates.sort_by(|a, b| a.name.cmp(b.name));
    let n = log.t.len();
    Ok(Identification {
        source: log.source.display().to_string(),
        format: log.format,
        robot: log.robot,
        rows: n,
        duration_s: log.t[n - 1] - log.t[0],
        rate_hz: 1.0 / h,
        velocities: opt.velocities,
        current: opt.current,
        smooth_s: smooth,
        window_s: window,
        fit_rows: eq.ys.len(),
        lag_rows: lag,
        model,
        estimates,
        equations,
    })
}

/// Why a term is not identified: (term, reason).
type Weak = (&'static str, String);

fn collect<const P: usize>(
    f: &Fit<P>,
    eq: (&'static str, &'static str, [&'static str; P]),
    floor: [f64; P],
    est: &mut Vec<Estimate>,
    eqs: &mut Vec<Equation>,
    weak: &mut Vec<Weak>,
) {
    let (name, unit, terms) = eq;
    for j in 0..P {
        // the column's own part (not explained by the others) over what noise puts in it
        let snr = if floor[j] > 0.0 {
            f.norm[j] * f.independence[j] / floor[j]
        } else {
            f64::INFINITY
        };
        let why = if f.norm[j] == 0.0 {
            Some(format!("its column {} is zero", regressor(terms[j])))
        } else if !(f.independence[j] >= MIN_INDEPENDENCE) {
            Some(format!(
                "its column {} is collinear with the others (independent part {:.1e})",
                regressor(terms[j]),
                f.independence[j]
            ))
        } else if !(snr >= MIN_SIGNAL_TO_NOISE) {
            Some(format!(
                "its column {} stands only {} times above what the log's measurement noise puts in it (independent part {:.2})",
                regressor(terms[j]),
                fixed(snr, 2),
                f.independence[j]
            ))
        } else if f.beta[j] == 0.0 {
            Some(format!(
                "its estimate is exactly 0: the filtered derivative does not respond to its column {} (independent part {:.2})",
                regressor(terms[j]),
                f.independence[j]
            ))
        } else {
            let rel = f.se[j] / f.beta[j].abs();
            (!(rel <= MAX_RELATIVE_ERROR)).then(|| {
                format!(
                    "its standard error is {} % of its value (the column {} carries too little signal; independent part {:.2})",
                    fixed(100.0 * rel, 1),
                    regressor(terms[j]),
                    f.independence[j]
                )
            })
        };
        if let Some(w) = why {
            weak.push((terms[j], w));
        }
        est.push(Estimate {
            name: terms[j],
            value: f.beta[j],
            std_error: f.se[j],
            independence: f.independence[j],
            signal_to_noise: snr,
        });
    }
    eqs.push(Equation {
        name,
        unit,
        derivative_rms: f.y_rms,
        residual_rms: f.resid_rms,
    });
}

fn not_excited(path: &Path, weak: &[Weak]) -> Error {
    let terms: Vec<String> = weak.iter().map(|w| w.0.to_string()).collect();
    let detail: Vec<String> = weak.iter().map(|(t, w)| format!("{t}: {w}")).collect();
    Error::NotExcited {
        path: path.to_path_buf(),
        terms,
        msg: format!(
            "{}. A log for identification needs surge, turning at speed and differential thrust together, e.g. `platoon trial VESSEL --maneuver excitation`",
            detail.join("; ")
        ),
    }
}

/// The identified vessel file: `base` with the identified model, as RON, headed by a
/// comment with the fit's figures. Errors if the model is outside the vessel file's
/// ranges (named as the field of the would-be file `out`).
pub fn vessel_ron(base: &VesselFile, base_path: &Path, id: &Identification, out: &Path) -> Result<String> {
    let mut file = base.clone();
    file.model = id.model;
    crate::vessel::model::validate_file(&file, out)?;
    let cfg = ron::ser::PrettyConfig::new().depth_limit(3).struct_names(true);
    let body = crate::config::ron_options()
        .to_string_pretty(&file, cfg)
        .map_err(|e| Error::Write {
            path: out.to_path_buf(),
            source: std::io::Error::other(format!("cannot encode the vessel: {e}")),
        })?;
    let mut head = format!(
        "// {}: identified by `platoon identify` from {} ({} rows, {} s at {} Hz{}),\n// the other fields from {}.\n",
        file.name,
        id.source,
        id.rows,
        fixed(id.duration_s, 2),
        fixed(id.rate_hz, 1),
        id.robot.map_or(String::new(), |r| format!(", vessel {r}")),
        base_path.display()
    );
    head.push_str(&format!(
        "// Velocities from {}, velocity fit {} s, equation kernel {} s, current ({}, {}) m/s (docs/model.md,\n// \"Trials and identification\"). Estimates ± standard error:\n",
        match id.velocities {
            VelocitySource::Positions => "the positions and heading",
            VelocitySource::Logged => "the logged velocities",
        },
        num(id.smooth_s),
        num(id.window_s),
        num(id.current[0]),
        num(id.current[1])
    ));
    for e in &id.estimates {
        head.push_str(&format!("//   {} = {:.6e} ± {:.2e}\n", e.name, e.value, e.std_error));
    }
    for q in &id.equations {
        head.push_str(&format!(
            "//   {} equation: residual RMS {:.3e} {} of a derivative RMS {:.3e}\n",
            q.name, q.residual_rms, q.unit, q.derivative_rms
        ));
    }
    Ok(head + &body + "\n")
}
