//! A run directory as MCAP (the `mcap` crate writes the container, chunks zstd
//! compressed) for Foxglove and other MCAP viewers: Foxglove's schemas with JSON
//! encoding (schema encoding `jsonschema`, message encoding `json`), log and publish
//! times the run's t (t = 0 is 0 ns). Channels ([`CHANNELS`], docs/outputs.md):
//!
//! - `/robot{i}/pose` (`foxglove.PoseInFrame`) per robot, `/platoon/poses`
//!   (`foxglove.PosesInFrame`) all robots, at every sample, in frame `world`;
//! - `/tf` (`foxglove.FrameTransforms`): `world` → `robot{i}` at every sample;
//! - `/platoon/scene` (`foxglove.SceneUpdate`) once at t = 0: the path as a line strip
//!   in `world`, each hull's plan-view outline as a line loop in its `robot{i}` frame;
//! - `/platoon/log` (`foxglove.Log`): each contact at its start (warning), the claims
//!   at the last sample (info);
//! - `/platoon/omega` (`platoon.Omega`) and `/platoon/phi` (`platoon.Phi`): plain JSON of
//!   ω, ω̇ and φ per robot at every sample.
//!
//! Orientations: pool vessels their heading about z; tank vehicles their ZYX attitude;
//! single integrators the heading the replay draws (along the motion). Numbers are
//! written with the shortest text that reads back to the same f64.

use crate::error::{Error, Result};
use crate::output::rundir::RunData;
use serde_json::{json, Value};
use std::path::Path;

/// (topic, schema) of every channel written; `{i}` is the robot id.
pub const CHANNELS: [(&str, &str); 7] = [
    ("/robot{i}/pose", "foxglove.PoseInFrame"),
    ("/platoon/poses", "foxglove.PosesInFrame"),
    ("/tf", "foxglove.FrameTransforms"),
    ("/platoon/scene", "foxglove.SceneUpdate"),
    ("/platoon/log", "foxglove.Log"),
    ("/platoon/omega", "platoon.Omega"),
    ("/platoon/phi", "platoon.Phi"),
];

/// What an export wrote.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ExportStats {
    /// Messages written.
    pub messages: u64,
    /// Channels.
    pub channels: usize,
    /// Samples.
    pub samples: usize,
}

/// A JSON Schema of an object with the given properties (names only, typed loosely:
/// the names and structure Foxglove's schemas give).
fn schema(title: &str, props: &[(&str, &str)]) -> Vec<u8> {
    let p: serde_json::Map<String, Value> = props
        .iter()
        .map(|(k, t)| ((*k).to_string(), json!({ "type": t })))
        .collect();
    serde_json::to_vec(&json!({"title": title, "type": "object", "properties": p})).unwrap_or_default()
}

fn stamp(t: f64) -> Value {
    let ns = (t * 1e9).round().max(0.0) as u64;
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

fn ns(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

/// Unit quaternion (x, y, z, w) of R = R_z(yaw) R_y(pitch) R_x(roll).
fn quat(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
    let (sr, cr) = (0.5 * roll).sin_cos();
    let (sp, cp) = (0.5 * pitch).sin_cos();
    let (sy, cy) = (0.5 * yaw).sin_cos();
    [
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ]
}

fn pose(d: &RunData, k: usize, i: usize) -> Value {
    let p = d.pos[k][i];
    let q = match d.vehicles.get(k) {
        Some(v) => quat(v[i].attitude[0], v[i].attitude[1], v[i].attitude[2]),
        None => quat(0.0, 0.0, d.heading[k][i]),
    };
    json!({"position": {"x": p[0], "y": p[1], "z": p[2]}, "orientation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]}})
}

type Writer = mcap::Writer<std::io::Cursor<Vec<u8>>>;

struct Out {
    w: Writer,
    path: std::path::PathBuf,
    messages: u64,
}

impl Out {
    fn channel(&mut self, topic: &str, name: &str, props: &[(&str, &str)]) -> Result<u16> {
        let path = self.path.clone();
        let e = |e: mcap::McapError| Error::Write {
            path: path.clone(),
            source: std::io::Error::other(e.to_string()),
        };
        let s = self.w.add_schema(name, "jsonschema", &schema(name, props)).map_err(e)?;
        self.w.add_channel(s, topic, "json", &Default::default()).map_err(e)
    }
    fn put(&mut self, ch: u16, t: f64, v: &Value) -> Result<()> {
        let data = serde_json::to_vec(v).map_err(|e| Error::Write {
            path: self.path.clone(),
            source: std::io::Error::other(e.to_string()),
        })?;
        let h = mcap::records::MessageHeader {
            channel_id: ch,
            sequence: self.messages as u32,
            log_time: ns(t),
            publish_time: ns(t),
        };
        self.messages += 1;
        self.w.write_to_known_channel(&h, &data).map_err(|e| Error::Write {
            path: self.path.clone(),
            source: std::io::Error::other(e.to_string()),
        })
    }
}

const POSE: &[(&str, &str)] = &[("timestamp", "object"), ("frame_id", "string"), ("pose", "object")];
const POSES: &[(&str, &str)] = &[("timestamp", "object"), ("frame_id", "string"), ("poses", "array")];
const TF: &[(&str, &str)] = &[("transforms", "array")];
const SCENE: &[(&str, &str)] = &[("deletions", "array"), ("entities", "array")];
const LOG: &[(&str, &str)] = &[
    ("timestamp", "object"),
    ("level", "integer"),
    ("message", "string"),
    ("name", "string"),
    ("file", "string"),
    ("line", "integer"),
];

/// Write the run directory `d` as MCAP at `file` (through a temporary and a rename).
pub fn export_mcap(d: &RunData, file: &Path) -> Result<ExportStats> {
    let werr = |e: mcap::McapError| Error::Write {
        path: file.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    };
    let w = mcap::WriteOptions::new()
        .profile("")
        .library(format!("platoon {}", env!("CARGO_PKG_VERSION")))
        .create(std::io::Cursor::new(Vec::new()))
        .map_err(werr)?;
    let mut o = Out {
        w,
        path: file.to_path_buf(),
        messages: 0,
    };
    let n = d.robots;
    let mut robot = Vec::with_capacity(n);
    for i in 0..n {
        robot.push(o.channel(&format!("/robot{}/pose", i + 1), "foxglove.PoseInFrame", POSE)?);
    }
    let poses = o.channel("/platoon/poses", "foxglove.PosesInFrame", POSES)?;
    let tf = o.channel("/tf", "foxglove.FrameTransforms", TF)?;
    let scene = o.channel("/platoon/scene", "foxglove.SceneUpdate", SCENE)?;
    let log = o.channel("/platoon/log", "foxglove.Log", LOG)?;
    let omega = o.channel(
        "/platoon/omega",
        "platoon.Omega",
        &[("t", "number"), ("omega", "array"), ("omega_dot", "array")],
    )?;
    let phi = o.channel(
        "/platoon/phi",
        "platoon.Phi",
        &[("t", "number"), ("phi", "array"), ("max_abs_phi", "array")],
    )?;
    o.put(scene, d.times[0], &scene_update(d))?;
    let mut contacts: Vec<&crate::output::rundir::ContactRow> = d.contacts.iter().collect();
    contacts.sort_by(|a, b| a.start.total_cmp(&b.start));
    let mut next = 0;
    for (k, &t) in d.times.iter().enumerate() {
        samples(&mut o, d, k, t, (&robot, poses, tf, omega, phi))?;
        // each contact at the first sample at or after its start
        while next < contacts.len() && (contacts[next].start <= t + 1e-12 || k + 1 == d.times.len()) {
            let c = contacts[next];
            let msg = format!("contact ({}) of {} and {} from t = {} s", c.kind, c.a, c.b, c.start);
            o.put(log, t, &log_msg(t, 3, &msg))?;
            next += 1;
        }
    }
    let last = *d.times.last().unwrap_or(&0.0);
    let claims = d.summary.get("claims").cloned().unwrap_or(Value::Null);
    let msg = format!(
        "claims {claims}; platoon {}; ordering {}",
        d.summary.get("platoon").unwrap_or(&Value::Null),
        d.summary.get("ordering").unwrap_or(&Value::Null)
    );
    o.put(log, last, &log_msg(last, 2, &msg))?;
    o.w.finish().map_err(werr)?;
    let bytes = std::mem::replace(&mut o.w, dummy()?).into_inner().into_inner();
    crate::output::outdir::write_atomic_bytes(file, &bytes)?;
    Ok(ExportStats {
        messages: o.messages,
        channels: n + 6,
        samples: d.times.len(),
    })
}

/// An empty writer to swap the finished one out (the writer's buffer is taken whole).
fn dummy() -> Result<Writer> {
    mcap::Writer::new(std::io::Cursor::new(Vec::new())).map_err(|e| Error::Write {
        path: "<memory>".into(),
        source: std::io::Error::other(e.to_string()),
    })
}

fn log_msg(t: f64, level: u8, msg: &str) -> Value {
    json!({"timestamp": stamp(t), "level": level, "message": msg, "name": "platoon", "file": "", "line": 0})
}

/// The messages of sample k: each robot's pose, all poses, the frames, ω and φ.
fn samples(o: &mut Out, d: &RunData, k: usize, t: f64, ch: (&[u16], u16, u16, u16, u16)) -> Result<()> {
    let (robot, poses, tf, omega, phi) = ch;
    let n = d.robots;
    let mut all = Vec::with_capacity(n);
    let mut frames = Vec::with_capacity(n);
    for i in 0..n {
        let p = pose(d, k, i);
        o.put(
            robot[i],
            t,
            &json!({"timestamp": stamp(t), "frame_id": "world", "pose": p}),
        )?;
        frames.push(json!({
            "timestamp": stamp(t), "parent_frame_id": "world", "child_frame_id": format!("robot{}", i + 1),
            "translation": p["position"], "rotation": p["orientation"],
        }));
        all.push(p);
    }
    o.put(
        poses,
        t,
        &json!({"timestamp": stamp(t), "frame_id": "world", "poses": all}),
    )?;
    o.put(tf, t, &json!({ "transforms": frames }))?;
    o.put(
        omega,
        t,
        &json!({"t": t, "omega": d.omega[k], "omega_dot": d.omega_dot[k]}),
    )?;
    let comps: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let f = d.world.path.eval(d.omega[k][i]).f;
            (0..d.dim).map(|j| d.pos[k][i][j] - f[j]).collect()
        })
        .collect();
    o.put(phi, t, &json!({"t": t, "phi": comps, "max_abs_phi": d.phi[k]}))
}

fn line(kind: u8, points: Vec<Value>, rgba: [f64; 4]) -> Value {
    json!({
        "type": kind,
        "pose": {"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
        "thickness": 0.02, "scale_invariant": false, "points": points,
        "color": {"r": rgba[0], "g": rgba[1], "b": rgba[2], "a": rgba[3]}, "colors": [], "indices": [],
    })
}

fn entity(t: f64, frame: &str, id: &str, lines: Vec<Value>, locked: bool) -> Value {
    json!({
        "timestamp": stamp(t), "frame_id": frame, "id": id, "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": locked, "metadata": [], "arrows": [], "cubes": [], "spheres": [], "cylinders": [],
        "lines": lines, "triangles": [], "texts": [], "models": [],
    })
}

/// The path (one period, or ω over the run's span) and the hull outlines.
fn scene_update(d: &RunData) -> Value {
    let t0 = d.times[0];
    let (lo, hi) = match d.world.path.period() {
        Some(p) => (0.0, p),
        None => {
            let all = d.omega.iter().flatten().copied();
            let (a, b) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), w| (a.min(w), b.max(w)));
            (a, b)
        }
    };
    let pts: Vec<Value> = (0..=512)
        .map(|j| {
            let f = d.world.path.eval(lo + (hi - lo) * j as f64 / 512.0).f;
            json!({"x": f[0], "y": f[1], "z": f[2]})
        })
        .collect();
    let mut entities = vec![entity(
        t0,
        "world",
        "path",
        vec![line(0, pts, [0.2, 0.4, 1.0, 1.0])],
        false,
    )];
    if let Some(sf) = &d.world.safety {
        for i in 0..d.robots {
            let pts: Vec<Value> = sf
                .outline
                .iter()
                .map(|p| json!({"x": p[0], "y": p[1], "z": 0.0}))
                .collect();
            let fr = format!("robot{}", i + 1);
            entities.push(entity(
                t0,
                &fr,
                &format!("hull{}", i + 1),
                vec![line(1, pts, [1.0, 0.5, 0.0, 1.0])],
                true,
            ));
        }
    }
    json!({"deletions": [], "entities": entities})
}
