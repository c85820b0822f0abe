//! The paper's conditions C1–C5 checked on a validated world, and what the world
//! implies (path period and length, platoon span N·R, estimator eigenvalues,
//! self-intersections, what r guarantees for the hull), as `platoon check` reports.
//!
//! C1 |ωᵢ(0) − ωₖ(0)| > r and distinct positions; C2 bounded f', f''; C3 estimator
//! stable (every component of Nᶜ hears ω*, all eigenvalues of L + B > 0); C4 a closed
//! path's period exceeds N·R and its length exceeds the arc length of N·R;
//! C5 bounded disturbances. For pool and tank worlds also whether the path fits the
//! vehicle (`feasibility`): reported, and warned about, but not a condition.
//!
//! Not covered: the field-by-field checks of loading (`validate`), which a world has
//! passed before it is assessed; and the measured outcome of a run (Definition 2,
//! `analysis`).

use crate::error::{num, num4, Error, Result};
use crate::guidance::estimator::{self, EstimatorModes};
use crate::world::{Estimator, World};

/// One condition's verdict.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Verdict {
    /// "C1" … "C5".
    pub name: &'static str,
    /// Whether the condition holds.
    pub ok: bool,
    /// The world field the verdict is about.
    pub field: String,
    /// Why it holds or fails, with the numbers.
    pub detail: String,
}

/// Quantities the world implies.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Facts {
    /// Number of robots N.
    pub robots: usize,
    /// The path's dimension.
    pub dim: usize,
    /// The path's period in ω, for a closed path.
    pub period: Option<f64>,
    /// Arc length of one period (m), for a closed path.
    pub path_length_m: Option<f64>,
    /// N·R
    pub platoon_span: f64,
    /// Largest arc length of an ω-span of N·R.
    pub platoon_arc_m: f64,
    /// max |f'| (m per unit of ω).
    pub max_abs_df: f64,
    /// max |f''| (m per unit of ω²).
    pub max_abs_ddf: f64,
    /// The distributed estimator's modes, when computed.
    pub estimator: Option<EstimatorModes>,
    /// sup |dᵢ| over time (m/s).
    pub disturbance_bound: f64,
    /// Self-intersections of the path.
    pub crossings: Vec<crate::safety::Crossing>,
    /// What r guarantees for the hull (worlds with hulls).
    pub hull_guarantee: Option<HullGuarantee>,
    /// The path against the vessel's or vehicle's steady envelope (pool and tank
    /// worlds; absent from JSON otherwise); a path beyond it is a warning, not a failed
    /// condition.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feasibility: Option<crate::world::feasibility::Feasibility>,
    /// Things a user should know that are not failures.
    pub warnings: Vec<String>,
}

/// The smallest distance between two hulls placed tangent to the path with ω-spacing
/// in [r, span], over the whole path.
#[derive(Clone, Debug, serde::Serialize)]
pub struct HullGuarantee {
    /// The smallest clearance (m); ≤ 0 when the hulls can touch.
    pub clearance_m: f64,
    /// The ω of the first hull where it occurs.
    pub at_omega: f64,
    /// The ω-spacing where it occurs.
    pub spacing: f64,
    /// The largest ω-spacing considered.
    pub span: f64,
    /// False when hulls r apart (or farther, up to the span) can touch.
    pub guarantees_separation: bool,
}

/// The verdicts on C1–C5 and the facts, as `check` reports them.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Assessment {
    /// C1 … C5, in order.
    pub verdicts: Vec<Verdict>,
    /// What the world implies.
    pub facts: Facts,
    #[serde(skip)]
    source: std::path::PathBuf,
}

impl Assessment {
    /// Whether every condition holds.
    pub fn ok(&self) -> bool {
        self.verdicts.iter().all(|v| v.ok)
    }
    /// The first failed condition as an error naming its field.
    pub fn require(&self) -> Result<()> {
        match self.verdicts.iter().find(|v| !v.ok) {
            None => Ok(()),
            Some(v) => Err(Error::invalid(
                &self.source,
                v.field.clone(),
                format!("condition {} fails: {}", v.name, v.detail),
            )),
        }
    }
}

/// Check C1–C5 on `w`.
pub fn assess(w: &World) -> Assessment {
    let n = w.len();
    let span = n as f64 * w.sensing_radius;
    let (c2, m1, m2) = c2(w);
    let (c3, modes) = c3(w);
    let (c4, length, platoon_arc) = c4(w, span);
    let feasibility = crate::world::feasibility::assess_feasibility(w);
    let (c5, bound) = c5(w, feasibility.as_ref());
    let verdicts = vec![c1(w), c2, c3, c4, c5];
    let crossings = crate::safety::crossings(&w.path, 1e-6 * (1.0 + m1));
    let mut warnings = crossing_warnings(&crossings, span);
    warnings.extend(breakdown_warnings(w));
    if let (crate::world::Controller::FixedOrdering { .. }, Estimator::Distributed { .. }) =
        (&w.controller, &w.estimator)
    {
        warnings.push(
            "the fixed-ordering baseline does not use the estimator of ω*; estimator settings are ignored".into(),
        );
    }
    let hull_guarantee = hull_guarantee(w);
    if let Some(f) = &feasibility {
        warnings.extend(f.warnings());
    }
    if let Some(g) = &hull_guarantee {
        if !g.guarantees_separation {
            warnings.push(format!(
                "r = {} guarantees no hull separation on this path: hulls tangent to the path at ω = {:.4} and ω + {:.4} touch",
                w.safety_radius, g.at_omega, g.spacing
            ));
        }
    }

    Assessment {
        verdicts,
        facts: Facts {
            robots: n,
            dim: w.dim,
            period: w.path.period(),
            path_length_m: length,
            platoon_span: span,
            platoon_arc_m: platoon_arc,
            max_abs_df: m1,
            max_abs_ddf: m2,
            estimator: modes,
            disturbance_bound: bound,
            crossings,
            hull_guarantee,
            feasibility,
            warnings,
        },
        source: w.source.clone(),
    }
}

/// C1: every pair of robots starts more than r apart in ω (adjacent gaps of the
/// sorted ω), and no two at the same position.
fn c1(w: &World) -> Verdict {
    let n = w.len();
    let r = w.safety_radius;
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| w.omegas[a].total_cmp(&w.omegas[b]).then(a.cmp(&b)));
    let mut c1 = Verdict {
        name: "C1",
        ok: true,
        field: "robots.omega".into(),
        detail: String::new(),
    };
    let mut min_gap = f64::INFINITY;
    for p in 1..n {
        let (a, b) = (idx[p - 1], idx[p]);
        let g = w.omegas[b] - w.omegas[a];
        if g < min_gap {
            min_gap = g;
        }
        if g <= r && c1.ok {
            c1.ok = false;
            c1.detail = format!(
                "robots {} and {} start with |ω₁ − ω₂| = {g:.6} ≤ r = {r}; every pair must start more than r apart",
                a + 1,
                b + 1
            );
        }
    }
    if c1.ok {
        if let Some((a, b)) = same_position(w) {
            c1.ok = false;
            c1.field = "robots.position".into();
            c1.detail = format!("robots {} and {} start at the same position", a + 1, b + 1);
        }
    }
    if c1.ok {
        c1.detail = if n > 1 {
            format!("smallest initial |ωᵢ − ωₖ| = {min_gap:.6} > r = {r}; positions distinct")
        } else {
            "one robot".into()
        };
    }
    c1
}

/// The first pair of robots (lower index first) that start at the same position, in
/// the order of the sorted positions.
fn same_position(w: &World) -> Option<(usize, usize)> {
    let n = w.len();
    let mut pos_idx: Vec<usize> = (0..n).collect();
    pos_idx.sort_by(|&a, &b| {
        let (p, q) = (w.positions[a], w.positions[b]);
        p[0].total_cmp(&q[0])
            .then(p[1].total_cmp(&q[1]))
            .then(p[2].total_cmp(&q[2]))
    });
    for k in 1..n {
        let (a, b) = (pos_idx[k - 1], pos_idx[k]);
        if w.positions[a] == w.positions[b] {
            return Some((a.min(b), a.max(b)));
        }
    }
    None
}

/// C2: f' and f'' bounded; with max |f'| and max |f''|.
fn c2(w: &World) -> (Verdict, f64, f64) {
    let (m1, m2) = w.path.derivative_bounds();
    let closed = w.path.period().is_some();
    let v = Verdict {
        name: "C2",
        ok: m1.is_finite() && m2.is_finite(),
        field: "path".into(),
        detail: format!(
            "max |f'| = {}, max |f''| = {} {}",
            num4(m1),
            num4(m2),
            if closed {
                "over one period"
            } else {
                "sampled on ω ∈ [−50, 50] (open path: bounded there, not proven beyond)"
            }
        ),
    };
    (v, m1, m2)
}

/// C3: the estimator is stable (every component of the graph hears ω*); with its
/// modes when computed.
fn c3(w: &World) -> (Verdict, Option<EstimatorModes>) {
    let Estimator::Distributed {
        gamma1,
        gamma2,
        graph,
        leaders,
        ..
    } = &w.estimator
    else {
        let v = Verdict {
            name: "C3",
            ok: true,
            field: "estimator".into(),
            detail: "exact: ω̂ᵢ = ω* for every robot".into(),
        };
        return (v, None);
    };
    let bad = estimator::leaderless_components(graph, leaders);
    if let Some(c) = bad.first() {
        let ids: Vec<String> = c.iter().map(|i| (i + 1).to_string()).collect();
        let v = Verdict {
            name: "C3",
            ok: false,
            field: "estimator.Distributed.leaders".into(),
            detail: format!(
                "robots {{{}}} form a component of the communication graph in which no robot hears ω*; add one of them to leaders or connect the graph",
                ids.join(", ")
            ),
        };
        return (v, None);
    }
    let modes = estimator::modes(graph, leaders, *gamma1, *gamma2);
    let v = match &modes {
        Some(m) => Verdict {
            name: "C3",
            ok: m.eigenvalues[0] > 0.0,
            field: "estimator.Distributed".into(),
            detail: format!(
                "eigenvalues of L+B in [{}, {}], all > 0: stable for γ₁ = {}, γ₂ = {}; slowest error decay rate {} 1/s",
                num4(m.eigenvalues[0]),
                num4(m.eigenvalues[m.eigenvalues.len() - 1]),
                num(*gamma1),
                num(*gamma2),
                num4(m.slowest_rate)
            ),
        },
        None => Verdict {
            name: "C3",
            ok: true,
            field: "estimator.Distributed".into(),
            detail: format!(
                "every component hears ω*, so λ_min(L+B) > 0 and the estimator is stable; eigenvalues not computed above {} robots",
                estimator::MAX_EIGEN_N
            ),
        },
    };
    (v, modes)
}

/// C4: a closed path holds the platoon span N·R = `span`; with the path's length and
/// the largest arc of the span.
fn c4(w: &World, span: f64) -> (Verdict, Option<f64>, f64) {
    let (n, big_r) = (w.len(), w.sensing_radius);
    let platoon_arc = w.path.max_arc_length_of_span(span);
    let length = w.path.period().map(|t| w.path.arc_length(0.0, t));
    let v = match (w.path.period(), length) {
        (Some(t), Some(len)) => {
            let ok = t > span && len > platoon_arc;
            Verdict {
                name: "C4",
                ok,
                field: "path".into(),
                detail: if ok {
                    format!("period {t:.4} > N·R = {span:.4}; length {len:.4} m > arc of N·R ≤ {platoon_arc:.4} m")
                } else {
                    format!(
                        "the closed path's period {t:.4} cannot hold the platoon: N·R = {n}·{big_r} = {span:.4} (length {len:.4} m vs arc of N·R {platoon_arc:.4} m); use fewer robots, a smaller sensing_radius or a longer period"
                    )
                },
            }
        }
        _ => Verdict {
            name: "C4",
            ok: true,
            field: "path".into(),
            detail: "open path: unbounded room along ω".into(),
        },
    };
    (v, length, platoon_arc)
}

/// C5: bounded disturbances; with the bound sup |dᵢ| (m/s). In a pool or tank the
/// disturbance is the water: bounded by validation, and C5 asks in addition that the
/// vehicle can hold station against it at every sample of the path (otherwise the
/// water carries it off the path whatever the guidance asks).
fn c5(w: &World, f: Option<&crate::world::feasibility::Feasibility>) -> (Verdict, f64) {
    if let Some((h, f)) = f.and_then(|f| f.hold.as_ref().map(|h| (h, f))) {
        let ok = h.capacity >= 1.0;
        let detail = if ok {
            format!(
                "currents: sup |V| ≤ {} m/s in the water, {} m/s at the path; {} can hold station against {}× the water there at worst",
                num4(h.max_current_m_s),
                num4(h.max_current_at_path_m_s),
                f.vehicle,
                crate::error::fixed(h.capacity, 2)
            )
        } else {
            format!(
                "the water moves {} m/s at ω = {:.4} ({:.3}, {:.3}, {:.3}) on the path; {} holds station only against {} m/s there (its thrust limits), so it is carried off the path: slow the currents or take a stronger vehicle",
                num4(h.current_m_s),
                h.omega,
                h.position[0],
                h.position[1],
                h.position[2],
                f.vehicle,
                num4(h.current_m_s * h.capacity.max(0.0))
            )
        };
        let v = Verdict {
            name: "C5",
            ok,
            // a station-keeping check, so a pool or tank
            field: w.plant.fields().map_or_else(String::new, |s| s.currents()),
            detail,
        };
        return (v, h.max_current_m_s);
    }
    let bound: f64 = w.disturbances.iter().map(|d| d.bound()).sum();
    let v = Verdict {
        name: "C5",
        ok: bound.is_finite(),
        field: "disturbances".into(),
        detail: if w.disturbances.is_empty() {
            "no disturbances".into()
        } else {
            format!("constant and sinusoidal terms: sup |dᵢ| ≤ {} m/s", num4(bound))
        },
    };
    (v, bound)
}

/// A warning for each self-intersection two robots of the platoon can meet at.
fn crossing_warnings(crossings: &[crate::safety::Crossing], span: f64) -> Vec<String> {
    let mut warnings = Vec::new();
    for c in crossings {
        if span >= c.span {
            warnings.push(format!(
                "the path crosses itself at ({:.3}, {:.3}, {:.3}) (ω = {:.4} and {:.4}); the platoon span N·R = {span:.3} ≥ {:.4}, the ω between the two passes, so two robots can be at the crossing at once",
                c.position[0], c.position[1], c.position[2], c.omega.0, c.omega.1, c.span
            ));
        }
    }
    warnings
}

/// C3 again after each breakdown: the survivors' graph must still reach ω*.
fn breakdown_warnings(w: &World) -> Vec<String> {
    let mut warnings = Vec::new();
    if let Estimator::Distributed { graph, leaders, .. } = &w.estimator {
        let mut alive = vec![true; w.len()];
        for (t, ids) in &w.breakdowns {
            ids.iter().for_each(|&i| alive[i] = false);
            for comp in graph.components(&alive) {
                if !comp.iter().any(|&i| leaders[i]) {
                    let ids: Vec<String> = comp.iter().map(|i| (i + 1).to_string()).collect();
                    warnings.push(format!(
                        "after the breakdown at t = {t} s robots {{{}}} no longer hear ω* through the estimator graph: their ω̂ drifts (C3 fails from then on)",
                        ids.join(", ")
                    ));
                }
            }
        }
    }
    warnings
}

/// What r guarantees for the hull, for worlds with hulls.
fn hull_guarantee(w: &World) -> Option<HullGuarantee> {
    let (n, r, big_r) = (w.len(), w.safety_radius, w.sensing_radius);
    w.safety.as_ref().map(|sf| {
        let max_span = match w.path.period() {
            Some(t) => (t - r).min((n as f64 - 1.0) * big_r).max(r),
            None => ((n as f64 - 1.0) * big_r).max(r),
        };
        let (c, at, d) = crate::safety::guaranteed_clearance(&w.path, w.dim, &sf.hull, r, max_span);
        HullGuarantee {
            clearance_m: c,
            at_omega: at,
            spacing: d,
            span: max_span,
            guarantees_separation: c > 0.0,
        }
    })
}
