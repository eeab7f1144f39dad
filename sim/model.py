"""The PUMA 560 model: where it is, its named parts, its home pose and the path plane.

Everything else in `nudge.sim` takes names and numbers from here, so that the MJCF, the
controller and the sensing agree on one tool, one operational point and one plane.

World frame: z up, the robot base on the floor at the origin, the robot faces +x. The
operator stands in front of the robot (at +x) looking back at it, so the operator's right is
world +y. The project's trajectories lie in the vertical plane x = PATH_ORIGIN[0] between
them; path coordinates are (x, z) in metres from PATH_ORIGIN, x to the operator's right
(world +y) and z up (world +z).

The plane and the tool orientation (tool pointing straight down, held constant) were picked by
a grid search over plane distance, centre height and tool pitch, maximising the worst minimum
singular value of the tool-tip Jacobian over a 0.40 m x 0.30 m box (see docs/robot.md).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from nudge.runtime.plane import DEFAULT_FRAME

MODEL_PATH: Path = Path(__file__).resolve().parent / "assets" / "puma560" / "puma560.xml"

JOINT_NAMES: tuple[str, ...] = ("j1", "j2", "j3", "j4", "j5", "j6")
TOOL_BODY = "tool"
SENSOR_SITE = "ft_site"  # wrist F/T sensor, on the flange face, frame of the tool body
TOOL_TIP_SITE = "tool_tip"  # the operational point
FORCE_SENSOR = "wrist_force"
TORQUE_SENSOR = "wrist_torque"

# Path plane: origin [m] in world, in-plane axes and normal (unit vectors, world frame); the
# runtime's default frame (nudge.runtime.plane), which an embedding may replace.
PATH_ORIGIN = np.array(DEFAULT_FRAME.origin)
PATH_X_AXIS = np.array(DEFAULT_FRAME.x_axis)  # operator's right
PATH_Z_AXIS = np.array(DEFAULT_FRAME.z_axis)  # up
PATH_NORMAL = np.cross(PATH_X_AXIS, PATH_Z_AXIS)  # world +x, from robot towards operator
PATH_BOX = (0.40, 0.30)  # biggest path bounding box, width x height [m], centred on origin

# Tool orientation held constant on the path: tool z axis straight down (columns = tool axes
# in world). The roll about the tool axis is free; this one gives q4 = 0 at home.
TOOL_ROTATION = np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])

# Home pose [rad]: tool tip at PATH_ORIGIN with TOOL_ROTATION, elbow up, the shoulder offset
# on the -y side (joint 1's window, 20..340 deg, leaves no other way to face +x), wrist
# flipped away from q5 = 0 (wrist singularity). Solved by `solve_ik`, rounded to 1e-5 deg.
HOME_Q_DEG = np.array([197.46962, 250.96113, -17.46001, 0.0, -53.50112, -162.53038])
HOME_Q = np.radians(HOME_Q_DEG)


def load_model(path: Path | str = MODEL_PATH) -> mujoco.MjModel:
    """Load the MJCF; the default is the packaged PUMA 560."""
    return mujoco.MjModel.from_xml_path(str(path))


def site_id(m: mujoco.MjModel, name: str) -> int:
    """Site id by name, with an error that lists the valid names."""
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)
    if i < 0:
        names = [m.site(k).name for k in range(m.nsite)]
        raise KeyError(f"no site {name!r}; valid sites: {names}")
    return i


def body_id(m: mujoco.MjModel, name: str) -> int:
    """Body id by name, with an error that lists the valid names."""
    i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
    if i < 0:
        names = [m.body(k).name for k in range(m.nbody)]
        raise KeyError(f"no body {name!r}; valid bodies: {names}")
    return i


def torque_limits(m: mujoco.MjModel) -> np.ndarray:
    """Joint torque limits [N m], shape (nv, 2): the joints' `actuatorfrcrange`, one source."""
    return m.jnt_actfrcrange.copy()


def path_to_world(p_xz: np.ndarray) -> np.ndarray:
    """Path coordinates (x right, z up) [m], shape (2,) or (n, 2) -> world points [m]."""
    p = np.asarray(p_xz, dtype=float)
    return PATH_ORIGIN + p[..., :1] * PATH_X_AXIS + p[..., 1:2] * PATH_Z_AXIS


def world_to_path(xyz: np.ndarray) -> np.ndarray:
    """World points [m], shape (3,) or (n, 3) -> path coordinates (x, z) [m] (projection)."""
    r = np.asarray(xyz, dtype=float) - PATH_ORIGIN
    return np.stack([r @ PATH_X_AXIS, r @ PATH_Z_AXIS], axis=-1)


def world_to_path_vector(v: np.ndarray) -> np.ndarray:
    """A free vector in world (force, velocity), shape (3,) or (n, 3) -> in-plane (x, z)."""
    v = np.asarray(v, dtype=float)
    return np.stack([v @ PATH_X_AXIS, v @ PATH_Z_AXIS], axis=-1)


class OrientationError:
    """Rotation vector (axis * angle) [rad], world frame, taking rot_des to rot.

    A callable with its quaternion buffers allocated once, for the 1 kHz servo; `out`, if
    given, is the (3,) array (a view, say) it writes its answer into."""

    def __init__(self, out: np.ndarray | None = None) -> None:
        self._q = np.empty(4)
        self._qd = np.empty(4)
        self._qe = np.empty(4)
        self.out = np.empty(3) if out is None else out
        self._last_des = None  # a read-only rot_des whose quaternion is in _qd

    def __call__(self, rot: np.ndarray, rot_des: np.ndarray) -> np.ndarray:
        mujoco.mju_mat2Quat(self._q, rot.reshape(9))
        if rot_des is not self._last_des:  # the held orientation rarely changes: keep its quat
            mujoco.mju_mat2Quat(self._qd, rot_des.reshape(9))
            mujoco.mju_negQuat(self._qd, self._qd)
            self._last_des = rot_des if not rot_des.flags.writeable else None
        mujoco.mju_mulQuat(self._qe, self._q, self._qd)  # world-frame rotation rot_des -> rot
        mujoco.mju_quat2Vel(self.out, self._qe, 1.0)
        return self.out


def orientation_error(rot: np.ndarray, rot_des: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle) [rad], world frame, taking rot_des to rot (a new array)."""
    err = OrientationError()
    return err(np.ascontiguousarray(rot, dtype=float), np.ascontiguousarray(rot_des, dtype=float))


def solve_ik(
    m: mujoco.MjModel,
    pos: np.ndarray,
    *,
    rot: np.ndarray = TOOL_ROTATION,
    q0: np.ndarray = HOME_Q,
    site: str = TOOL_TIP_SITE,
    tol: float = 1e-10,
    max_iter: int = 200,
) -> np.ndarray:
    """Joint angles [rad] putting `site` at `pos` [m] with orientation `rot`, from `q0`.

    Damped least squares on the 6-D pose error; used to start the arm on a path and for the
    conditioning check, not in the control loop. Raises ValueError if it does not converge.
    """
    d = mujoco.MjData(m)
    sid = site_id(m, site)
    q = np.array(q0, dtype=float)
    jac = np.empty((6, m.nv))
    err = np.empty(6)
    for _ in range(max_iter):
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        err[:3] = d.site_xpos[sid] - pos
        err[3:] = orientation_error(d.site_xmat[sid].reshape(3, 3), rot)
        if np.linalg.norm(err) < tol:
            return q
        mujoco.mj_jacSite(m, d, jac[:3], jac[3:], sid)
        q -= jac.T @ np.linalg.solve(jac @ jac.T + 1e-8 * np.eye(6), err)
    raise ValueError(f"IK did not converge for {pos} (residual {np.linalg.norm(err):.2e})")


def reset_to(m: mujoco.MjModel, d: mujoco.MjData, q: np.ndarray = HOME_Q) -> None:
    """Put the arm at rest at q [rad], no applied forces, and recompute the derived state."""
    mujoco.mj_resetData(m, d)
    d.qpos[:] = q
    mujoco.mj_forward(m, d)
