"""Real experiments in, standard viewers out (issue 25), through the command line.

A simulated run's poses, with motion-capture noise added here, are written as a ROS 2
bag by the independent `mcap` / `mcap-ros2-support` writer, as a CSV and as an
OptiTrack Motive CSV export with Y up (written here from the Motive format, not by
platoon); `platoon assess` on each must give the run's claims, ordering and gaps, its
hull clearance within 1 mm and its contacts. `platoon export`'s MCAP is read back with
the independent `mcap` reader: every pose equals trajectory.csv to 1e-9, and the
channel and schema names are those docs/outputs.md lists.
"""

import json
import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

mcap_reader = pytest.importorskip("mcap.reader")
ros2_writer = pytest.importorskip("mcap_ros2.writer")

ROOT = Path(__file__).resolve().parents[2]
SIGMA_P = 1e-4  # m: motion-capture position noise added to the logged poses
SIGMA_H = 1e-3  # rad: heading noise

POSE_STAMPED = """std_msgs/Header header
geometry_msgs/Pose pose
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
================================================================================
MSG: geometry_msgs/Pose
Point position
Quaternion orientation
================================================================================
MSG: geometry_msgs/Point
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
"""


def world_file(tmp: Path, name: str) -> Path:
    """The world at the physics rate (samples = the safety monitor's instants)."""
    text = (ROOT / "worlds" / f"{name}.ron").read_text()
    text = text.replace('"../vessels/', f'"{ROOT}/vessels/')
    text = re.sub(r"time: \(t_end: ([0-9.]+)\)", r"time: (t_end: \1, sample_rate_hz: 200.0)", text)
    assert "sample_rate_hz: 200.0" in text
    p = tmp / f"{name}.ron"
    p.write_text(text)
    return p


def run(cli, *args, check=True):
    r = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, timeout=600)
    if check:
        assert r.returncode == 0, r.stderr
    return r


@pytest.fixture(scope="module", params=["pool-circle", "contact-crossing"])
def case(request, cli, tmp_path_factory):
    tmp = tmp_path_factory.mktemp(request.param)
    w = world_file(tmp, request.param)
    out = tmp / "run"
    run(cli, "run", w, "--out", out, "--quiet")
    summary = json.loads((out / "summary.json").read_text())
    traj = pd.read_csv(out / "trajectory.csv")
    rng = np.random.default_rng(25)
    noisy = traj[["t", "robot", "x", "y", "heading", "omega"]].copy()
    noisy["x"] += rng.normal(0, SIGMA_P, len(noisy))
    noisy["y"] += rng.normal(0, SIGMA_P, len(noisy))
    noisy["heading"] += rng.normal(0, SIGMA_H, len(noisy))
    return dict(tmp=tmp, world=w, out=out, summary=summary, traj=traj, noisy=noisy)


def write_bag(path: Path, noisy: pd.DataFrame, omega=True):
    with open(path, "wb") as f:
        wr = ros2_writer.Writer(f)
        pose = wr.register_msgdef("geometry_msgs/msg/PoseStamped", POSE_STAMPED)
        f64 = wr.register_msgdef("std_msgs/msg/Float64", "float64 data")
        for row in noisy.itertuples():
            ns = int(round(row.t * 1e9))
            stamp = {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}
            msg = {
                "header": {"stamp": stamp, "frame_id": "world"},
                "pose": {
                    "position": {"x": row.x, "y": row.y, "z": 0.0},
                    "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(row.heading / 2), "w": math.cos(row.heading / 2)},
                },
            }
            wr.write_message(f"/usv{row.robot}/pose", pose, msg, log_time=ns, publish_time=ns)
            if omega:
                wr.write_message(f"/usv{row.robot}/omega", f64, {"data": row.omega}, log_time=ns, publish_time=ns)
        wr.finish()


def write_motive(path: Path, noisy: pd.DataFrame):
    """Motive's CSV export, quaternions, metres, Y up: X = x, Y = z, Z = −y; a turn ψ
    about the up axis is the quaternion (0, sin ψ/2, 0, cos ψ/2)."""
    robots = sorted(noisy.robot.unique())
    names = [f"usv{r}" for r in robots]
    frames = noisy.t.unique()
    lines = [
        f"Format Version,1.23,Take Name,test,Capture Frame Rate,200.000000,Export Frame Rate,200.000000,"
        f"Total Frames in Take,{len(frames)},Total Exported Frames,{len(frames)},Rotation Type,Quaternion,"
        "Length Units,Meters,Coordinate Space,Global",
        "",
        ",Type," + ",".join(["Rigid Body"] * 7 * len(names)),
        ",Name," + ",".join(n for n in names for _ in range(7)),
        ",ID," + ",".join(str(i + 1) for i in range(len(names)) for _ in range(7)),
        ",," + ",".join((["Rotation"] * 4 + ["Position"] * 3) * len(names)),
        "Frame,Time (Seconds)," + ",".join(["X", "Y", "Z", "W", "X", "Y", "Z"] * len(names)),
    ]
    by_t = noisy.sort_values(["t", "robot"]).groupby("t", sort=True)
    for k, (t, g) in enumerate(by_t):
        cells = [str(k), repr(float(t))]
        for r in g.itertuples():
            h = r.heading
            cells += [repr(v) for v in (0.0, math.sin(h / 2), 0.0, math.cos(h / 2), r.x, 0.0, -r.y)]
        lines.append(",".join(cells))
    path.write_text("\n".join(lines) + "\n")


def assess(cli, log, world):
    return json.loads(run(cli, "assess", log, "--world", world, "--json").stdout)


def same_judgement(a, s, omega=True):
    """The log's summary `a` against the run's `s`; `a` follows the summary schema."""
    jsonschema = pytest.importorskip("jsonschema")
    jsonschema.validate(a, json.loads((ROOT / "docs" / "summary.schema.json").read_text()))
    assert a["source"]["kind"] == "log"
    if omega:
        assert a["claims"] == s["claims"]
        assert a["platoon"] == s["platoon"]
        assert a["ordering"] == s["ordering"]
        assert np.allclose(a["final_gaps"], s["final_gaps"], atol=1e-9, rtol=0)
    else:
        assert a["claims"]["path_convergence"] == s["claims"]["path_convergence"]
        for k in ("common_speed", "gaps_in_band", "no_overlap"):
            assert a["claims"][k] is None
        assert a["platoon"] is None and a["ordering"] == []
    sa, ss = a["safety"], s["safety"]
    assert abs(sa["min_hull_clearance_m"] - ss["min_hull_clearance_m"]) < 1e-3
    assert sa["hull_contacts"] == ss["hull_contacts"]
    assert sa["wall_contacts"] == ss["wall_contacts"]
    for ca, cs in zip(sa["contacts"], ss["contacts"]):
        assert (ca["kind"], ca["a"], ca["b"]) == (cs["kind"], cs["a"], cs["b"])
        assert abs(ca["start"] - cs["start"]) <= 0.02


def test_bag_judged_as_the_run(cli, case):
    bag = case["tmp"] / "run.mcap"
    write_bag(bag, case["noisy"])
    same_judgement(assess(cli, bag, case["world"]), case["summary"])


def test_bag_without_omega_judges_what_it_can(cli, case):
    bag = case["tmp"] / "poses.mcap"
    write_bag(bag, case["noisy"], omega=False)
    a = assess(cli, bag, case["world"])
    same_judgement(a, case["summary"], omega=False)
    assert sorted(a["source"]["not_judged"]) == ["common_speed", "gaps_in_band", "no_overlap"]


def test_csv_judged_as_the_run(cli, case):
    p = case["tmp"] / "log.csv"
    case["noisy"].to_csv(p, index=False)
    same_judgement(assess(cli, p, case["world"]), case["summary"])


def test_motive_y_up_judged_as_the_run(cli, case):
    p = case["tmp"] / "take.csv"
    write_motive(p, case["noisy"])
    a = assess(cli, p, case["world"])
    assert a["source"]["format"] == "motive" and "Y-up" in a["source"]["frame"]
    same_judgement(a, case["summary"], omega=False)


def test_compare_with_itself_is_zero(cli, case):
    out = json.loads(run(cli, "compare", case["out"] / "trajectory.csv", case["out"], "--json").stdout)
    for v in out["comparison"]["vessels"]:
        assert v["rms_m"] == 0.0 and v["max_m"] == 0.0


def test_compare_noisy_log_is_the_noise(cli, case):
    p = case["tmp"] / "log.csv"
    case["noisy"].to_csv(p, index=False)
    out = json.loads(run(cli, "compare", p, case["out"], "--json").stdout)
    tr = case["traj"]
    for v in out["comparison"]["vessels"]:
        mine = case["noisy"][case["noisy"].robot == v["robot"]]
        ref = tr[tr.robot == v["robot"]]
        d = np.hypot(mine.x.values - ref.x.values, mine.y.values - ref.y.values)
        assert abs(v["rms_m"] - math.sqrt(np.mean(d**2))) < 1e-12
        assert abs(v["max_m"] - d.max()) < 1e-12


def test_start_from_reproduces_the_run(cli, case):
    p = case["tmp"] / "log.csv"
    case["noisy"].to_csv(p, index=False)
    again = case["tmp"] / "again"
    run(cli, "run", case["world"], "--start-from", p, "--out", again, "--quiet")
    s = json.loads((again / "summary.json").read_text())
    assert s["claims"] == case["summary"]["claims"] and s["ordering"] == case["summary"]["ordering"]
    a, b = pd.read_csv(again / "trajectory.csv"), case["traj"]
    first = a[a.t == 0.0]
    n0 = case["noisy"][case["noisy"].t == 0.0]
    assert np.allclose(first.x.values, n0.x.values, atol=1e-12) and np.allclose(first.y.values, n0.y.values, atol=1e-12)
    d = np.hypot(a.x.values - b.x.values, a.y.values - b.y.values)
    rms = math.sqrt(np.mean(d**2))
    if case["summary"]["safety"]["hull_contacts"] == 0:
        # the start moved by the log's noise (σ 0.1 mm); the closed loop keeps the runs
        # within it on average and within 10 σ everywhere (measured 0.065 mm, 0.43 mm)
        assert rms < SIGMA_P and d.max() < 10 * SIGMA_P, (rms, d.max())
    else:
        # a head-on contact amplifies the start's difference (measured RMS 1.6 mm, max
        # 6.0 mm for σ 0.1 mm): the same contacts, within a hull's centimetre
        assert s["safety"]["hull_contacts"] == case["summary"]["safety"]["hull_contacts"]
        assert rms < 5e-3 and d.max() < 2e-2, (rms, d.max())


def documented_channels():
    text = (ROOT / "docs" / "outputs.md").read_text()
    sec = text.split("## MCAP export")[1].split("\n## ")[0]
    return set(re.findall(r"^\| `([^`]+)` \| `([^`]+)` \|", sec, re.M))


def test_export_poses_equal_trajectory(cli, case):
    f = case["tmp"] / "export.mcap"
    run(cli, "export", case["out"], "--mcap", f)
    tr = case["traj"]
    n = tr.robot.max()
    want = {(t.replace("{i}", str(i)), s) for (t, s) in documented_channels() for i in range(1, n + 1)}
    seen, poses = set(), {}
    with open(f, "rb") as fh:
        for schema, channel, message in mcap_reader.make_reader(fh).iter_messages():
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            seen.add((channel.topic, schema.name))
            m = re.fullmatch(r"/robot(\d+)/pose", channel.topic)
            if m:
                body = json.loads(message.data)
                poses[(message.log_time, int(m.group(1)))] = body["pose"]
    assert seen == want
    assert len(poses) == len(tr)
    for r in tr.itertuples():
        p = poses[(int(round(r.t * 1e9)), r.robot)]
        assert abs(p["position"]["x"] - r.x) <= 1e-9 and abs(p["position"]["y"] - r.y) <= 1e-9
        q = p["orientation"]
        yaw = math.atan2(2 * (q["w"] * q["z"] + q["x"] * q["y"]), 1 - 2 * (q["y"] ** 2 + q["z"] ** 2))
        assert abs(math.remainder(yaw - r.heading, 2 * math.pi)) <= 1e-9
