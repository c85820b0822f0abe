"""Issue 24: the core bindings: plant names, results without text round trips,
simulations across threads, structured world errors, pickling."""

import copy
import json
import pickle
import subprocess
import threading

import numpy as np
import pytest

import platoon


def shipped(root):
    return sorted(str(p.relative_to(root)) for p in (root / "worlds").glob("*.ron"))


def plant_in_text(text):
    """The plant a world file names, read from its text (independent of the binding)."""
    body = "\n".join(line.split("//")[0] for line in text.splitlines())
    if "Tank(" in body:
        return "tank"
    if "Pool(" in body:
        return "pool"
    return "single_integrator"


def test_plant_is_right_for_every_shipped_world(root):
    seen = set()
    for w in shipped(root):
        text = (root / w).read_text()
        world = platoon.load_world(w) if not w.split("/")[-1].startswith("sweep-") else None
        if world is None:
            continue
        want = plant_in_text(text)
        assert world.plant == want, (w, world.plant, want)
        seen.add(want)
    assert seen == {"tank", "pool", "single_integrator"}


@pytest.mark.parametrize(
    "world", ["worlds/si-circle.ron", "worlds/pool-breakdown.ron", "worlds/tank-breakdown.ron", "worlds/contact-crossing.ron"]
)
def test_summary_and_trajectory_equal_the_cli_files(world, cli, tmp_path):
    out = tmp_path / "cli"
    subprocess.run([str(cli), "run", world, "--quiet", "--out", str(out)], check=True, capture_output=True)
    r = platoon.run(world)
    want = json.loads((out / "summary.json").read_text())
    got = r.summary
    assert got == want
    # the same keys in the same order, all the way down
    assert json.dumps(got) == json.dumps(want)
    # the trajectory columns equal the file's, value for value (read with numpy's own parser)
    header = (out / "trajectory.csv").read_text().split("\n", 1)[0].split(",")
    data = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1, ndmin=2)
    tr = r.trajectory
    assert list(tr) == header
    for j, c in enumerate(header):
        col = tr[c]
        assert col.dtype == (np.int64 if c in ("robot", "alive", "saturated") else np.float64), c
        assert np.array_equal(col.astype(np.float64), data[:, j], equal_nan=True), c
    c = r.contacts
    p = out / "contacts.csv"
    if c is not None and p.exists():
        lines = p.read_text().splitlines()
        head = lines[0].split(",")
        assert list(c) == head
        rows = [l.split(",") for l in lines[1:]]
        assert c["kind"] == [row[0] for row in rows]
        for j, name in enumerate(head[1:], start=1):
            want_col = np.array([float(row[j]) if row[j] else np.nan for row in rows])
            assert np.array_equal(np.asarray(c[name], dtype=np.float64), want_col, equal_nan=True), name


def test_check_assessment_equals_the_cli_json(cli):
    out = subprocess.run([str(cli), "check", "worlds/pool-circle.ron", "--json"], capture_output=True, text=True)
    want = json.loads(out.stdout)
    got = platoon.check("worlds/pool-circle.ron")["assessment"]
    assert got == want and json.dumps(got) == json.dumps(want)


def _stepped(world, ticks):
    sim = platoon.Simulation(world)
    for k in range(ticks):
        s = sim.state()
        p = s["positions"][0, :2]
        sim.set_commands([0], [-0.2 * p / max(np.linalg.norm(p), 1e-9)])
        sim.step()
    return sim


@pytest.mark.parametrize("world", ["worlds/pool-circle.ron", "worlds/si-circle.ron"])
def test_a_simulation_stepped_on_a_worker_thread_equals_one_on_the_main_thread(world):
    w = platoon.load_world(world)
    main = _stepped(w, 40)
    box = {}

    def work():
        box["sim"] = _stepped(w, 40)

    t = threading.Thread(target=work)
    t.start()
    t.join()
    other = box["sim"]
    a, b = main.state(), other.state()
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    # made on the worker, finished here
    ra, rb = main.finish(), other.finish()
    assert ra.summary == rb.summary
    for k, v in ra.trajectory.items():
        assert np.array_equal(v, rb.trajectory[k]), k


def test_a_simulation_used_by_two_threads_at_once_raises_simulation_error():
    """Two threads step one simulation (steps release the GIL); whoever meets the other's
    lock gets a SimulationError, never a PanicException or a deadlock."""
    sim = platoon.Simulation("worlds/basin-100.ron")
    caught = {"main": [], "worker": []}
    stop = threading.Event()

    def hammer(who):
        while not stop.is_set():
            try:
                if sim.done:
                    break
                sim.step()
            except platoon.SimulationError as e:
                caught[who].append(e)
                stop.set()
            except BaseException as e:  # noqa: BLE001 - the kind of exception is the test
                caught[who].append(e)
                stop.set()

    t = threading.Thread(target=hammer, args=("worker",))
    t.start()
    hammer("main")
    t.join()
    errors = caught["main"] + caught["worker"]
    assert errors, "the two threads never met"
    for e in errors:
        assert type(e) is platoon.SimulationError, type(e)
        assert "in use by another thread" in str(e)
    # afterwards it is usable from here
    t0 = sim.time
    sim.step()
    assert sim.time > t0


@pytest.mark.parametrize(
    "text, file, line, column, field",
    [
        ("World(\n  name: \"x\",\n  path: Circle(radius: ),\n)", "<string>", 3, None, None),
        ("bad radius", "<string>", None, None, "path.Circle.radius"),
    ],
)
def test_world_error_carries_its_parts(text, file, line, column, field, root):
    if text == "bad radius":
        text = (root / "worlds/si-circle.ron").read_text().replace("Circle(radius: 0.8)", "Circle(radius: -1.0)")
    with pytest.raises(platoon.WorldError) as e:
        platoon.load_world(text)
    err = e.value
    assert err.file == file
    assert err.line == line
    if line is not None:
        assert isinstance(err.column, int) and err.column >= 1
        assert str(err).startswith(f"{file}:{line}:{err.column}: ")
    else:
        assert err.column is None
    if field is not None:
        assert err.field is not None and err.field.startswith(field.split(".")[0]), err.field
        assert "radius" in err.field
        assert str(err) == f"{file}: {err.field}: {err.message}"
    assert err.message and err.message in str(err)


def test_world_error_for_a_missing_file():
    with pytest.raises(platoon.WorldError) as e:
        platoon.load_world("worlds/nope.ron")
    assert e.value.file == "worlds/nope.ron" and e.value.line is None and "cannot read" in e.value.message


@pytest.mark.parametrize("world", ["worlds/pool-circle.ron", "worlds/tank-breakdown.ron", "worlds/contact-crossing.ron"])
def test_worlds_pickle_and_copy(world, tmp_path, monkeypatch):
    w = platoon.load_world(world, seed=7).with_safety_filter()
    for back in [pickle.loads(pickle.dumps(w)), copy.deepcopy(w)]:
        assert back.to_ron() == w.to_ron()
        assert (back.seed, back.safety_filter, back.plant) == (7, True, w.plant)
        assert back.with_seed(8).to_ron() == w.with_seed(8).to_ron()
    # from another working directory: the relative vehicle files still resolve
    blob = pickle.dumps(w)
    monkeypatch.chdir(tmp_path)
    back = pickle.loads(blob)
    assert back.to_ron() == w.to_ron()


def test_a_tank_takes_body_velocity_commands_and_others_refuse_them():
    sim = platoon.Simulation("worlds/tank-lissajous3d.ron")
    z0 = sim.state()["positions"][0, 2]
    for _ in range(30):
        sim.set_commands([0], [[0.0, 0.0, 0.3, 0.0]], kind="body_velocity")
        sim.step()
    s = sim.state()
    # heave up at 0.3 m/s for 3 s: it rose, and its body heave is near the command
    assert s["positions"][0, 2] - z0 > 0.3
    assert s["body_velocity"][0, 0] == pytest.approx(0.0, abs=0.15)
    for w in ["worlds/pool-circle.ron", "worlds/si-circle.ron"]:
        with pytest.raises(platoon.CommandError, match="tank"):
            platoon.Simulation(w).set_commands([0], [[0.0, 0.0, 0.3, 0.0]], kind="body_velocity")
