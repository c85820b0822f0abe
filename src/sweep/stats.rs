//! The statistics of a sweep's tables, each a pure function of its counts (and, for the
//! bootstrap, of its seed), so a sweep's files stay byte-identical however they are
//! run:
//!
//! - [`wilson`]: the Wilson score interval of a binomial proportion (95 %: z = 1.959964),
//!   (p̂ + z²/2n ± z √(p̂(1−p̂)/n + z²/4n²)) / (1 + z²/n); it stays inside [0, 1] and is
//!   not degenerate at 0 or n successes (Wilson 1927; Brown, Cai & DasGupta 2001).
//! - [`paired_difference`]: the difference of two paired proportions p₁ − p₂ = (b − c)/n
//!   with the Bonett–Price (2012) adjusted Wald interval (one added to each discordant
//!   count, two to n), which keeps a width when no pair is discordant.
//! - [`mcnemar_exact`]: the exact two-sided McNemar test, p = min(1, 2 P(X ≤ min(b, c)))
//!   for X ~ Binomial(b + c, ½) over the discordant pairs b, c.
//! - [`holm`]: Holm's step-down adjustment of a family of p-values.
//! - [`bootstrap`]: percentile intervals of the mean and the median from
//!   [`BOOTSTRAP_RESAMPLES`] resamples drawn with ChaCha8 from a given seed.
//!
//! Not covered: which counts go in (the sweep's rows, `report`).

use rand::{Rng, SeedableRng};

/// z of a two-sided 95 % interval: Φ⁻¹(0.975).
pub const Z95: f64 = 1.959_963_984_540_054;

/// Resamples of a bootstrap interval.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// Wilson score interval (low, high) of `k` successes in `n` trials at z (n = 0: [0, 1]).
pub fn wilson(k: usize, n: usize, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (kf, nf) = (k as f64, n as f64);
    let p = kf / nf;
    let z2 = z * z;
    let den = 1.0 + z2 / nf;
    let centre = p + z2 / (2.0 * nf);
    let half = z * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt();
    // exact ends at 0 and n successes (the formula gives them up to rounding)
    let lo = if k == 0 { 0.0 } else { ((centre - half) / den).max(0.0) };
    let hi = if k == n { 1.0 } else { ((centre + half) / den).min(1.0) };
    (lo, hi)
}

/// Half-width of the Wilson 95 % interval at an observed rate `p` with `n` cases (the
/// sample-size plan: p = ½ is the widest).
pub fn wilson_half_width(p: f64, n: usize) -> f64 {
    if n == 0 {
        return 0.5;
    }
    let nf = n as f64;
    let z2 = Z95 * Z95;
    Z95 * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt() / (1.0 + z2 / nf)
}

/// A paired 2×2 table: `both` succeed, `a_only`, `b_only`, `neither`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Paired {
    /// Both arms succeed.
    pub both: usize,
    /// Only the first arm succeeds.
    pub a_only: usize,
    /// Only the second arm succeeds.
    pub b_only: usize,
    /// Neither succeeds.
    pub neither: usize,
}

impl Paired {
    /// Number of pairs.
    pub fn n(&self) -> usize {
        self.both + self.a_only + self.b_only + self.neither
    }
}

/// The difference of the paired success rates, rate(a) − rate(b) = (a_only − b_only)/n,
/// with the Bonett–Price (2012) adjusted Wald 95 % interval: with p̃₁ = (a_only + 1)/(n + 2)
/// and p̃₂ = (b_only + 1)/(n + 2), (p̃₁ − p̃₂) ± z √((p̃₁ + p̃₂ − (p̃₁ − p̃₂)²)/(n + 2)),
/// clamped to [−1, 1]; (difference, low, high). No pairs: (0, −1, 1).
pub fn paired_difference(t: &Paired) -> (f64, f64, f64) {
    let n = t.n();
    if n == 0 {
        return (0.0, -1.0, 1.0);
    }
    let nf = n as f64;
    let diff = (t.a_only as f64 - t.b_only as f64) / nf;
    let p1 = (t.a_only as f64 + 1.0) / (nf + 2.0);
    let p2 = (t.b_only as f64 + 1.0) / (nf + 2.0);
    let d = p1 - p2;
    let half = Z95 * ((p1 + p2 - d * d) / (nf + 2.0)).max(0.0).sqrt();
    (diff, (d - half).max(-1.0), (d + half).min(1.0))
}

/// Exact two-sided McNemar p-value of `b` and `c` discordant pairs.
pub fn mcnemar_exact(b: usize, c: usize) -> f64 {
    let m = b + c;
    if m == 0 {
        return 1.0;
    }
    let k = b.min(c);
    // P(X ≤ k) for X ~ Bin(m, ½), the terms in log space (m may be thousands)
    let ln2 = std::f64::consts::LN_2;
    let mut ln_choose = 0.0; // ln C(m, 0)
    let mut tail = 0.0;
    for i in 0..=k {
        if i > 0 {
            ln_choose += ((m - i + 1) as f64).ln() - (i as f64).ln();
        }
        tail += (ln_choose - m as f64 * ln2).exp();
    }
    (2.0 * tail).min(1.0)
}

/// Holm's step-down adjustment of `p` (same order): the i-th smallest times (m − i),
/// kept monotone and at most 1.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut idx: Vec<usize> = (0..m).collect();
    idx.sort_by(|&a, &b| p[a].total_cmp(&p[b]).then(a.cmp(&b)));
    let mut out = vec![1.0; m];
    let mut run = 0.0_f64;
    for (rank, &i) in idx.iter().enumerate() {
        run = run.max(((m - rank) as f64 * p[i]).min(1.0));
        out[i] = run;
    }
    out
}

/// The median of `v` (sorted in place; NaN for none).
pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Percentile bootstrap 95 % intervals of the mean and the median of `v`:
/// ((mean, low, high), (median, low, high)) from [`BOOTSTRAP_RESAMPLES`] resamples of
/// len(v) drawn with replacement (ChaCha8 from `seed`); the 2.5 % and 97.5 % points are
/// the order statistics ⌊0.025 B⌋ and ⌈0.975 B⌉ − 1 of the B resampled statistics.
pub fn bootstrap(v: &[f64], seed: u64) -> ((f64, f64, f64), (f64, f64, f64)) {
    let n = v.len();
    if n == 0 {
        let nan = (f64::NAN, f64::NAN, f64::NAN);
        return (nan, nan);
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    let med = median(&mut v.to_vec());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut means = Vec::with_capacity(BOOTSTRAP_RESAMPLES);
    let mut meds = Vec::with_capacity(BOOTSTRAP_RESAMPLES);
    let mut buf = vec![0.0; n];
    for _ in 0..BOOTSTRAP_RESAMPLES {
        for x in buf.iter_mut() {
            *x = v[rng.random_range(0..n)];
        }
        means.push(buf.iter().sum::<f64>() / n as f64);
        meds.push(median(&mut buf));
    }
    means.sort_by(f64::total_cmp);
    meds.sort_by(f64::total_cmp);
    let b = BOOTSTRAP_RESAMPLES as f64;
    let (lo, hi) = ((0.025 * b).floor() as usize, (0.975 * b).ceil() as usize - 1);
    ((mean, means[lo], means[hi]), (med, meds[lo], meds[hi]))
}
