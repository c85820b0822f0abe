//! Claim 2 on the mean rate over `metrics.rate_window_s`: on a synthetic trajectory of
//! two robots moving at ω̇ = 0.05 with an alternating ±ε jitter on ω (what position
//! noise does to a physical plant's ω), the sampled ω̇ fails claim 2 and the 1 s mean
//! rate passes; the reported spread equals the one computed here in closed form.

use platoon::world::PlatoonTest;
use platoon::{evaluate, RobotSample, Trajectory};

fn jittered(eps: f64) -> Trajectory {
    let mut tr = Trajectory::new(2, 3);
    let (hz, nu) = (20.0, 0.05);
    for k in 0..=400 {
        let t = k as f64 / hz;
        tr.times.push(t);
        tr.min_gap_between.push(f64::INFINITY);
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        for i in 0..2 {
            // robot 1 jitters, robot 0 does not; ω̇ sampled as the per-sample difference
            let j = if i == 1 { sign * eps } else { 0.0 };
            let jp = if i == 1 { -sign * eps } else { 0.0 };
            let omega = 0.5 * i as f64 + nu * t + j;
            let omega_dot = if k == 0 { nu } else { nu + (j - jp) * hz };
            tr.samples.push(RobotSample {
                omega,
                omega_dot,
                alive: true,
                ..Default::default()
            });
        }
    }
    tr
}

#[test]
fn a_mean_rate_window_measures_the_speed_not_the_jitter() {
    let eps = 2e-4;
    let tr = jittered(eps);
    let mut spec = PlatoonTest {
        final_window_s: 5.0,
        tol_phi: 0.1,
        tol_omega_dot: 0.005,
        min_speed: 0.025,
        ..Default::default()
    };
    let sampled = evaluate(&tr, &spec, 0.4, 0.6);
    // per sample: robot 2 is ±2ε·20 Hz = ±0.008 off ν, robot 1 on it
    assert!((sampled.window_omega_dot_spread - 2.0 * eps * 20.0).abs() < 1e-9);
    assert!(!sampled.claims.common_speed);
    spec.rate_window_s = 1.0;
    let mean = evaluate(&tr, &spec, 0.4, 0.6);
    // over 1 s (20 samples, an even number) the jitter cancels: spread 0
    assert!(mean.window_omega_dot_spread < 1e-12, "{}", mean.window_omega_dot_spread);
    assert!((mean.window_min_abs_omega_dot - 0.05).abs() < 1e-12);
    assert!(mean.claims.common_speed);
    // 1.025 s puts t − W midway between samples, where the interpolated jitter is 0:
    // the spread is ε/W
    spec.rate_window_s = 1.025;
    let odd = evaluate(&tr, &spec, 0.4, 0.6);
    let worst = eps / 1.025;
    assert!(
        (odd.window_omega_dot_spread - worst).abs() < 1e-9,
        "{} vs {worst}",
        odd.window_omega_dot_spread
    );
}
