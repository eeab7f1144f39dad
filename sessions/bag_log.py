"""ROS 2 bags (SQLite or MCAP) as force/torque logs, through `rosbags` (the `bags` extra).

A bag holds the wrench as `geometry_msgs/msg/WrenchStamped` and the tool's pose as
`geometry_msgs/msg/PoseStamped` (or its position as `geometry_msgs/msg/PointStamped`), both in
the robot's world frame, the tool's own weight and inertia already taken out of the wrench
(see docs/engine.md). Each message's header stamp is its time. The log has one sample per
wrench message, the position interpolated at its time, and t counted from the first one.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nudge.runtime.plane import DEFAULT_FRAME, PlaneFrame

from .log_replay import ForceLog, LogError

WRENCH = "geometry_msgs/msg/WrenchStamped"
POSITIONS = ("geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/PointStamped")


def is_bag(path: Path) -> bool:
    """A ROS 2 bag: a folder with its metadata.yaml, or a single .mcap or .db3 file."""
    return (path.is_dir() and (path / "metadata.yaml").is_file()) or \
        path.suffix in (".mcap", ".db3")


def _reader():
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise LogError("reading a ROS 2 bag needs the `bags` extra: pip install "
                       "'nudge-cobot[bags]' (it installs rosbags)") from None
    return AnyReader, get_typestore(Stores.ROS2_HUMBLE)


def _topic(connections, types: tuple[str, ...], asked: str | None, what: str, path) -> str:
    topics = {c.topic: c.msgtype for c in connections}
    if asked is not None:
        if asked not in topics:
            raise LogError(f"{path}: no topic {asked!r}; it has: "
                           + ", ".join(f"{t} ({m})" for t, m in sorted(topics.items())))
        if topics[asked] not in types:
            raise LogError(f"{path}: topic {asked!r} is {topics[asked]}, not "
                           + " or ".join(types))
        return asked
    found = sorted(t for t, m in topics.items() if m in types)
    if len(found) != 1:
        raise LogError(f"{path}: {'no' if not found else 'more than one'} {what} topic "
                       f"({' or '.join(types)}){': ' + ', '.join(found) if found else ''}; "
                       f"name it with --{what}-topic")
    return found[0]


def read_bag(path: Path | str, *, wrench_topic: str | None = None,
             pose_topic: str | None = None, frame: PlaneFrame = DEFAULT_FRAME) -> ForceLog:
    """The bag's wrench and pose topics as a log in path coordinates (topics found by their
    message type when not named)."""
    path = Path(path)
    any_reader, typestore = _reader()
    paths = [path]
    try:
        with any_reader(paths, default_typestore=typestore) as reader:
            wrench = _topic(reader.connections, (WRENCH,), wrench_topic, "wrench", path)
            pose = _topic(reader.connections, POSITIONS, pose_topic, "pose", path)
            forces, points = [], []
            chosen = [c for c in reader.connections if c.topic in (wrench, pose)]
            for connection, _, raw in reader.messages(connections=chosen):
                message = reader.deserialize(raw, connection.msgtype)
                stamp = message.header.stamp.sec + message.header.stamp.nanosec * 1e-9
                if connection.topic == wrench:
                    f = message.wrench.force
                    forces.append((stamp, f.x, f.y, f.z))
                else:
                    p = message.pose.position if hasattr(message, "pose") else message.point
                    points.append((stamp, p.x, p.y, p.z))
    except LogError:
        raise
    except Exception as error:  # noqa: BLE001 - rosbags' own errors, named for the user
        raise LogError(f"{path}: not a readable ROS 2 bag: {type(error).__name__}: {error}") \
            from None
    if len(forces) < 2 or len(points) < 2:
        raise LogError(f"{path}: needs at least two messages on {wrench} and on {pose}, has "
                       f"{len(forces)} and {len(points)}")
    f, p = np.array(sorted(forces)), np.array(sorted(points))
    t = f[:, 0]
    if np.any(np.diff(t) <= 0):
        raise LogError(f"{path}: {wrench}: two messages share a stamp or go back")
    start = t[0]
    world = np.column_stack([np.interp(t, p[:, 0], p[:, k]) for k in (1, 2, 3)])
    position = np.array([frame.point_to_plane(tuple(w)) for w in world])
    force = np.array([frame.vector_to_plane(tuple(v)) for v in f[:, 1:]])
    velocity = np.gradient(position, t, axis=0)
    return ForceLog(str(path), t - start, position, velocity, force)
