//! The paper's conditions C1–C5 checked on a world, and what the world implies
//! (path period and length, platoon span N·R, estimator eigenvalues).
//!
//! C1 |ωᵢ(0) − ωₖ(0)| > r and distinct positions; C2 bounded f', f''; C3 estimator
//! stable (every component of Nᶜ hears ω*, all eigenvalues of L + B > 0); C4 a closed
//! path's period exceeds N·R and its length exceeds the arc length of N·R;
//! C5 bounded disturbances.

use crate::error::{num, num4, Error, Result};
use crate::guidance::estimator::{self, EstimatorModes};
use crate::world::{Estimator, World};

/// One condition's verdict.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Verdict {
    pub name: &'static str,
    pub ok: bool,
    /// The world field the verdict is about.
    pub field: String,
    pub detail: String,
}

/// Quantities the world implies.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Facts {
    pub robots: usize,
    pub dim: usize,
    pub period: Option<f64>,
    pub path_length_m: Option<f64>,
    /// N·R
    pub platoon_span: f64,
    /// Largest arc length of an ω-span of N·R.
    pub platoon_arc_m: f64,
    pub max_abs_df: f64,
    pub max_abs_ddf: f64,
    pub estimator: Option<EstimatorModes>,
    pub disturbance_bound: f64,
    /// Self-intersections of the path.
    pub crossings: Vec<crate::safety::Crossing>,
    /// What r guarantees for the hull (worlds with hulls).
    pub hull_guarantee: Option<HullGuarantee>,
    /// Things a user should know that are not failures.
    pub warnings: Vec<String>,
}

/// The smallest distance between two hulls placed tangent to the path with ω-spacing
/// in [r, span], over the whole path.
#[derive(Clone, Debug, serde::Serialize)]
pub struct HullGuarantee {
    pub clearance_m: f64,
    pub at_omega: f64,
    pub spacing: f64,
    pub span: f64,
    /// False when hulls r apart (or farther, up to the span) can touch.
    pub guarantees_separation: bool,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct Assessment {
    pub verdicts: Vec<Verdict>,
    pub facts: Facts,
    #[serde(skip)]
    source: std::path::PathBuf,
}

impl Assessment {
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
    let r = w.safety_radius;
    let big_r = w.sensing_radius;
    let mut verdicts = Vec::new();

    // C1: sort ω, adjacent gaps; positions distinct.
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
                c1.ok = false;
                c1.field = "robots.position".into();
                c1.detail = format!(
                    "robots {} and {} start at the same position",
                    a.min(b) + 1,
                    a.max(b) + 1
                );
                break;
            }
        }
    }
    if c1.ok {
        c1.detail = if n > 1 {
            format!("smallest initial |ωᵢ − ωₖ| = {min_gap:.6} > r = {r}; positions distinct")
        } else {
            "one robot".into()
        };
    }
    verdicts.push(c1);

    // C2
    let (m1, m2) = w.path.derivative_bounds();
    let closed = w.path.period().is_some();
    verdicts.push(Verdict {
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
    });

    // C3
    let mut modes = None;
    let c3 = match &w.estimator {
        Estimator::Exact => Verdict {
            name: "C3",
            ok: true,
            field: "estimator".into(),
            detail: "exact: ω̂ᵢ = ω* for every robot".into(),
        },
        Estimator::Distributed {
            gamma1,
            gamma2,
            graph,
            leaders,
            ..
        } => {
            let bad = estimator::leaderless_components(graph, leaders);
            if let Some(c) = bad.first() {
                let ids: Vec<String> = c.iter().map(|i| (i + 1).to_string()).collect();
                Verdict {
                    name: "C3",
                    ok: false,
                    field: "estimator.Distributed.leaders".into(),
                    detail: format!(
                        "robots {{{}}} form a component of the communication graph in which no robot hears ω*; add one of them to leaders or connect the graph",
                        ids.join(", ")
                    ),
                }
            } else {
                modes = estimator::modes(graph, leaders, *gamma1, *gamma2);
                match &modes {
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
                }
            }
        }
    };
    verdicts.push(c3);

    // C4
    let span = n as f64 * big_r;
    let platoon_arc = w.path.max_arc_length_of_span(span);
    let length = w.path.period().map(|t| w.path.arc_length(0.0, t));
    let c4 = match (w.path.period(), length) {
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
    verdicts.push(c4);

    // C5
    let bound: f64 = w.disturbances.iter().map(|d| d.bound()).sum();
    verdicts.push(Verdict {
        name: "C5",
        ok: bound.is_finite(),
        field: "disturbances".into(),
        detail: if w.disturbances.is_empty() {
            "no disturbances".into()
        } else {
            format!("constant and sinusoidal terms: sup |dᵢ| ≤ {} m/s", num4(bound))
        },
    });

    let crossings = crate::safety::crossings(&w.path, 1e-6 * (1.0 + m1));
    let mut warnings = Vec::new();
    for c in &crossings {
        if span >= c.span {
            warnings.push(format!(
                "the path crosses itself at ({:.3}, {:.3}, {:.3}) (ω = {:.4} and {:.4}); the platoon span N·R = {span:.3} ≥ {:.4}, the ω between the two passes, so two robots can be at the crossing at once",
                c.position[0], c.position[1], c.position[2], c.omega.0, c.omega.1, c.span
            ));
        }
    }
    // C3 again after each breakdown: the survivors' graph must still reach ω*.
    if let Estimator::Distributed { graph, leaders, .. } = &w.estimator {
        let mut alive = vec![true; n];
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
    if let (crate::world::Controller::FixedOrdering { .. }, Estimator::Distributed { .. }) =
        (&w.controller, &w.estimator)
    {
        warnings.push(
            "the fixed-ordering baseline does not use the estimator of ω*; estimator settings are ignored".into(),
        );
    }
    let hull_guarantee = w.safety.as_ref().map(|sf| {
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
    });
    if let Some(g) = &hull_guarantee {
        if !g.guarantees_separation {
            warnings.push(format!(
                "r = {r} guarantees no hull separation on this path: hulls tangent to the path at ω = {:.4} and ω + {:.4} touch",
                g.at_omega, g.spacing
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
            warnings,
        },
        source: w.source.clone(),
    }
}
