"""The tool's own weight and inertia, taken out of a wrist force reading, with Pinocchio.

A wrist force/torque sensor between the flange and the tool reads what the flange exerts on
the tool: the tool's weight, the force it takes to accelerate it, and the operator's push.
Newton on the tool alone leaves the push:

    F_ext = m (a_c - g) - R f        a_c: the tool's centre of mass acceleration (world)

with f the sensor's reading in its own frame and R that frame's orientation. sim/wrist.py
does this with MuJoCo's accelerations for the simulated arm; `ToolLoad` does it with
Pinocchio from the arm's model and the joint state a real controller has (q, qd and qdd,
the last one filtered from the encoders or from the commanded torques), so that a real arm
needs no MuJoCo. The tool's mass and centre of mass come from the model file's `<inertial>`
of the tool body, read as plain XML.
"""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
import pinocchio as pin

from .dynamics import PinocchioDynamics
from .model import MODEL_PATH, SENSOR_SITE, TOOL_BODY

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def tool_inertial(path: Path | str = MODEL_PATH, body: str = TOOL_BODY
                  ) -> tuple[float, np.ndarray]:
    """(mass [kg], centre of mass [m] in the body's frame) from the MJCF's `<inertial>`."""
    root = ElementTree.parse(path).getroot()
    for element in root.iter("body"):
        if element.get("name") == body:
            inertial = element.find("inertial")
            if inertial is None:
                raise KeyError(f"{path}: body {body!r} has no <inertial>")
            com = np.array([float(v) for v in inertial.get("pos", "0 0 0").split()])
            return float(inertial.get("mass")), com
    raise KeyError(f"{path}: no body named {body!r}")


class ToolLoad:
    """`external_force(q, qd, qdd, reading)`: the push on the tool [N], world frame."""

    def __init__(self, dynamics: PinocchioDynamics | None = None, *,
                 path: Path | str = MODEL_PATH, body: str = TOOL_BODY,
                 sensor: str = SENSOR_SITE) -> None:
        self.dynamics = dynamics or PinocchioDynamics(path)
        model = self.dynamics.model
        for name in (body, sensor):
            if not model.existFrame(name):
                raise KeyError(f"no frame {name!r} in the model")
        self.body_frame, self.sensor_frame = model.getFrameId(body), model.getFrameId(sensor)
        self.mass, self.com = tool_inertial(path, body)
        self.gravity = np.array(model.gravity.linear)

    def external_force(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray,
                       reading: np.ndarray) -> np.ndarray:
        """q [rad], qd [rad/s], qdd [rad/s^2]; reading: the sensor's force [N] in its own
        frame (the flange on the tool)."""
        model, data = self.dynamics.model, self.dynamics.data
        pin.forwardKinematics(model, data, q, qd, qdd)
        pin.updateFramePlacements(model, data)
        body = data.oMf[self.body_frame]
        lever = body.rotation @ self.com  # body origin to centre of mass, world
        a_origin = pin.getFrameClassicalAcceleration(model, data, self.body_frame, _LWA)
        omega = pin.getFrameVelocity(model, data, self.body_frame, _LWA).angular
        a_com = (a_origin.linear + np.cross(a_origin.angular, lever)
                 + np.cross(omega, np.cross(omega, lever)))
        sensor_to_world = data.oMf[self.sensor_frame].rotation
        return self.mass * (a_com - self.gravity) - sensor_to_world @ np.asarray(reading)
