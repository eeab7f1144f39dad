"""`nudge replay` of ROS 2 bags (the `bags` extra, rosbags), SQLite and MCAP storage."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from nudge.cli import main
from nudge.runtime.plane import DEFAULT_FRAME

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def decisions(folder: Path, offset: float = 0.0) -> list[tuple]:
    """(kind, from, to) of every shape and parameter change, and when (plus `offset` [s])."""
    events = [json.loads(line) for line in (folder / "events.jsonl").open()]
    return [(e["kind"], e.get("from"), e.get("to"), e["t"] + offset)
            for e in events if e["kind"] in ("shape", "param")]


def same(a: list[tuple], b: list[tuple]) -> bool:
    """The same changes, each within one perception period (1/30 s) of the other: a bag's
    clock starts at its first message, so the agents tick at other instants of the pushes."""
    return len(a) == len(b) and all(x[:3] == y[:3] and abs(x[3] - y[3]) < 1 / 30
                                    for x, y in zip(a, b, strict=True))


def write_bag(rosbags, trace: Path, bag: Path, storage: str) -> None:
    """The trace of a run as a robot would record it: WrenchStamped and PoseStamped topics,
    world frame, stamped in nanoseconds from an arbitrary epoch."""
    rosbag2, typesys = rosbags
    store = typesys.get_typestore(typesys.Stores.ROS2_HUMBLE)
    types = store.types
    plugin = getattr(rosbag2.StoragePlugin, storage)
    epoch = 1_700_000_000
    with rosbag2.Writer(bag, version=9, storage_plugin=plugin) as writer:
        wrench = writer.add_connection("/ft/wrench", "geometry_msgs/msg/WrenchStamped",
                                       typestore=store)
        pose = writer.add_connection("/tool/pose", "geometry_msgs/msg/PoseStamped",
                                     typestore=store)
        for row in csv.DictReader(trace.open()):
            t = float(row["t"])
            sec, nanosec = epoch + int(t), round((t % 1.0) * 1e9) % 1_000_000_000
            stamp = types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)
            header = types["std_msgs/msg/Header"](stamp=stamp, frame_id="base")
            vector = types["geometry_msgs/msg/Vector3"]
            force = DEFAULT_FRAME.vector_to_world((float(row["fx"] or 0), float(row["fz"] or 0)))
            point = DEFAULT_FRAME.point_to_world((float(row["x"]), float(row["z"])))
            time_ns = sec * 1_000_000_000 + nanosec
            message = types["geometry_msgs/msg/WrenchStamped"](
                header=header, wrench=types["geometry_msgs/msg/Wrench"](
                    force=vector(x=force[0], y=force[1], z=force[2]),
                    torque=vector(x=0.0, y=0.0, z=0.0)))
            writer.write(wrench, time_ns, store.serialize_cdr(message, wrench.msgtype))
            message = types["geometry_msgs/msg/PoseStamped"](
                header=header, pose=types["geometry_msgs/msg/Pose"](
                    position=types["geometry_msgs/msg/Point"](x=point[0], y=point[1],
                                                              z=point[2]),
                    orientation=types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0,
                                                                      w=1.0)))
            writer.write(pose, time_ns, store.serialize_cdr(message, pose.msgtype))


@pytest.mark.parametrize("storage", ["SQLITE3", "MCAP"])
def test_a_bag_of_a_run_replays_to_its_decisions(tmp_path, storage, rosbags):
    run = tmp_path / "run"
    assert main(["sim", str(EXAMPLES / "figure6.yaml"), "--backend", "kinematic", "--out",
                 str(run), "--no-plot"]) == 0
    bag = tmp_path / "bag"
    write_bag(rosbags, run / "trace.csv", bag, storage)
    again = tmp_path / "again"
    assert main(["replay", str(bag), "--start", "triangle", "--param", "width=0.3",
                 "--param", "height=0.2", "--out", str(again), "--no-plot"]) == 0
    # a bag's time starts at its first message: the trace's first row
    first = float(next(csv.DictReader((run / "trace.csv").open()))["t"])
    assert decisions(run) and same(decisions(again, first), decisions(run))


def test_a_bag_without_the_topics_is_refused_with_what_it_has(tmp_path, capsys, rosbags):
    run = tmp_path / "run"
    assert main(["sim", str(EXAMPLES / "width.yaml"), "--backend", "kinematic", "--out",
                 str(run), "--no-plot"]) == 0
    bag = tmp_path / "bag"
    write_bag(rosbags, run / "trace.csv", bag, "SQLITE3")
    assert main(["replay", str(bag), "--start", "rectangle", "--wrench-topic", "/nope"]) == 1
    err = capsys.readouterr().err
    assert "no topic '/nope'" in err and "/ft/wrench (geometry_msgs/msg/WrenchStamped)" in err
    assert main(["replay", str(bag), "--start", "rectangle", "--wrench-topic",
                 "/tool/pose"]) == 1
    assert "is geometry_msgs/msg/PoseStamped, not" in capsys.readouterr().err
