//! A ROS 2 bag in MCAP (the `mcap` crate reads the container, chunks compressed with
//! zstd or lz4 or not at all): channels with message encoding `cdr` and the schemas
//! - `geometry_msgs/msg/PoseStamped`: one rigid body per topic, named by the topic's
//!   segment before `/pose` (`/usv1/pose`, `/vrpn_mocap/usv1/pose` → `usv1`), else its
//!   last segment;
//! - `geometry_msgs/msg/TransformStamped` and `tf2_msgs/msg/TFMessage` (`/tf`): one body
//!   per `child_frame_id` (`/tf_static` is skipped);
//! - `std_msgs/msg/Float64` on `<body>/omega`: the body's ω, stamped by the message's
//!   log time (the message has no header).
//!
//! Pose stamps are the header's (the message's log time when the header's is zero).
//! The CDR payload (4-byte encapsulation header, little or big endian) is decoded by the
//! `cdr-encoding` crate (RustDDS's, kept) through serde structs of the fixed layouts; it
//! reads strings and sequences from the payload slice without allocating their claimed
//! length, so a hostile length is an error, not an allocation (the `cdr` crate, 0.2.4,
//! allocates a string's or sequence's claimed length before checking it against the
//! input, so a 4 GB length in one message would be a 4 GB allocation). Other topics are listed
//! in a warning and skipped. Errors name `topic:message-index` (0-based, per topic).

use super::{check_pose, Format, Series, Stamped, MAX_BODIES, MAX_SAMPLES};
use crate::error::{Error, Result};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The MCAP magic bytes at the start of the file.
pub(crate) const MAGIC: &[u8] = b"\x89MCAP0\r\n";

#[derive(Deserialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}
#[derive(Deserialize)]
struct Header {
    stamp: Time,
    #[allow(dead_code)]
    frame_id: String,
}
#[derive(Deserialize)]
struct Vec3 {
    x: f64,
    y: f64,
    z: f64,
}
#[derive(Deserialize)]
struct Quat {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}
#[derive(Deserialize)]
struct Pose {
    position: Vec3,
    orientation: Quat,
}
#[derive(Deserialize)]
struct PoseStamped {
    header: Header,
    pose: Pose,
}
#[derive(Deserialize)]
struct Transform {
    translation: Vec3,
    rotation: Quat,
}
#[derive(Deserialize)]
struct TransformStamped {
    header: Header,
    child_frame_id: String,
    transform: Transform,
}
#[derive(Deserialize)]
struct TfMessage {
    transforms: Vec<TransformStamped>,
}

/// The message types read.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Pose,
    Transform,
    Tf,
    Omega,
}

fn kind_of(schema: &str) -> Option<Kind> {
    match schema {
        "geometry_msgs/msg/PoseStamped" => Some(Kind::Pose),
        "geometry_msgs/msg/TransformStamped" => Some(Kind::Transform),
        "tf2_msgs/msg/TFMessage" => Some(Kind::Tf),
        "std_msgs/msg/Float64" => Some(Kind::Omega),
        _ => None,
    }
}

/// Decode a CDR payload (encapsulation header, then the data) as `T`.
fn decode<'a, T: Deserialize<'a>>(data: &'a [u8]) -> std::result::Result<T, String> {
    if data.len() < 4 {
        return Err(format!(
            "{} bytes: shorter than the CDR encapsulation header",
            data.len()
        ));
    }
    let body = &data[4..];
    let r = match (data[0], data[1]) {
        (0, 0) => cdr_encoding::from_bytes::<T, byteorder::BigEndian>(body),
        (0, 1) => cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(body),
        (a, b) => {
            return Err(format!(
                "encapsulation {a:#04x}{b:02x} is not plain CDR (big or little endian)"
            ))
        }
    };
    r.map(|(v, _)| v).map_err(|e| format!("CDR: {e}"))
}

/// A body's name from a pose topic.
fn body_of_topic(topic: &str, suffix: &str) -> String {
    let t = topic.trim_matches('/');
    let t = t.strip_suffix(suffix).unwrap_or(t).trim_end_matches('/');
    t.rsplit('/').next().unwrap_or(t).to_string()
}

/// Accumulates the bag's bodies.
#[derive(Default)]
struct Bodies {
    index: BTreeMap<String, usize>,
    samples: Vec<Vec<Stamped>>,
    omega: BTreeMap<String, Vec<(i64, f64)>>,
    total: usize,
}

impl Bodies {
    fn push(&mut self, name: &str, s: Stamped, path: &Path, whr: &str) -> Result<()> {
        let n = self.index.len();
        let b = match self.index.get(name) {
            Some(&b) => b,
            None if n >= MAX_BODIES => {
                return Err(Error::invalid(
                    path,
                    whr,
                    format!("more than {MAX_BODIES} rigid bodies"),
                ));
            }
            None => {
                self.index.insert(name.to_string(), n);
                self.samples.push(Vec::new());
                n
            }
        };
        self.count(path, whr)?;
        self.samples[b].push(s);
        Ok(())
    }
    fn count(&mut self, path: &Path, whr: &str) -> Result<()> {
        self.total += 1;
        if self.total > MAX_SAMPLES {
            return Err(Error::invalid(
                path,
                whr,
                format!("more than {MAX_SAMPLES} poses and ω messages: split the bag"),
            ));
        }
        Ok(())
    }
}

fn stamp_ns(h: &Header, log_time: u64) -> i64 {
    if h.stamp.sec == 0 && h.stamp.nanosec == 0 {
        log_time.min(i64::MAX as u64) as i64
    } else {
        h.stamp.sec as i64 * 1_000_000_000 + h.stamp.nanosec as i64
    }
}

fn stamped(t_ns: i64, p: &Vec3, q: &Quat) -> std::result::Result<Stamped, String> {
    let x = [p.x, p.y, p.z];
    let q = check_pose(x, [q.w, q.x, q.y, q.z])?;
    Ok(Stamped {
        t_ns,
        x,
        q,
        omega: f64::NAN,
        omega_dot: f64::NAN,
        alive: true,
    })
}

/// One message of a known kind into `acc`.
fn message(
    acc: &mut Bodies,
    kind: Kind,
    topic: &str,
    idx: usize,
    log_time: u64,
    data: &[u8],
    path: &Path,
) -> Result<()> {
    let whr = format!("{topic}:{idx}");
    let bad = |m: String| Error::invalid(path, &whr, m);
    match kind {
        Kind::Pose => {
            let m: PoseStamped = decode(data).map_err(bad)?;
            let s = stamped(stamp_ns(&m.header, log_time), &m.pose.position, &m.pose.orientation).map_err(bad)?;
            acc.push(&body_of_topic(topic, "pose"), s, path, &whr)
        }
        Kind::Transform => {
            let m: TransformStamped = decode(data).map_err(bad)?;
            transform(acc, &m, log_time, path, &whr)
        }
        Kind::Tf => {
            let m: TfMessage = decode(data).map_err(bad)?;
            for t in &m.transforms {
                transform(acc, t, log_time, path, &whr)?;
            }
            Ok(())
        }
        Kind::Omega => {
            let v: f64 = decode(data).map_err(bad)?;
            if !(v.is_finite() && v.abs() <= 1e6) {
                return Err(bad(format!("ω = {v}: not a finite number within ±1e6")));
            }
            acc.count(path, &whr)?;
            let name = body_of_topic(topic, "omega");
            acc.omega
                .entry(name)
                .or_default()
                .push((log_time.min(i64::MAX as u64) as i64, v));
            Ok(())
        }
    }
}

fn transform(acc: &mut Bodies, t: &TransformStamped, log_time: u64, path: &Path, whr: &str) -> Result<()> {
    let s = stamped(
        stamp_ns(&t.header, log_time),
        &t.transform.translation,
        &t.transform.rotation,
    )
    .map_err(|m| Error::invalid(path, whr, format!("{}: {m}", t.child_frame_id)))?;
    acc.push(t.child_frame_id.trim_matches('/'), s, path, whr)
}

/// Read the bag in `bytes`.
pub(crate) fn read(bytes: &[u8], path: &Path) -> Result<Series> {
    let stream = mcap::MessageStream::new(bytes)
        .map_err(|e| Error::invalid(path, "mcap", format!("not a readable MCAP file: {e}")))?;
    let mut acc = Bodies::default();
    let mut per_topic: BTreeMap<String, usize> = BTreeMap::new();
    let mut skipped: BTreeMap<String, String> = BTreeMap::new();
    let mut last = String::from("the start");
    for (read, m) in stream.enumerate() {
        let m = m.map_err(|e| {
            Error::invalid(
                path,
                "mcap",
                format!("truncated or corrupt after {read} messages (the last read: {last}): {e}"),
            )
        })?;
        let topic = &m.channel.topic;
        let idx = per_topic.entry(topic.clone()).or_insert(0);
        let i = *idx;
        *idx += 1;
        last = format!("{topic}:{i}");
        let schema = m.channel.schema.as_ref().map_or("(none)", |s| s.name.as_str());
        let kind = kind_of(schema).filter(|_| topic != "/tf_static");
        let Some(kind) = kind.filter(|k| *k != Kind::Omega || topic.trim_end_matches('/').ends_with("omega")) else {
            skipped.entry(topic.clone()).or_insert_with(|| schema.to_string());
            continue;
        };
        if m.channel.message_encoding != "cdr" {
            return Err(Error::invalid(
                path,
                format!("{topic}:{i}"),
                format!(
                    "message encoding `{}`: a ROS 2 bag's {schema} is CDR",
                    m.channel.message_encoding
                ),
            ));
        }
        message(&mut acc, kind, topic, i, m.log_time, &m.data, path)?;
    }
    finish(acc, skipped, path)
}

/// The series, the ω of each body, and a warning for skipped topics.
fn finish(acc: Bodies, skipped: BTreeMap<String, String>, path: &Path) -> Result<Series> {
    if acc.samples.is_empty() {
        let topics: Vec<String> = skipped.iter().map(|(t, s)| format!("{t} ({s})")).collect();
        return Err(Error::invalid(
            path,
            "mcap",
            format!(
                "no geometry_msgs/msg/PoseStamped, TransformStamped or tf2_msgs/msg/TFMessage topic with CDR messages; the bag has: {}",
                if topics.is_empty() { "no messages".into() } else { topics.join(", ") }
            ),
        ));
    }
    // bodies in natural order of their names (usv2 before usv10)
    let mut names: Vec<(String, usize)> = acc.index.into_iter().collect();
    names.sort_by(|a, b| natural(&a.0, &b.0));
    let mut samples = acc.samples;
    let series: Vec<Vec<Stamped>> = names.iter().map(|(_, b)| std::mem::take(&mut samples[*b])).collect();
    let mut omega_map = acc.omega;
    let omega: Vec<Vec<(i64, f64)>> = names
        .iter()
        .map(|(n, _)| omega_map.remove(n).unwrap_or_default())
        .collect();
    let mut warnings = Vec::new();
    if !skipped.is_empty() {
        let topics: Vec<String> = skipped.iter().take(20).map(|(t, s)| format!("{t} ({s})")).collect();
        warnings.push(format!("topics not read: {}", topics.join(", ")));
    }
    for n in omega_map.keys() {
        warnings.push(format!("ω topic of `{n}` has no pose topic: not used"));
    }
    Ok(Series {
        format: Format::Mcap,
        names: names.into_iter().map(|(n, _)| n).collect(),
        ids_given: false,
        samples: series,
        omega,
        has_omega_column: false,
        has_heading: true,
        has_z: true,
        frame_note: Some("poses taken as given (ROS: x forward, y left, z up, REP 103)".into()),
        warnings,
    })
}

/// Natural order: digit runs compared as numbers.
pub(crate) fn natural(a: &str, b: &str) -> std::cmp::Ordering {
    let key = |s: &str| -> Vec<(String, u64)> {
        let mut out = Vec::new();
        let mut text = String::new();
        let mut num: Option<u64> = None;
        for c in s.chars() {
            if let Some(d) = c.to_digit(10) {
                num = Some(num.unwrap_or(0).saturating_mul(10).saturating_add(d as u64));
            } else {
                if let Some(n) = num.take() {
                    out.push((std::mem::take(&mut text), n));
                }
                text.push(c);
            }
        }
        out.push((text, num.unwrap_or(0)));
        out
    };
    key(a).cmp(&key(b)).then(a.cmp(b))
}
