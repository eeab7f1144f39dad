"""Blackboard key names shared by the generic machinery (never a shape or parameter name).

Keeping them in one place is what lets every agent stay ignorant of every other: an agent
knows the names of the values it needs, not who writes them.
"""

IMPULSE = "impulse"  # the latest detected impulse (an ImpulseRecord), from preprocessing
TOKEN = "vote.token"  # the name of the shape agent holding the arbitration token
LEASE = "vote.lease"  # the token holder's name, rewritten every tick it runs: its write time
# is the holder's lease, so a holder that is removed, faulted or silent loses the token
SHAPE = "shape"  # the family the token holder votes for: what carttraj draws
RUNNER_UP = "vote.runner_up"  # RunnerUp record: the best contender above its threshold
RUNNER_UP_CONFIDENCE = "runner_up"  # its confidence alone, as a virtual sensor (0 when none)
REQUEST = "request."  # request.<agent>: cumulative parameter changes asked for by an agent
PARAM = "param."  # param.<name>: the parameter values carttraj is drawing
PATH = "path"  # the current Path (geometry) for preprocessing's queries
USES = "path.uses"  # the parameters the current family is drawn from (a tuple of names)
REFERENCE = "reference"  # (position, velocity, acceleration) from carttraj [m, m/s, m/s^2]
EE_POSITION = "ee.position"  # measured end effector position in path coordinates [m]
EE_VELOCITY = "ee.velocity"  # its filtered velocity [m/s]
HALT = "plant.halt"  # True while the plant is in a protective stop: carttraj's reference waits
WRENCH = "wrench"  # external force on the tool in path coordinates (fx, fz) [N]
CONFIDENCE = "confidence."  # confidence.<agent>: every perception agent's confidence


def confidence(agent: str) -> str:
    return CONFIDENCE + agent


def request(agent: str) -> str:
    return REQUEST + agent


def param(name: str) -> str:
    return PARAM + name
