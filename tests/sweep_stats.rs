//! The sweep's statistics against values computed independently: Wilson intervals
//! against closed forms and published values, McNemar against hand-computed binomial
//! sums, the bootstrap against the known sampling distribution of a known sample.

use platoon::sweep::stats::{bootstrap, holm, mcnemar_exact, paired_difference, wilson, Paired, Z95};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn wilson_matches_closed_forms_and_published_values() {
    let z2 = Z95 * Z95;
    for n in [1usize, 4, 10, 40, 1000] {
        let nf = n as f64;
        // 0 successes: [0, z²/(n + z²)]; n successes: [n/(n + z²), 1]
        let (lo, hi) = wilson(0, n, Z95);
        assert_eq!(lo, 0.0);
        assert!(close(hi, z2 / (nf + z2), 1e-12), "n = {n}: {hi}");
        let (lo, hi) = wilson(n, n, Z95);
        assert_eq!(hi, 1.0);
        assert!(close(lo, nf / (nf + z2), 1e-12), "n = {n}: {lo}");
    }
    // half of n: symmetric about ½, half-width z √(n + z²/4)... / (n + z²) · √n... written out
    // for n = 10: (5 + z²/2 ± z √(2.5 + z²/4)) / (10 + z²)
    let (lo, hi) = wilson(5, 10, Z95);
    let h = Z95 * (2.5 + z2 / 4.0).sqrt();
    assert!(close(lo, (5.0 + z2 / 2.0 - h) / (10.0 + z2), 1e-12));
    assert!(close(hi, (5.0 + z2 / 2.0 + h) / (10.0 + z2), 1e-12));
    assert!(close(lo, 0.2366, 5e-5) && close(hi, 0.7634, 5e-5), "{lo} {hi}");
    // Newcombe (1998), Statistics in Medicine 17:857, Table II, method 3 (Wilson score)
    for (k, n, want) in [
        (81, 263, (0.2553, 0.3662)),
        (15, 148, (0.0624, 0.1605)),
        (0, 20, (0.0, 0.1611)),
        (1, 29, (0.0061, 0.1718)),
    ] {
        let (lo, hi) = wilson(k, n, Z95);
        assert!(
            close(lo, want.0, 5e-5) && close(hi, want.1, 5e-5),
            "{k}/{n}: [{lo}, {hi}] vs {want:?}"
        );
    }
    // the example: 40 cases at about 70 % → about ±14 points
    let (lo, hi) = wilson(28, 40, Z95);
    assert!(close(hi - lo, 0.28, 0.01), "{lo} {hi}");
}

#[test]
fn mcnemar_is_the_hand_computed_binomial_tail() {
    // 0 vs 6 discordant: 2 · 2⁻⁶
    assert!(close(mcnemar_exact(0, 6), 2.0 / 64.0, 1e-15));
    assert!(close(mcnemar_exact(6, 0), 2.0 / 64.0, 1e-15));
    // 0 vs 5: 2 · 2⁻⁵ = 0.0625, not significant
    assert!(close(mcnemar_exact(0, 5), 0.0625, 1e-15));
    // 2 vs 8: 2 · (C(10,0) + C(10,1) + C(10,2)) / 2¹⁰ = 2 · 56/1024
    assert!(close(mcnemar_exact(2, 8), 112.0 / 1024.0, 1e-15));
    // 3 vs 12: 2 · (1 + 15 + 105 + 455) / 2¹⁵
    assert!(close(mcnemar_exact(12, 3), 2.0 * 576.0 / 32768.0, 1e-15));
    // balanced or none: 1
    assert_eq!(mcnemar_exact(5, 5), 1.0);
    assert_eq!(mcnemar_exact(0, 0), 1.0);
    // thousands of discordant pairs stay finite and tiny, not NaN
    let p = mcnemar_exact(1000, 2000);
    assert!(p > 0.0 && p < 1e-70, "{p}");
}

#[test]
fn holm_steps_down() {
    // sorted 0.01, 0.02, 0.04 → 0.03, 0.04, 0.04
    let a = holm(&[0.04, 0.01, 0.02]);
    assert!(
        close(a[0], 0.04, 1e-15) && close(a[1], 0.03, 1e-15) && close(a[2], 0.04, 1e-15),
        "{a:?}"
    );
    assert_eq!(holm(&[0.9, 0.8]), vec![1.0, 1.0]);
}

#[test]
fn paired_difference_interval_behaves() {
    // no discordant pairs: difference 0, an interval around it
    let t = Paired {
        both: 20,
        a_only: 0,
        b_only: 0,
        neither: 20,
    };
    let (d, lo, hi) = paired_difference(&t);
    assert!(d == 0.0 && close(-lo, hi, 1e-12));
    // Bonett–Price by hand: p̃ = 1/42 each, half-width z √((2/42)/42)
    assert!(close(hi, Z95 * (2.0f64 / 42.0 / 42.0).sqrt(), 1e-12), "{hi}");
    // mirror image: the interval flips
    let t1 = Paired {
        both: 10,
        a_only: 12,
        b_only: 3,
        neither: 15,
    };
    let t2 = Paired {
        a_only: 3,
        b_only: 12,
        ..t1
    };
    let (d1, l1, h1) = paired_difference(&t1);
    let (d2, l2, h2) = paired_difference(&t2);
    assert!(close(d1, 9.0 / 40.0, 1e-15) && close(d1, -d2, 1e-15));
    assert!(close(l1, -h2, 1e-12) && close(h1, -l2, 1e-12));
    assert!(
        l1 > 0.0 && h1 < 1.0,
        "significant by McNemar ({}) and excluding 0",
        mcnemar_exact(12, 3)
    );
    // the extreme: all discordant one way stays within [−1, 1]
    let (d, lo, hi) = paired_difference(&Paired {
        both: 0,
        a_only: 0,
        b_only: 8,
        neither: 0,
    });
    assert!(d == -1.0 && lo == -1.0 && hi < 0.0 && hi > -1.0);
    // by hand: p̃₁ = 1/10, p̃₂ = 9/10, −0.8 + z √((1 − 0.64)/10)
    assert!(close(hi, -0.8 + Z95 * (0.036f64).sqrt(), 1e-12), "{hi}");
}

#[test]
fn bootstrap_matches_the_sampling_distribution_of_a_known_sample() {
    // the 400 quantiles (i + ½)/400 of U(0, 1): mean ½, sd 1/√12; the mean's standard
    // error sd/√n and the median's 1/(2 f(m) √n) = 1/(2√n) (f = 1)
    let n = 400;
    let v: Vec<f64> = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
    let ((m, mlo, mhi), (md, dlo, dhi)) = bootstrap(&v, 7);
    assert!(close(m, 0.5, 1e-12) && close(md, 0.5, 1e-12));
    let se_mean = (1.0f64 / 12.0).sqrt() / (n as f64).sqrt();
    let se_median = 1.0 / (2.0 * (n as f64).sqrt());
    for (lo, hi, se, what, tol) in [(mlo, mhi, se_mean, "mean", 0.15), (dlo, dhi, se_median, "median", 0.3)] {
        let half = 0.5 * (hi - lo);
        assert!(
            close(half / (Z95 * se), 1.0, tol),
            "{what}: half-width {half} vs theory {}",
            Z95 * se
        );
        assert!(lo < 0.5 && hi > 0.5, "{what}: [{lo}, {hi}]");
    }
    // seeded: the same seed gives the same interval, another seed another
    assert_eq!(bootstrap(&v, 7), bootstrap(&v, 7));
    assert_ne!(bootstrap(&v, 7), bootstrap(&v, 8));
    // a constant sample has a degenerate interval
    assert_eq!(bootstrap(&[0.3; 9], 1).0, (0.3, 0.3, 0.3));
}

#[test]
fn turbulence_has_the_ornstein_uhlenbeck_variance_and_correlation_time() {
    use platoon::vessel::{Current, Turbulence};
    let (sigma, tau) = (0.08, 2.0);
    let mut tb = Turbulence {
        sigma,
        tau,
        seed: None,
        h: tau / 20.0,
        series: Vec::new(),
    };
    // 20,000 correlation times: the estimators' relative errors are about √(2τ/T) ≈ 1 %
    let t_end = 20_000.0 * tau;
    tb.realise(42, t_end);
    let x: Vec<f64> = tb
        .series
        .iter()
        .map(|v| v[0])
        .chain(tb.series.iter().map(|v| v[1]))
        .collect();
    let half = tb.series.len();
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64;
    assert!(mean.abs() < 0.03 * sigma, "mean {mean}");
    assert!(
        (var / (sigma * sigma) - 1.0).abs() < 0.05,
        "variance {var} vs σ² {}",
        sigma * sigma
    );
    // autocorrelation at lag τ (20 samples): e^{−1}; the correlation time from the lag-1
    // autocorrelation ρ = e^{−h/τ}
    let acf = |lag: usize| -> f64 {
        let mut s = 0.0;
        let mut n = 0usize;
        for axis in [&x[..half], &x[half..]] {
            for k in 0..axis.len() - lag {
                s += (axis[k] - mean) * (axis[k + lag] - mean);
                n += 1;
            }
        }
        s / n as f64 / var
    };
    let r20 = acf(20);
    assert!((r20 - (-1.0f64).exp()).abs() < 0.03, "ρ(τ) = {r20}");
    let tau_hat = -tb.h / acf(1).ln();
    assert!((tau_hat / tau - 1.0).abs() < 0.05, "τ̂ = {tau_hat}");
    // as a current: continuous between samples, the same everywhere
    let c = Current::Turbulence(tb.clone());
    let (v0, _) = c.sample([0.0, 0.0], 1.0 + 1e-9, [0.0, 0.0]);
    let (v1, _) = c.sample([1.0, -2.0], 1.0, [0.0, 0.0]);
    assert!((v0[0] - v1[0]).abs() < 1e-6 && (v0[1] - v1[1]).abs() < 1e-6);
    // seeded
    let mut again = Turbulence {
        series: Vec::new(),
        ..tb
    };
    again.realise(42, t_end);
    assert_eq!(again.series, tb.series);
}
