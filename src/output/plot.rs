//! Figures like the paper's, as SVG and PNG (plotters): the top view (pool walls, path,
//! hulls at start in blue and at the end in red, trajectories, crossing points); for 3D
//! worlds an isometric projection and the three planar views (tanks: the basin's edges
//! and each vehicle's hull box at its recorded attitude) and the depth z(t); for tank
//! runs roll, pitch, yaw and the tilt of the working vehicles (t) with the 10° line; maxⱼ|φᵢⱼ|(t) with the tolerance; ω̇(t); adjacent
//! gaps(t) with r and R; the closest pair's hull clearance(t) with contacts marked. Sweeps: success rate against current speed per controller and
//! the thresholds with their spread. Text is drawn with the bundled DejaVu Sans.
//!
//! Figures read recorded files only ([`RunData`], results.csv, thresholds.csv); this
//! module does not simulate, and is built only with the `plot` feature.

use crate::error::{Error, Result};
use crate::output::rundir::RunData;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Points of a line in a view.
type Polyline = Vec<(f64, f64)>;
/// A named series: label, points, colour.
type Series = (String, Vec<(f64, f64)>, RGBColor);
/// A planar view: file name, projection, axis labels.
type View<'a> = (&'a str, Box<dyn Fn([f64; 3]) -> (f64, f64)>, (&'a str, &'a str));

/// A drawing's result on backend DB.
pub(crate) type DResult<DB> = std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

const W: u32 = 960;
const H: u32 = 640;

/// Register the bundled font once per process (run figures and trial figures).
pub(crate) fn fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // ignored on purpose: without the font, drawing text fails, and that error is
        // reported with the figure's path
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../assets/DejaVuSans.ttf"),
        );
    });
}

const LEGEND: (&str, u32) = ("sans-serif", 13);

type Chart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// The legend, drawn the same way on every chart.
fn legend_box<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>) -> DResult<DB> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(LEGEND)
        .draw()
}

/// A legend key: a short line in colour `c`.
fn key(c: RGBColor, w: u32) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(w))
}

fn color(i: usize) -> RGBColor {
    let c = Palette99::pick(i).to_rgba();
    RGBColor(c.0, c.1, c.2)
}

fn err<E: std::fmt::Debug>(p: &Path) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Write {
        path: p.to_path_buf(),
        source: std::io::Error::other(format!("{e:?}")),
    }
}

/// Render `draw` to `<name>.svg` and `<name>.png` in the staging directory `$st`.
macro_rules! render {
    ($st:expr, $name:expr, $out:expr, |$root:ident| $body:expr) => {{
        let svg = format!("{}.svg", $name);
        let spath = $st.target().join(&svg);
        let mut s = String::new();
        {
            let $root = SVGBackend::with_string(&mut s, (W, H)).into_drawing_area();
            $root.fill(&WHITE).map_err(err(&spath))?;
            $body.map_err(err(&spath))?;
            $root.present().map_err(err(&spath))?;
        }
        $st.write(&svg, "plot", s.as_bytes())?;
        let png = format!("{}.png", $name);
        let ppath = $st.target().join(&png);
        {
            let file = $st.dir().join(&png);
            let $root = BitMapBackend::new(&file, (W, H)).into_drawing_area();
            $root.fill(&WHITE).map_err(err(&ppath))?;
            $body.map_err(err(&ppath))?;
            let _g = crate::output::outdir::io_lock();
            $root.present().map_err(err(&ppath))?;
        }
        $st.adopt(&png, "plot")?;
        $out.push(svg);
        $out.push(png);
    }};
}

/// A time-series chart: named series, and labelled horizontal lines.
#[allow(clippy::type_complexity)]
fn series<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    ylabel: &str,
    lines: &[Series],
    hlines: &[(String, f64, RGBColor)],
    bands: &[(f64, f64)],
) -> DResult<DB> {
    series_panel(root, title, ylabel, lines, hlines, bands, true)
}

/// [`series`], with or without the legend (panels of one figure share one).
#[allow(clippy::type_complexity)]
fn series_panel<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    ylabel: &str,
    lines: &[Series],
    hlines: &[(String, f64, RGBColor)],
    bands: &[(f64, f64)],
    legend: bool,
) -> DResult<DB> {
    let xs = lines.iter().flat_map(|l| l.1.iter().map(|p| p.0));
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    let ys = lines
        .iter()
        .flat_map(|l| l.1.iter().map(|p| p.1))
        .chain(hlines.iter().map(|h| h.1))
        .filter(|v| v.is_finite());
    let (mut y0, mut y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
    if !(y0.is_finite() && y1.is_finite()) {
        (y0, y1) = (0.0, 1.0);
    }
    let pad = 0.05 * (y1 - y0).max(1e-6);
    let (x0, x1) = if x0.is_finite() && x1 > x0 {
        (x0, x1)
    } else {
        (0.0, 1.0)
    };
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(ylabel)
        .label_style(("sans-serif", 14))
        .draw()?;
    for &(a, b) in bands {
        chart.draw_series(std::iter::once(Rectangle::new(
            [(a, y0 - pad), (b.max(a + 1e-3), y1 + pad)],
            RED.mix(0.2).filled(),
        )))?;
    }
    for (name, pts, c) in lines {
        let c = *c;
        // a NaN y breaks the line (an angle wrapping round)
        let mut parts = pts.split(|p| p.1.is_nan()).filter(|p| !p.is_empty());
        if let Some(first) = parts.next() {
            chart
                .draw_series(LineSeries::new(first.iter().copied(), c.stroke_width(2)))?
                .label(name.as_str())
                .legend(key(c, 2));
        }
        for part in parts {
            chart.draw_series(LineSeries::new(part.iter().copied(), c.stroke_width(2)))?;
        }
    }
    for (name, v, c) in hlines {
        let c = *c;
        chart
            .draw_series(LineSeries::new(vec![(x0, *v), (x1, *v)], c.stroke_width(2)))?
            .label(name.as_str())
            .legend(key(c, 2));
    }
    if legend {
        legend_box(&mut chart)?;
    }
    Ok(())
}

/// The 12 edges of a box by its corners' indices (bit 0: +x, bit 1: +y, bit 2: +z).
const BOX_EDGES: [(usize, usize); 12] = [
    (0, 1),
    (2, 3),
    (4, 5),
    (6, 7),
    (0, 2),
    (1, 3),
    (4, 6),
    (5, 7),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
];

/// Body to world of roll, pitch, yaw (ZYX Euler): R = R_z(yaw) R_y(pitch) R_x(roll).
fn rotation_zyx(a: [f64; 3]) -> [[f64; 3]; 3] {
    let ((sr, cr), (sp, cp), (sy, cy)) = (a[0].sin_cos(), a[1].sin_cos(), a[2].sin_cos());
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// The corners of a box of half-sizes `h` at `p`, turned by `r` (index bits as
/// [`BOX_EDGES`]).
fn box_corners(p: [f64; 3], r: &[[f64; 3]; 3], h: [f64; 3]) -> [[f64; 3]; 8] {
    std::array::from_fn(|m| {
        let b = [0, 1, 2].map(|a| if m >> a & 1 == 1 { h[a] } else { -h[a] });
        [0, 1, 2].map(|a| p[a] + r[a][0] * b[0] + r[a][1] * b[1] + r[a][2] * b[2])
    })
}

/// The plant's walls in the view: the pool's rectangle, or the tank basin's 12 edges;
/// with the legend's name.
fn plant_walls(w: &crate::World, proj: &dyn Fn([f64; 3]) -> (f64, f64)) -> Option<(Vec<Polyline>, &'static str)> {
    match &w.plant {
        crate::world::Plant::Pool(p) => {
            let (x0, y0) = (p.center[0] - 0.5 * p.size[0], p.center[1] - 0.5 * p.size[1]);
            let (x1, y1) = (x0 + p.size[0], y0 + p.size[1]);
            Some((
                vec![vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]],
                "pool walls",
            ))
        }
        crate::world::Plant::Tank(t) => {
            let c = box_corners(t.center, &rotation_zyx([0.0; 3]), t.size.map(|s| 0.5 * s));
            let edges = BOX_EDGES.iter().map(|&(a, b)| vec![proj(c[a]), proj(c[b])]).collect();
            Some((edges, "basin (sides, floor, surface)"))
        }
        crate::world::Plant::SingleIntegrator => None,
    }
}

/// Planar view on axes (a, b): path, walls, trajectories, hulls at start and end, crossings.
fn plane<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &RunData,
    title: &str,
    proj: &dyn Fn([f64; 3]) -> (f64, f64),
    labels: (&str, &str),
) -> DResult<DB> {
    let w = &d.world;
    let period = w.path.period().unwrap_or(crate::path::OPEN_SPAN);
    let path: Vec<(f64, f64)> = (0..=800)
        .map(|k| proj(w.path.eval(period * k as f64 / 800.0).f))
        .collect();
    let mut pts: Vec<(f64, f64)> = path.clone();
    for s in &d.pos {
        pts.extend(s.iter().map(|p| proj(*p)));
    }
    let walls = plant_walls(w, proj);
    if let Some((lines, _)) = &walls {
        pts.extend(lines.iter().flatten());
    }
    let (mut x0, mut x1, mut y0, mut y1) = pts.iter().fold(
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY),
        |a, p| (a.0.min(p.0), a.1.max(p.0), a.2.min(p.1), a.3.max(p.1)),
    );
    // equal scale on both axes
    let (cw, ch) = (W as f64 - 110.0, H as f64 - 90.0);
    let (sx, sy) = ((x1 - x0).max(1e-6) / cw, (y1 - y0).max(1e-6) / ch);
    let s = 1.05 * sx.max(sy);
    let (mx, my) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    (x0, x1, y0, y1) = (
        mx - 0.5 * s * cw,
        mx + 0.5 * s * cw,
        my - 0.5 * s * ch,
        my + 0.5 * s * ch,
    );
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(labels.0)
        .y_desc(labels.1)
        .label_style(("sans-serif", 14))
        .draw()?;
    if let Some((lines, name)) = walls {
        chart
            .draw_series(lines.into_iter().map(|l| PathElement::new(l, BLACK.stroke_width(3))))?
            .label(name)
            .legend(key(BLACK, 3));
    }
    let grey = RGBColor(150, 150, 150);
    chart
        .draw_series(LineSeries::new(path, grey.stroke_width(2)))?
        .label("desired path")
        .legend(key(grey, 2));
    for i in 0..d.robots {
        let c = color(i);
        let tr: Vec<(f64, f64)> = d.pos.iter().map(|s| proj(s[i])).collect();
        chart
            .draw_series(LineSeries::new(tr, c.stroke_width(1)))?
            .label(format!("robot {}", i + 1))
            .legend(key(c, 2));
    }
    hulls(&mut chart, d, proj)?;
    for c in crate::safety::crossings(&w.path, 1e-6) {
        chart.draw_series(std::iter::once(Cross::new(proj(c.position), 8, BLACK.stroke_width(2))))?;
    }
    legend_box(&mut chart)?;
    Ok(())
}

/// Hulls at the start (blue) and the end (red): the plan outline at the heading, a tank
/// vehicle's box at its recorded attitude, else a marker.
fn hulls<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    d: &RunData,
    proj: &dyn Fn([f64; 3]) -> (f64, f64),
) -> DResult<DB> {
    let w = &d.world;
    let outline: Vec<[f64; 2]> = match (&w.plant, &w.safety) {
        (crate::world::Plant::Pool(p), _) => p.vessel.outline.clone(),
        (_, Some(sf)) if d.dim == 2 => sf.outline.clone(),
        _ => vec![],
    };
    let hull_box = match &w.plant {
        crate::world::Plant::Tank(t) if !d.vehicles.is_empty() => Some(t.vehicle.file.hull.map(|x| 0.5 * x)),
        _ => None,
    };
    let last = d.times.len() - 1;
    for (k, col) in [(0usize, BLUE), (last, RED)] {
        for i in 0..d.robots {
            let p = d.pos[k][i];
            if let Some(h) = hull_box {
                let c = box_corners(p, &rotation_zyx(d.vehicles[k][i].attitude), h);
                let edges = BOX_EDGES.iter().map(|&(a, b)| vec![proj(c[a]), proj(c[b])]);
                chart.draw_series(edges.map(|e| PathElement::new(e, col.stroke_width(1))))?;
            } else if outline.is_empty() {
                chart.draw_series(std::iter::once(TriangleMarker::new(proj(p), 6, col.filled())))?;
            } else {
                let (sn, cs) = d.heading[k][i].sin_cos();
                let mut poly: Vec<(f64, f64)> = outline
                    .iter()
                    .map(|q| proj([p[0] + cs * q[0] - sn * q[1], p[1] + sn * q[0] + cs * q[1], p[2]]))
                    .collect();
                poly.push(poly[0]);
                chart.draw_series(std::iter::once(PathElement::new(poly, col.stroke_width(2))))?;
            }
        }
    }
    Ok(())
}

/// All figures of a complete run directory (replacing earlier figures); returns the
/// files written.
pub fn plot_run(dir: &Path) -> Result<Vec<PathBuf>> {
    let d = RunData::load(dir)?;
    let mut st = crate::output::outdir::Staging::update(dir, "plot")?;
    let names = render_run(&d, &mut st)?;
    st.commit()?;
    Ok(names.iter().map(|n| dir.join(n)).collect())
}

/// Draw the figures of `d` into the staging directory `st`; returns their names.
pub fn render_run(d: &RunData, st: &mut crate::output::outdir::Staging) -> Result<Vec<String>> {
    fonts();
    let mut out = Vec::new();
    let title = d.title();
    render_views(d, st, &mut out, &title)?;
    render_time_series(d, st, &mut out, &title)?;
    render_clearance(d, st, &mut out, &title)?;
    render_barrier(d, st, &mut out, &title)?;
    if d.dim == 3 {
        render_depth_attitude(d, st, &mut out, &title)?;
    }
    Ok(out)
}

/// The planar views: the top view, and for 3D worlds the side views and the isometric
/// projection.
fn render_views(
    d: &RunData,
    st: &mut crate::output::outdir::Staging,
    out: &mut Vec<String>,
    title: &str,
) -> Result<()> {
    let views: Vec<View> = if d.dim == 3 {
        let c30 = 30f64.to_radians().cos();
        vec![
            ("top", Box::new(|p: [f64; 3]| (p[0], p[1])), ("x (m)", "y (m)")),
            ("side_xz", Box::new(|p: [f64; 3]| (p[0], p[2])), ("x (m)", "z (m)")),
            ("side_yz", Box::new(|p: [f64; 3]| (p[1], p[2])), ("y (m)", "z (m)")),
            (
                "projection",
                Box::new(move |p: [f64; 3]| ((p[0] - p[1]) * c30, p[2] + 0.5 * (p[0] + p[1]))),
                ("(x − y) cos 30° (m)", "z + (x + y)/2 (m)"),
            ),
        ]
    } else {
        vec![("top", Box::new(|p: [f64; 3]| (p[0], p[1])), ("x (m)", "y (m)"))]
    };
    for (name, proj, labels) in &views {
        let t = format!("{title}: {}", name.replace('_', " "));
        render!(st, name, out, |root| plane(&root, d, &t, proj.as_ref(), *labels));
    }
    Ok(())
}

/// maxⱼ|φᵢⱼ|(t) with the tolerance, ω̇(t), and the adjacent ω gaps(t) with r and R.
fn render_time_series(
    d: &RunData,
    st: &mut crate::output::outdir::Staging,
    out: &mut Vec<String>,
    title: &str,
) -> Result<()> {
    let ts = |v: &Vec<Vec<f64>>, i: usize| -> Vec<(f64, f64)> {
        d.times
            .iter()
            .enumerate()
            .filter(|(k, _)| d.alive[*k][i])
            .map(|(k, &t)| (t, v[k][i]))
            .collect()
    };
    let robots: Vec<Series> = (0..d.robots)
        .map(|i| (format!("robot {}", i + 1), ts(&d.phi, i), color(i)))
        .collect();
    let tol = d.world.metrics.tol_phi;
    let hl = vec![(format!("tol_φ = {tol} m"), tol, BLACK)];
    render!(st, "phi", out, |root| series(
        &root,
        &format!("{title}: path-following error"),
        "max_j |φ_ij| (m)",
        &robots,
        &hl,
        &[]
    ));
    let wd: Vec<_> = (0..d.robots)
        .map(|i| (format!("robot {}", i + 1), ts(&d.omega_dot, i), color(i)))
        .collect();
    render!(st, "omega_dot", out, |root| series(
        &root,
        &format!("{title}: ω̇"),
        "dω/dt (1/s)",
        &wd,
        &[],
        &[]
    ));
    // adjacent gaps, by rank in the ω order
    let mut gaps: Vec<Vec<(f64, f64)>> = vec![Vec::new(); d.robots.saturating_sub(1)];
    for (k, &t) in d.times.iter().enumerate() {
        let mut w: Vec<f64> = (0..d.robots)
            .filter(|&i| d.alive[k][i])
            .map(|i| d.omega[k][i])
            .collect();
        w.sort_by(f64::total_cmp);
        for (g, p) in w.windows(2).enumerate() {
            gaps[g].push((t, p[1] - p[0]));
        }
    }
    let gl: Vec<_> = gaps
        .into_iter()
        .enumerate()
        .map(|(g, v)| (format!("gap {}", g + 1), v, color(g)))
        .collect();
    let (r, big_r) = (d.world.safety_radius, d.world.sensing_radius);
    let rl = vec![(format!("r = {r}"), r, RED), (format!("R = {big_r}"), big_r, BLUE)];
    render!(st, "gaps", out, |root| series(
        &root,
        &format!("{title}: adjacent ω gaps"),
        "ω_s[k+1] − ω_s[k]",
        &gl,
        &rl,
        &[]
    ));
    Ok(())
}

/// An angle's samples (rad) as a line in degrees, broken (a NaN point) where it wraps
/// round between ±180°.
fn angle_line(t: &[f64], v: impl Iterator<Item = f64>) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(t.len());
    let mut prev: Option<f64> = None;
    for (&t, x) in t.iter().zip(v) {
        if prev.is_some_and(|p| (x - p).abs() > std::f64::consts::PI) {
            out.push((t, f64::NAN));
        }
        out.push((t, x.to_degrees()));
        prev = Some(x);
    }
    out
}

/// 3D runs: depth z(t) of every robot (tanks: with the floor and the surface); tank
/// runs also roll, pitch and yaw (t) in degrees as recorded (ZYX Euler angles, lines
/// broken where an angle wraps round). Broken robots are drawn too: they drift, rise
/// or sink.
fn render_depth_attitude(
    d: &RunData,
    st: &mut crate::output::outdir::Staging,
    out: &mut Vec<String>,
    title: &str,
) -> Result<()> {
    let robot = |i: usize, v: Vec<f64>| {
        (
            format!("robot {}", i + 1),
            d.times.iter().copied().zip(v).collect(),
            color(i),
        )
    };
    let z: Vec<Series> = (0..d.robots)
        .map(|i| robot(i, d.pos.iter().map(|s| s[i][2]).collect()))
        .collect();
    let hl = match &d.world.plant {
        crate::world::Plant::Tank(t) => {
            let (lo, hi) = (t.center[2] - 0.5 * t.size[2], t.center[2] + 0.5 * t.size[2]);
            vec![
                (format!("surface z = {hi} m"), hi, BLUE),
                (format!("floor z = {lo} m"), lo, BLACK),
            ]
        }
        _ => vec![],
    };
    render!(st, "depth", out, |root| series(
        &root,
        &format!("{title}: depth"),
        "z (m)",
        &z,
        &hl,
        &[]
    ));
    if d.vehicles.is_empty() {
        return Ok(());
    }
    let angle = |a: usize, i: usize| {
        let v = d.vehicles.iter().map(|s| s[i].attitude[a]);
        (format!("robot {}", i + 1), angle_line(&d.times, v), color(i))
    };
    let mut panels: Vec<Panel> = [
        ("roll", "roll (°)"),
        ("pitch (positive: nose down)", "pitch (°)"),
        ("yaw", "yaw (°)"),
    ]
    .iter()
    .enumerate()
    .map(|(a, (name, unit))| {
        let t = if a == 0 {
            format!("{title}: attitude, {name}")
        } else {
            name.to_string()
        };
        (t, *unit, (0..d.robots).map(|i| angle(a, i)).collect(), vec![])
    })
    .collect();
    // tilt acos(cos roll cos pitch) of the working vehicles (broken: no line), and the
    // report's 10° limit
    let tilt = |i: usize| -> Series {
        let pts = d.times.iter().zip(&d.vehicles).zip(&d.alive).map(|((&t, s), a)| {
            let v = &s[i].attitude;
            let deg = (v[0].cos() * v[1].cos()).clamp(-1.0, 1.0).acos().to_degrees();
            (t, if a[i] { deg } else { f64::NAN })
        });
        (format!("robot {}", i + 1), pts.collect(), color(i))
    };
    let limit = crate::output::report::TILT_LIMIT_DEG;
    panels.push((
        "tilt of the working vehicles, acos(cos roll · cos pitch)".into(),
        "tilt (°)",
        (0..d.robots).map(tilt).collect(),
        vec![(format!("{limit}°"), limit, RED)],
    ));
    render!(st, "attitude", out, |root| attitude_panels(&root, &panels));
    Ok(())
}

/// A panel of a stacked figure: title, y label, lines, labelled horizontal lines.
type Panel<'a> = (String, &'a str, Vec<Series>, Vec<(String, f64, RGBColor)>);

/// Stacked time-series panels with one legend beside them.
fn attitude_panels<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, panels: &[Panel]) -> DResult<DB> {
    let (plots, side) = root.split_horizontally(W as i32 - 110);
    for (area, (t, unit, lines, hl)) in plots.split_evenly((panels.len(), 1)).iter().zip(panels) {
        series_panel(area, t, unit, lines, hl, &[], false)?;
    }
    let names = panels.first().map_or(&[][..], |p| &p.2[..]);
    for (k, (name, _, c)) in names.iter().enumerate() {
        let y = 40 + 20 * k as i32;
        side.draw(&PathElement::new(vec![(4, y), (22, y)], c.stroke_width(2)))?;
        side.draw(&Text::new(name.as_str(), (28, y - 7), LEGEND))?;
    }
    Ok(())
}

/// The safety filter per guidance tick (runs with barrier.csv): the smallest barrier
/// value h with 0, the largest correction ‖u − u_nom‖, and how many robots it steered;
/// hull contacts shaded.
fn render_barrier(
    d: &RunData,
    st: &mut crate::output::outdir::Staging,
    out: &mut Vec<String>,
    title: &str,
) -> Result<()> {
    if d.barrier.is_empty() {
        return Ok(());
    }
    // a tick with nothing within reach breaks the line
    let h: Vec<(f64, f64)> = d
        .barrier
        .iter()
        .map(|b| (b.t, b.min_barrier.unwrap_or(f64::NAN)))
        .collect();
    let corr: Vec<(f64, f64)> = d.barrier.iter().map(|b| (b.t, b.max_correction)).collect();
    let act: Vec<(f64, f64)> = d.barrier.iter().map(|b| (b.t, b.active as f64)).collect();
    let bands: Vec<(f64, f64)> = d
        .contacts
        .iter()
        .filter(|c| c.kind == "hull")
        .map(|c| (c.start, c.end.unwrap_or(d.times[d.times.len() - 1])))
        .collect();
    let t = |what: &str| format!("{title}: {what}");
    let panels: [Panel; 3] = [
        (
            t("smallest barrier value (hull contacts shaded)"),
            "h (m)",
            vec![("h".to_string(), h, color(0))],
            vec![("0".to_string(), 0.0, RED)],
        ),
        (
            t("largest correction"),
            "|u - u_nom| (m/s)",
            vec![("correction".to_string(), corr, color(1))],
            vec![],
        ),
        (
            t("robots steered"),
            "robots",
            vec![("active".to_string(), act, color(2))],
            vec![],
        ),
    ];
    render!(st, "barrier", out, |root| barrier_panels(&root, &panels, &bands));
    Ok(())
}

/// Three stacked panels, the contact bands on the first.
fn barrier_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Panel],
    bands: &[(f64, f64)],
) -> DResult<DB> {
    for (k, (area, (t, unit, lines, hl))) in root.split_evenly((panels.len(), 1)).iter().zip(panels).enumerate() {
        series_panel(area, t, unit, lines, hl, if k == 0 { bands } else { &[] }, false)?;
    }
    Ok(())
}

/// The closest pair's hull clearance(t), contacts shaded (worlds with hulls whose
/// summary names the pair).
fn render_clearance(
    d: &RunData,
    st: &mut crate::output::outdir::Staging,
    out: &mut Vec<String>,
    title: &str,
) -> Result<()> {
    let dir = &d.dir;
    if let (Some(sf), Some(pair)) = (
        &d.world.safety,
        d.summary["safety"]["min_hull_clearance_pair"].as_array(),
    ) {
        let id = |k: usize| {
            pair.get(k)
                .and_then(|v| v.as_u64())
                .map(|v| v as usize)
                .filter(|v| (1..=d.robots).contains(v))
        };
        let (Some(a), Some(b)) = (id(0), id(1)) else {
            return Err(Error::Parse {
                path: dir.join("summary.json"),
                line: 1,
                col: 1,
                msg: format!(
                    "safety.min_hull_clearance_pair must hold two robot ids in 1..={}",
                    d.robots
                ),
            });
        };
        let (a, b) = (a - 1, b - 1);
        let pose = |k: usize, i: usize| {
            let p = d.pos[k][i];
            if let Some(v) = d.vehicles.get(k).map(|s| s[i].attitude) {
                // tank vehicles as recorded (R = R_z R_y R_x)
                use crate::safety::Rotation;
                let q =
                    Rotation::from_rotation_z(v[2]) * Rotation::from_rotation_y(v[1]) * Rotation::from_rotation_x(v[0]);
                crate::safety::HullPose { p, q }
            } else if d.dim == 2 {
                crate::safety::HullPose::planar(p[0], p[1], d.heading[k][i])
            } else {
                let q = if k + 1 < d.times.len() { d.pos[k + 1][i] } else { p };
                crate::safety::HullPose::along(p, [q[0] - p[0], q[1] - p[1], q[2] - p[2]], None)
            }
        };
        let c: Vec<(f64, f64)> = d
            .times
            .iter()
            .enumerate()
            .map(|(k, &t)| (t, crate::safety::hull_distance(&sf.hull, &pose(k, a), &pose(k, b))))
            .collect();
        let bands: Vec<(f64, f64)> = d
            .contacts
            .iter()
            .filter(|c| c.kind == "hull" && c.a == a + 1 && c.b == b + 1)
            .map(|c| (c.start, c.end.unwrap_or(d.times[d.times.len() - 1])))
            .collect();
        let lines = vec![(format!("robots {} and {}", a + 1, b + 1), c, color(0))];
        let hl = vec![("contact (0 m)".to_string(), 0.0, RED)];
        render!(st, "clearance", out, |root| series(
            &root,
            &format!("{title}: closest pair's hull clearance (contacts shaded)"),
            "clearance (m)",
            &lines,
            &hl,
            &bands
        ));
    }
    Ok(())
}

/// Figures of a complete sweep output directory (results.csv, thresholds.csv), every
/// row checked as `sweep` writes it.
pub fn plot_sweep(dir: &Path) -> Result<Vec<PathBuf>> {
    fonts();
    crate::output::outdir::verify(dir, Some("sweep"))?;
    let read = |name: &str| crate::config::read_text(&dir.join(name));
    let p = dir.join("results.csv");
    let text = read("results.csv")?;
    let mut rate: std::collections::BTreeMap<String, std::collections::BTreeMap<u64, (usize, usize)>> =
        Default::default();
    for (line, c) in crate::output::sweep_format::csv_rows(&p, &text, crate::output::sweep_format::CASES_HEADER)? {
        crate::output::sweep_format::check_case_row(&c).map_err(|msg| Error::Parse {
            path: p.clone(),
            line,
            col: 1,
            msg,
        })?;
        // check_case_row made it a finite number
        let speed: f64 = c[3].parse().unwrap_or(0.0);
        let e = rate
            .entry(c[1].to_string())
            .or_default()
            .entry((speed * 1e6).round() as u64)
            .or_insert((0, 0));
        e.0 += 1;
        e.1 += usize::from(c[13] == "1");
    }
    let lines: Vec<_> = rate
        .iter()
        .enumerate()
        .map(|(k, (name, m))| {
            (
                name.clone(),
                m.iter()
                    .map(|(s, (n, ok))| (*s as f64 / 1e6, 100.0 * *ok as f64 / *n as f64))
                    .collect(),
                color(k),
            )
        })
        .collect();
    let tp = dir.join("thresholds.csv");
    let t = read("thresholds.csv")?;
    let mut th: std::collections::BTreeMap<String, Vec<f64>> = Default::default();
    for (line, c) in crate::output::sweep_format::csv_rows(&tp, &t, crate::output::sweep_format::THRESHOLDS_HEADER)? {
        crate::output::sweep_format::check_threshold_row(&c).map_err(|msg| Error::Parse {
            path: tp.clone(),
            line,
            col: 1,
            msg,
        })?;
        // check_threshold_row made c[5] a finite number
        th.entry(c[1].to_string())
            .or_default()
            .push(c[5].parse().unwrap_or(0.0));
    }
    let rates = match std::fs::read_to_string(dir.join("rates.csv")) {
        Ok(text) => Some(read_rates(&dir.join("rates.csv"), &text)?),
        // a sweep directory written before rates.csv existed: no interval bands
        Err(_) => None,
    };
    let mut st = crate::output::outdir::Staging::update(dir, "plot")?;
    let mut out = Vec::new();
    match &rates {
        Some(r) => {
            render!(st, "success", out, |root| band_chart(
                &root,
                "success rate against current speed (Wilson 95 % bands)",
                r,
                0
            ));
            render!(st, "claims", out, |root| claims_chart(&root, r));
        }
        None => render!(st, "success", out, |root| sweep_chart(
            &root,
            "success rate against current speed",
            &lines
        )),
    }
    if !th.is_empty() {
        render!(st, "thresholds", out, |root| threshold_chart(&root, &th));
    }
    st.commit()?;
    Ok(out.iter().map(|n| dir.join(n)).collect())
}

/// rates.csv by series (variant, and kind when there are several): per speed, the six
/// (rate, low, high) of success, the four claims and no contact.
type Rates = std::collections::BTreeMap<String, Vec<(f64, [(f64, f64, f64); 6])>>;

/// Read rates.csv: the variant's columns are those before `kind`; every number checked.
fn read_rates(p: &Path, text: &str) -> Result<Rates> {
    let header = text.lines().next().unwrap_or_default();
    let h: Vec<&str> = header.split(',').collect();
    let bad = |line: usize, msg: String| Error::Parse {
        path: p.to_path_buf(),
        line,
        col: 1,
        msg,
    };
    let kind = h
        .iter()
        .position(|c| *c == "kind")
        .filter(|&k| k > 0 && h.len() == k + 22)
        .ok_or_else(|| {
            bad(
                1,
                "not a rates.csv header (variant columns, kind, speed_m_s, n, …)".into(),
            )
        })?;
    let rows = crate::output::sweep_format::csv_rows(p, text, header)?;
    let kinds: std::collections::BTreeSet<&str> = rows.iter().map(|(_, c)| c[kind]).collect();
    let mut out = Rates::new();
    for (line, c) in &rows {
        let num = |i: usize| -> Result<f64> {
            c[i].parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(*line, format!("`{}`: `{}` is not a finite number", h[i], c[i])))
        };
        let mut v = [(0.0, 0.0, 0.0); 6];
        for (k, e) in v.iter_mut().enumerate() {
            let at = kind + 4 + 3 * k;
            *e = (num(at)?, num(at + 1)?, num(at + 2)?);
        }
        let mut name = c[..kind].join(" + ");
        if kinds.len() > 1 {
            name = format!("{name}, {}", c[kind]);
        }
        out.entry(name).or_default().push((num(kind + 1)?, v));
    }
    Ok(out)
}

/// Rate `which` (0 success, 1–4 the claims, 5 no contact) of every series against the
/// speed, in %, with its interval as a shaded band.
fn band_chart<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, title: &str, r: &Rates, which: usize) -> DResult<DB> {
    let x1 = r
        .values()
        .flat_map(|v| v.iter().map(|p| p.0))
        .fold(0.0_f64, f64::max)
        .max(1e-3);
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..x1, 0.0..105.0)?;
    chart
        .configure_mesh()
        .x_desc("current speed, turbulence σ (m/s)")
        .y_desc("rate (%)")
        .label_style(("sans-serif", 14))
        .draw()?;
    for (k, (name, pts)) in r.iter().enumerate() {
        let c = color(k);
        let mut band: Vec<(f64, f64)> = pts.iter().map(|(s, v)| (*s, 100.0 * v[which].2)).collect();
        band.extend(pts.iter().rev().map(|(s, v)| (*s, 100.0 * v[which].1)));
        chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.18).filled())))?;
        chart
            .draw_series(
                LineSeries::new(pts.iter().map(|(s, v)| (*s, 100.0 * v[which].0)), c.stroke_width(2)).point_size(4),
            )?
            .label(name.as_str())
            .legend(key(c, 2));
    }
    legend_box(&mut chart)?;
    Ok(())
}

/// The four claims' and no contact's rates against the speed, one panel each.
fn claims_chart<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, r: &Rates) -> DResult<DB> {
    let names = [
        "claim 1: path convergence",
        "claim 2: common speed",
        "claim 3: gaps in band",
        "claim 4: no overlap",
        "no hull contact",
    ];
    let panels = root.split_evenly((2, 3));
    for (k, area) in panels.iter().enumerate().take(5) {
        band_chart(area, names[k], r, k + 1)?;
    }
    Ok(())
}

fn sweep_chart<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, title: &str, lines: &[Series]) -> DResult<DB> {
    let x1 = lines
        .iter()
        .flat_map(|l| l.1.iter().map(|p| p.0))
        .fold(0.0_f64, f64::max)
        .max(1e-3);
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..x1, 0.0..105.0)?;
    chart
        .configure_mesh()
        .x_desc("current speed (m/s)")
        .y_desc("success rate (%)")
        .label_style(("sans-serif", 14))
        .draw()?;
    for (name, pts, c) in lines {
        let c = *c;
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)).point_size(4))?
            .label(name.as_str())
            .legend(key(c, 2));
    }
    legend_box(&mut chart)?;
    Ok(())
}

fn threshold_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    th: &std::collections::BTreeMap<String, Vec<f64>>,
) -> DResult<DB> {
    let y1 = th.values().flatten().copied().fold(0.0_f64, f64::max).max(1e-3) * 1.15;
    let n = th.len();
    let mut chart = ChartBuilder::on(root)
        .caption(
            "threshold current speed per variant (mean, min–max, each bisection)",
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), 0.0..y1)?;
    let names: Vec<String> = th.keys().cloned().collect();
    chart
        .configure_mesh()
        .x_desc("controller")
        .y_desc("threshold (m/s)")
        .x_labels(n)
        // a tick between or beyond the controllers gets no label
        .x_label_formatter(&|x| names.get(x.round() as usize).cloned().unwrap_or_default())
        .label_style(("sans-serif", 14))
        .draw()?;
    for (k, (name, v)) in th.iter().enumerate() {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let c = color(k);
        let x = k as f64;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x, lo), (x, hi)],
            c.stroke_width(2),
        )))?;
        // every threshold, spread sideways by its rank so equal values stay visible
        let m = v.len().max(2) as f64 - 1.0;
        chart.draw_series(
            v.iter()
                .enumerate()
                .map(|(i, &y)| Circle::new((x + 0.15 + 0.2 * i as f64 / m, y), 2, c.mix(0.6).filled())),
        )?;
        chart
            .draw_series(std::iter::once(Circle::new((x, mean), 6, c.filled())))?
            .label(name.as_str())
            .legend(move |(x, y)| Circle::new((x + 8, y), 5, c.filled()));
    }
    legend_box(&mut chart)?;
    Ok(())
}

/// The figures of `compare --out`: `overlay` (each vessel's logged and simulated track
/// in the plane) and `difference` (|Δp|(t) per vessel), into the staging directory.
pub fn render_compare(
    d: &RunData,
    rec: &crate::log::Recording,
    c: &crate::log::Comparison,
    st: &mut crate::output::outdir::Staging,
) -> Result<Vec<String>> {
    fonts();
    let mut out = Vec::new();
    let mut tracks: Vec<(Polyline, Polyline)> = Vec::with_capacity(d.robots);
    for i in 0..d.robots {
        let run: Polyline = d.pos.iter().map(|p| (p[i][0], p[i][1])).collect();
        let log: Polyline = (0..rec.times.len())
            .map(|k| (rec.at(k)[i].x[0], rec.at(k)[i].x[1]))
            .collect();
        tracks.push((run, log));
    }
    let title = d.title();
    render!(st, "overlay", out, |root| overlay_chart(
        &root,
        &format!("{title}: run (wide, light) and log (thin), top view"),
        &tracks
    ));
    let diff: Vec<Series> = (0..d.robots)
        .map(|i| {
            let v: Polyline = c.series.iter().filter(|s| s.1 == i + 1).map(|s| (s.0, s.2)).collect();
            (format!("vessel {}", i + 1), v, color(i))
        })
        .collect();
    render!(st, "difference", out, |root| series(
        &root,
        &format!("{title}: |p_log − p_run|"),
        "|Δp| (m)",
        &diff,
        &[],
        &[]
    ));
    Ok(out)
}

/// Each vessel's run track (wide, light) under its logged track (thin), x against y
/// with equal scales.
fn overlay_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    tracks: &[(Polyline, Polyline)],
) -> DResult<DB> {
    let pts = tracks
        .iter()
        .flat_map(|(a, b)| a.iter().chain(b))
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in pts {
        lo = [lo[0].min(p.0), lo[1].min(p.1)];
        hi = [hi[0].max(p.0), hi[1].max(p.1)];
    }
    if !(lo[0].is_finite() && hi[0].is_finite()) {
        (lo, hi) = ([0.0; 2], [1.0; 2]);
    }
    // equal scales: the plot area is W × H less the label areas
    let (cx, cy) = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]));
    let aspect = (W as f64 - 100.0) / (H as f64 - 90.0);
    let half_y = (0.5 * (hi[1] - lo[1])).max(0.5 * (hi[0] - lo[0]) / aspect).max(1e-3) * 1.05;
    let half_x = half_y * aspect;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((cx - half_x)..(cx + half_x), (cy - half_y)..(cy + half_y))?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 14))
        .draw()?;
    for (i, (run, log)) in tracks.iter().enumerate() {
        let c = color(i);
        chart
            .draw_series(LineSeries::new(run.iter().copied(), c.mix(0.35).stroke_width(6)))?
            .label(format!("vessel {} run", i + 1))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.mix(0.35).stroke_width(6)));
        chart
            .draw_series(LineSeries::new(log.iter().copied(), c.stroke_width(1)))?
            .label(format!("vessel {} log", i + 1))
            .legend(key(c, 1));
    }
    legend_box(&mut chart)
}
