//! Readable reports of a trial and of an identification (what the command line prints).

use super::identify::{Identification, VelocitySource};
use super::metrics::{DecayFit, Excitation, Metrics, Spiral, Stopping, TurningCircle, Zigzag};
use super::run::Trial;
use crate::error::num4;
use std::fmt::Write as _;

fn opt(x: Option<f64>, unit: &str) -> String {
    x.map_or("not reached".into(), |v| format!("{} {unit}", num4(v)))
}

/// The trial's report: what ran, then its metrics.
pub fn trial_text(tr: &Trial) -> String {
    let mut o = String::new();
    // writing into a String cannot fail
    let _ = write_trial(&mut o, tr);
    o
}

fn write_trial(o: &mut String, tr: &Trial) -> std::fmt::Result {
    let p = &tr.parameters;
    writeln!(
        o,
        "trial {} of {} ({}): {} s at {} Hz, {} log rows",
        tr.spec.maneuver.name(),
        tr.vessel.file.name,
        tr.vessel.source.display(),
        num4(p.duration_s),
        num4(p.physics_hz),
        tr.log.len()
    )?;
    writeln!(
        o,
        "  thrust {} N per motor, differential {} N, current ({}, {}) m/s, noise σ {} m / {} rad, seed {}",
        num4(p.thrust_n),
        num4(p.differential_n),
        num4(p.current[0]),
        num4(p.current[1]),
        num4(p.position_noise_m),
        num4(p.heading_noise_rad),
        p.seed
    )?;
    match &tr.metrics {
        Metrics::TurningCircle(m) => turning(o, m),
        Metrics::Zigzag(m) => zigzag(o, m),
        Metrics::Spiral(m) => spiral(o, m),
        Metrics::Acceleration(m) => {
            writeln!(
                o,
                "  final surge {} m/s (change over the last 5 %: {})",
                num4(m.final_speed_m_s),
                num4(m.final_drift)
            )?;
            writeln!(
                o,
                "  50 %: {} over {}",
                opt(m.time_to_50_s, "s"),
                opt(m.distance_to_50_m, "m")
            )?;
            writeln!(
                o,
                "  90 %: {} over {}",
                opt(m.time_to_90_s, "s"),
                opt(m.distance_to_90_m, "m")
            )
        }
        Metrics::Stopping(m) => stopping(o, m),
        Metrics::FreeDecay(m) => {
            for (name, f, l) in [
                ("surge", &m.surge, "l1"),
                ("sway", &m.sway, "l6"),
                ("yaw", &m.yaw, "l4"),
            ] {
                writeln!(o, "  {name:5} {}", decay_line(f.as_ref(), l))?;
            }
            Ok(())
        }
        Metrics::Excitation(m) => excitation(o, m),
    }
}

fn turning(o: &mut String, m: &TurningCircle) -> std::fmt::Result {
    writeln!(
        o,
        "  order at {} s, approach surge {} m/s",
        num4(m.order_s),
        num4(m.approach_speed_m_s)
    )?;
    writeln!(
        o,
        "  advance {}, transfer {}",
        opt(m.advance_m, "m"),
        opt(m.transfer_m, "m")
    )?;
    writeln!(o, "  tactical diameter {}", opt(m.tactical_diameter_m, "m"))?;
    writeln!(
        o,
        "  time to 90° {}, to 180° {}",
        opt(m.time_to_90_s, "s"),
        opt(m.time_to_180_s, "s")
    )?;
    let Some(s) = &m.steady else { return Ok(()) };
    writeln!(
        o,
        "  steady turn over [{}, {}] s{}: diameter {} m, speed {} m/s (surge {}, sway {}), yaw rate {} rad/s, drift angle {} rad (yaw-rate spread {})",
        num4(s.window_s[0]),
        num4(s.window_s[1]),
        if s.full_revolution {
            " (last revolution)"
        } else {
            " (last third: less than 1.5 revolutions)"
        },
        num4(s.diameter_m),
        num4(s.speed_m_s),
        num4(s.surge_m_s),
        num4(s.sway_m_s),
        num4(s.yaw_rate_rad_s),
        num4(s.drift_angle_rad),
        num4(s.yaw_rate_spread)
    )
}

fn zigzag(o: &mut String, m: &Zigzag) -> std::fmt::Result {
    writeln!(o, "  threshold {}°, {} switches", num4(m.angle_deg), m.switches_s.len())?;
    writeln!(
        o,
        "  initial turning time {}, period {}",
        opt(m.initial_turn_time_s, "s"),
        opt(m.period_s, "s")
    )?;
    let ov: Vec<String> = m.overshoots_deg.iter().map(|x| num4(*x)).collect();
    let ov = if ov.is_empty() {
        "none complete".into()
    } else {
        ov.join(", ")
    };
    writeln!(o, "  overshoots (°): {ov}")
}

fn spiral(o: &mut String, m: &Spiral) -> std::fmt::Result {
    writeln!(
        o,
        "  {} levels of {} s (means over the last third of each)",
        m.rows.len(),
        num4(m.hold_s)
    )?;
    writeln!(
        o,
        "  {:>10} {:>12} {:>12} {:>12} {:>10} {:>10}",
        "r_d", "Δ (N)", "τ₂ (N·m)", "r (rad/s)", "u (m/s)", "v (m/s)"
    )?;
    for r in &m.rows {
        writeln!(
            o,
            "  {:>10} {:>12} {:>12} {:>12} {:>10} {:>10}",
            r.target_yaw_rate_rad_s.map_or("–".into(), num4),
            num4(r.differential_n),
            num4(r.tau2_n_m),
            num4(r.yaw_rate_rad_s),
            num4(r.surge_m_s),
            num4(r.sway_m_s)
        )?;
    }
    Ok(())
}

fn stopping(o: &mut String, m: &Stopping) -> std::fmt::Result {
    writeln!(
        o,
        "  order at {} s from {} m/s, {} N per motor",
        num4(m.order_s),
        num4(m.approach_speed_m_s),
        num4(m.stop_thrust_n)
    )?;
    writeln!(
        o,
        "  to 10 %: {} over {}",
        opt(m.time_to_10_percent_s, "s"),
        opt(m.distance_to_10_percent_m, "m")
    )?;
    writeln!(
        o,
        "  to a stop: {} over {}",
        opt(m.time_to_stop_s, "s"),
        opt(m.distance_to_stop_m, "m")
    )
}

fn excitation(o: &mut String, m: &Excitation) -> std::fmt::Result {
    writeln!(o, "  {} thrust levels", m.levels)?;
    writeln!(
        o,
        "  RMS surge {} m/s, sway {} m/s, yaw rate {} rad/s; τ₁ {} N, τ₂ {} N·m",
        num4(m.rms[0]),
        num4(m.rms[1]),
        num4(m.rms[2]),
        num4(m.rms_tau[0]),
        num4(m.rms_tau[1])
    )?;
    writeln!(
        o,
        "  largest |surge| {} m/s, |sway| {} m/s, |yaw rate| {} rad/s",
        num4(m.max_abs[0]),
        num4(m.max_abs[1]),
        num4(m.max_abs[2])
    )
}

fn decay_line(f: Option<&DecayFit>, l: &str) -> String {
    match f {
        None => "no decay to fit".into(),
        Some(f) => format!(
            "from {}: time constant {} s ({l} = {} 1/s; {} rows, ln residual RMS {})",
            num4(f.initial),
            num4(f.time_constant_s),
            num4(f.rate_1_s),
            f.rows,
            num4(f.residual_rms)
        ),
    }
}

/// The identification's report: the log, the filters, each estimate ± σ, each equation's fit.
pub fn identify_text(id: &Identification) -> String {
    let mut o = String::new();
    let _ = write_identify(&mut o, id);
    o
}

fn write_identify(o: &mut String, id: &Identification) -> std::fmt::Result {
    writeln!(
        o,
        "identify from {}{}: {} rows over {} s at {} Hz",
        id.source,
        id.robot.map_or(String::new(), |r| format!(" (vessel {r})")),
        id.rows,
        num4(id.duration_s),
        num4(id.rate_hz)
    )?;
    writeln!(
        o,
        "  velocities from {}, velocity fit {} s, equation kernel {} s, {} filtered rows (lags {} in the standard errors), current ({}, {}) m/s",
        match id.velocities {
            VelocitySource::Positions => "positions and heading",
            VelocitySource::Logged => "the logged velocities",
        },
        num4(id.smooth_s),
        num4(id.window_s),
        id.fit_rows,
        id.lag_rows,
        num4(id.current[0]),
        num4(id.current[1])
    )?;
    for e in &id.estimates {
        writeln!(
            o,
            "  {} = {:>13.6e} ± {:.2e} ({} %), independence {}, signal/noise {}",
            e.name,
            e.value,
            e.std_error,
            num4(100.0 * e.std_error / e.value.abs()),
            num4(e.independence),
            if e.signal_to_noise.is_finite() {
                num4(e.signal_to_noise)
            } else {
                // no noise floor: the log is noiseless in that column
                "unbounded (no measurement noise in the log)".into()
            }
        )?;
    }
    for q in &id.equations {
        writeln!(
            o,
            "  {:5} equation: residual RMS {:.3e} {} ({} % of the filtered derivative's RMS {:.3e})",
            q.name,
            q.residual_rms,
            q.unit,
            num4(100.0 * q.residual_rms / q.derivative_rms),
            q.derivative_rms
        )?;
    }
    Ok(())
}
