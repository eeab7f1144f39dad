"""The MuJoCo backend: the PUMA 560 and its operational-space controller as blackboard agents.

As in the paper (Voyles & Khosla 1994, section 4.2) the robot is a small network of its own:
four agents, each with its own blackboard client, each a periodic task of the scheduler, not
synchronised with one another. They exchange only blackboard values (frozen records or
fresh arrays that the writer never touches again):

| agent | period | reads | writes |
|---|---|---|---|
| `physics` | 1 ms | arm.torque, reference* | arm.state, ee.position, wrench |
| `velos` | 1 ms | arm.state, os.slow | os.velocity, ee.velocity |
| `osslow` | 10 ms | arm.state | os.slow |
| `osppos` | 1 ms | reference, arm.state, os.velocity, os.slow, wrench | arm.torque |

(* physics reads the reference only for the trace's `.reference`; its period is the timestep.)
`arm.state` is the joint state and the tool-tip pose in one record (`ArmState`): the three
agents that read it read it whole, so one write a step serves them.

Ties: `tasks()` lists physics, velos, osslow, osppos. All four have phase 0, so they are due
at the same instants and run in that order: the controller always sees the state the
physics has just produced, and the torque osppos writes at t is the one applied over
[t, t + 1 ms]. (osslow's instants are sums of 0.01 s, the others' sums of 0.001 s: they
differ in the last bits, so osslow mostly runs just before physics or just after osppos of
"its" millisecond, rarely between velos and osppos: the law takes J as quasi-static.) Velos
filters with the latest J osslow wrote, up to 10 ms old (quasi-static, as the paper says);
carttraj runs at its own phase, so osppos extrapolates the reference from
the time it was written to its own time with the reference's velocity and acceleration.

The agents live in `physics_agent.py` (physics) and `servo_agents.py` (velos, osslow,
osppos), the keys and records they exchange in `arm_board.py`; this module assembles them.

The arm starts on the path: the reference at t = 0 is solved by IK (orientation held), the
joints start at the reference velocity (J^-1 of the reference twist), and every agent primes
its output at construction, so the first physics step already has a proper torque.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from nudge.runtime.network import Network

from .arm_board import AXES
from .dynamics import MujocoDynamics
from .hand import Hand
from .model import HOME_Q, TOOL_ROTATION, load_model, path_to_world, reset_to, solve_ik
from .physics_agent import PhysicsAgent
from .sensor_faults import Fault
from .servo_agents import OsPPosAgent, OsSlowAgent, VelosAgent


class MujocoBackend:
    """The plant of `nudge sim --backend mujoco`: the four agents on the network's board."""

    name = "mujoco"

    def __init__(self, network: Network, operator: Hand, *, seed: int = 0,
                 noise: float = 0.0, faults: Sequence[Fault] = (), **gains):
        """noise [N] wrench noise std per axis; faults: injected into the published wrench
        (sim/sensor_faults.py); gains go to `OsPPosAgent` (and `OsPPos`)."""
        board = network.board
        self.m = load_model()
        self.d = mujoco.MjData(self.m)
        start = network.carttraj.traj.reference(0.0)
        self.start_q = solve_ik(self.m, path_to_world(start[0]), rot=TOOL_ROTATION, q0=HOME_Q)
        reset_to(self.m, self.d, self.start_q)
        self.d.qvel[:] = self._joint_velocity(start[1])
        self.osppos = OsPPosAgent(self.m, board, start, **gains)
        inertia = np.zeros((self.m.nv, self.m.nv))
        mujoco.mj_forward(self.m, self.d)
        mujoco.mj_fullM(self.m, self.d, inertia)
        self.osppos.joint.tune(np.diag(inertia).copy())  # joint-space damping, for the stop
        self.physics = PhysicsAgent(self.m, self.d, board, operator, start, seed=seed,
                                    noise=noise, faults=faults)
        self.sensor_spec, self.faults = self.physics.sensor_spec, self.physics.faults
        self.velos = VelosAgent(board)
        self.osslow = OsSlowAgent(self.m, board)
        # Prime, in data-flow order: state, slow terms, filter (at the raw twist), torque.
        self.physics.publish()
        self.osslow.tick(0.0)
        self.velos.tick(0.0)
        self.osppos.tick(0.0)

    def _joint_velocity(self, v_xz: np.ndarray) -> np.ndarray:
        """Joint velocities [rad/s] giving the tip the in-plane velocity v_xz [m/s]."""
        dyn = MujocoDynamics(self.m)
        jac = dyn.tool_jacobian(self.start_q)
        twist = np.zeros(6)
        twist[:3] = AXES @ v_xz
        return np.linalg.solve(jac, twist)

    def tasks(self) -> list:
        """Scheduling order, which decides same-instant ties: physics, velos, osslow, osppos."""
        return [self.physics, self.velos, self.osslow, self.osppos]

    @property
    def position(self) -> np.ndarray:
        return self.physics.position

    @property
    def reference(self) -> np.ndarray:
        return self.physics.reference

    @property
    def applied(self) -> np.ndarray:
        return np.array(self.physics.applied)
