//! Contacts and clearance minima of the shipped pool worlds, decided by a computation
//! written here: the exact distance of the recorded rectangles (corner–edge distances,
//! a separating-axis overlap test), with the trajectory sampled at the physics rate so
//! that every monitoring instant is recorded. And ω̇ against the rate of the recorded ω
//! for every shipped world.

#[path = "common/rect.rs"]
mod rect;

use platoon::{run, LoadOptions};
use rect::distance;
use std::collections::BTreeMap;
use std::path::Path;

const L: f64 = 0.30;
const W: f64 = 0.12;

fn corners(x: f64, y: f64, psi: f64) -> [[f64; 2]; 4] {
    rect::corners(x, y, psi, L, W)
}

/// A shipped pool world with its trajectory sampled at the physics rate (200 Hz).
fn world_at_physics_rate(name: &str) -> platoon::World {
    let path = format!("worlds/{name}.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    let i = text.find("time: (").expect("a time block");
    let text = format!(
        "{}time: (sample_rate_hz: 200.0, {}",
        &text[..i],
        &text[i + "time: (".len()..]
    );
    LoadOptions::new().check(false).parse(&text, Path::new(&path)).unwrap()
}

struct Check {
    contacts: usize,
    near_misses: usize,
}

fn check(name: &str) -> Check {
    let w = world_at_physics_rate(name);
    let r = run(&w, &mut |_| {}).unwrap();
    let sf = r.safety.as_ref().unwrap();
    let tr = &r.trajectory;
    let n = tr.robots;
    let tol = sf.touch_resolution_m;
    // exact distances of every pair at every recorded instant
    let mut min_of: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    let mut touching: BTreeMap<(usize, usize), Vec<f64>> = BTreeMap::new();
    for k in 0..tr.len() {
        let t = tr.times[k];
        let s = tr.at(k);
        let v = &tr.vessels[k * n..(k + 1) * n];
        let boxes: Vec<_> = (0..n).map(|i| corners(s[i].x[0], s[i].x[1], v[i].heading)).collect();
        for a in 0..n {
            for b in a + 1..n {
                let d = distance(&boxes[a], &boxes[b]);
                let e = min_of.entry((a + 1, b + 1)).or_insert(f64::INFINITY);
                *e = e.min(d);
                if d <= tol {
                    touching.entry((a + 1, b + 1)).or_default().push(t);
                }
            }
        }
    }
    // 1. pair minima: equal to the exact minimum over the samples when apart, ≤ 0 when
    //    the samples overlap (the monitor then gives the penetration depth)
    for p in &sf.pairs {
        let exact = min_of[&p.pair];
        if exact > tol {
            assert!(
                (p.min_clearance_m - exact).abs() < 1e-9,
                "{name}: pair {:?} reported {} but the exact minimum is {exact}",
                p.pair,
                p.min_clearance_m
            );
        } else {
            assert!(
                p.min_clearance_m <= tol,
                "{name}: pair {:?} touches yet reports {}",
                p.pair,
                p.min_clearance_m
            );
        }
    }
    for (pair, d) in &min_of {
        if *d < sf.pairs.first().map_or(0.5, |_| 0.5) {
            assert!(
                sf.pairs.iter().any(|p| p.pair == *pair),
                "{name}: pair {pair:?} came within {d} unlisted"
            );
        }
    }
    // 2. every hull contact contains a touching sample, and every touching sample lies in
    //    a contact of its pair
    let hull: Vec<_> = sf.contacts.iter().filter(|c| c.kind == "hull").collect();
    for c in &hull {
        let end = c.end.unwrap_or(f64::INFINITY);
        let ts = touching.get(&(c.a, c.b)).map_or(&[][..], |v| &v[..]);
        assert!(
            ts.iter().any(|&t| t >= c.start - 1e-9 && t < end - 1e-9),
            "{name}: contact {c:?} has no touching moment"
        );
        assert!(c.max_penetration_m >= 0.0 && c.impact_speed_m_s.is_finite());
    }
    for (pair, ts) in &touching {
        for &t in ts {
            assert!(
                hull.iter()
                    .any(|c| (c.a, c.b) == *pair && t >= c.start - 1e-9 && t < c.end.unwrap_or(f64::INFINITY) - 1e-9),
                "{name}: robots {pair:?} touch at t = {t} outside any contact"
            );
        }
    }
    // 3. near misses never touch
    for m in &sf.near_miss_list {
        assert!(m.min_clearance_m > tol && m.min_clearance_m <= sf.near_miss_distance_m + 1e-12);
        if m.kind == "hull" {
            let end = m.end.unwrap_or(f64::INFINITY);
            let ts = touching.get(&(m.a, m.b)).map_or(&[][..], |v| &v[..]);
            assert!(
                !ts.iter().any(|&t| t >= m.start && t < end),
                "{name}: near miss {m:?} touches"
            );
        }
    }
    Check {
        contacts: hull.len(),
        near_misses: sf.near_misses,
    }
}

#[test]
fn pool_circle_has_no_contact() {
    let c = check("pool-circle");
    assert_eq!(c.contacts, 0);
}

#[test]
fn contact_worlds_touch_where_their_geometry_forces_it() {
    // the crossing world sends two vessels head-on through one point
    let c = check("contact-crossing");
    assert!(c.contacts >= 1);
    // a wreck drifting onto the track
    let c = check("contact-drifting-wreck");
    assert!(c.contacts >= 1);
    // the lemniscate's three vessels meet at its crossing
    let c = check("pool-lemniscate");
    assert!(c.contacts >= 1 && c.near_misses >= 1);
}

/// How far ω̇ strays from the rate of the recorded ω over the final window.
///
/// Pool worlds: against the forward difference, interval by interval (exact: ω is
/// linear over each guidance tick). Single integrators: ω is smooth but, where the
/// repulsion spikes (d = 3), varies faster than any sampling resolves, so interval
/// quotients carry truncation error; there the check is integral: ∫ω̇ dt (trapezoid at
/// 500 Hz) against ω(T) − ω(T − window), relative to ∫|ω̇| dt. A held or biased rate
/// (the old pool ω̇ ran 10 % fast) fails either check.
fn omega_dot_error(name: &str) -> f64 {
    let path = format!("worlds/{name}.ron");
    let mut w = platoon::load_world(Path::new(&path), None).unwrap();
    // recording faster changes no simulated state: single integrators at 500 Hz; a pool
    // world that records slower than it ticks (basin-100: 2 Hz) at its guidance rate
    match w.plant.rates() {
        None => w.time.sample_rate_hz = 500.0,
        Some(r) => w.time.sample_rate_hz = w.time.sample_rate_hz.max(1.0 / r.tick_period()),
    }
    let r = run(&w, &mut |_| {}).unwrap();
    let tr = &r.trajectory;
    let t_end = tr.times[tr.len() - 1];
    let pool = !tr.vessels.is_empty();
    let first = (0..tr.len())
        .find(|&k| tr.times[k] >= t_end - w.metrics.final_window_s)
        .unwrap();
    let mut worst = 0.0f64;
    for i in 0..tr.robots {
        if !tr.at(tr.len() - 1)[i].alive {
            continue;
        }
        let (mut integral, mut total) = (0.0, 0.0);
        for k in first..tr.len() - 1 {
            let (a, b) = (&tr.at(k)[i], &tr.at(k + 1)[i]);
            let dt = tr.times[k + 1] - tr.times[k];
            if pool {
                worst = worst.max(((b.omega - a.omega) / dt - a.omega_dot).abs());
            }
            integral += 0.5 * dt * (a.omega_dot + b.omega_dot);
            total += 0.5 * dt * (a.omega_dot.abs() + b.omega_dot.abs());
        }
        if !pool {
            let change = tr.at(tr.len() - 1)[i].omega - tr.at(first)[i].omega;
            worst = worst.max((integral - change).abs() / total.max(1e-12));
        }
    }
    worst
}

#[test]
fn omega_dot_is_the_rate_of_omega_in_every_shipped_world() {
    let mut names: Vec<String> = std::fs::read_dir("worlds")
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|f| f.ends_with(".ron") && !f.starts_with("sweep-") && f != "example.ron")
        .map(|f| f.trim_end_matches(".ron").to_string())
        .collect();
    names.sort();
    for name in names {
        let e = omega_dot_error(&name);
        println!("{name}: max |ω̇ − rate of ω| over the final window = {e:.2e}");
        assert!(e < 1e-3, "{name}: {e}");
    }
}
