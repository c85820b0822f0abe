"""Issue 20 (hostile input, second round): the Python front's findings."""

import os
import pytest

import platoon


@pytest.mark.parametrize(
    "world, kind, row, field",
    [
        ("worlds/tank-breakdown.ron", "surge_yaw_rate", [0.1, 1e308], "yaw_rate"),
        ("worlds/pool-circle.ron", "surge_yaw_rate", [1e308, 0.0], "surge"),
        ("worlds/pool-circle.ron", "wrench", [0.0, 1e308], "tau2"),
        ("worlds/si-circle.ron", "velocity", [1e308, 0.0], "velocity[0]"),
    ],
)
def test_huge_commands_are_refused_naming_robot_and_field(world, kind, row, field):
    sim = platoon.Simulation(world)
    with pytest.raises(platoon.CommandError) as e:
        sim.set_commands([1], [row], kind=kind)
    msg = str(e.value)
    assert f"robot 1: {field} = 1e308" in msg, msg
    # the next step is fine: the command was not taken
    sim.step()


def test_duplicated_robot_ids_are_refused():
    sim = platoon.Simulation("worlds/si-circle.ron")
    with pytest.raises(platoon.CommandError, match="robot 0 is given twice"):
        sim.set_commands([0, 0], [[0.1, 0.0], [0.2, 0.0]])


def test_write_failures_are_os_errors_naming_the_path(tmp_path):
    r = platoon.run("worlds/si-circle.ron")
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(platoon.OutputError) as e:
        r.write(str(fifo))
    assert isinstance(e.value, OSError)
    assert e.value.filename == str(fifo)
    assert "exists and is a FIFO" in str(e.value) and "--out" not in str(e.value)
    assert fifo.is_fifo()
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep")
    with pytest.raises(OSError, match="notes.txt"):
        r.write(str(foreign))
    assert (foreign / "notes.txt").read_text() == "keep"


def test_load_world_refuses_devices_and_fifos(tmp_path):
    fifo = tmp_path / "w.ron"
    os.mkfifo(fifo)
    for p in ["/dev/zero", str(fifo)]:
        with pytest.raises(platoon.WorldError, match="not a regular file"):
            platoon.load_world(p)


def test_the_input_limit_can_be_raised(tmp_path):
    big = tmp_path / "big.ron"
    big.write_bytes(b" " * (3 << 20))
    platoon.set_max_input_mb(2)
    try:
        with pytest.raises(platoon.WorldError, match="over the input limit of 2 MiB"):
            platoon.load_world(str(big))
    finally:
        platoon.set_max_input_mb(1024)
