"""Drive nudge's engine from your own 1 kHz loop: here a stand-in robot and sensor.

The "robot" follows the reference exactly and the "sensor" reads two pulls straight out on
the triangle's hypotenuse (the paper's Figure 6 gestures). Replace both with your arm's
servo and its force/torque sensor (tool gravity and inertia taken out), in world coordinates.
"""

import math

from nudge.runtime.engine import Engine
from nudge.runtime.plane import PlaneFrame

frame = PlaneFrame(origin=(0.5, 0.0, 0.65), x_axis=(0.0, 1.0, 0.0), z_axis=(0.0, 0.0, 1.0))
engine = Engine(start="triangle", period=8.0, frame=frame)
pulls = [frame.point_to_world(p) for p in [(0.05, -0.033), (-0.05, 0.033)]]  # where to pull
pull_force = frame.vector_to_world((9.0, 13.0))  # [N] out of the hypotenuse
position, velocity = frame.point_to_world((0.0, 0.0)), (0.0, 0.0, 0.0)
pulling_since, t = None, 0.0
step = engine.step(0.0, position=position, velocity=velocity, force=(0.0, 0.0, 0.0))
for k in range(1, 14_000):  # 14 s at 1 kHz
    t = k / 1000.0
    position, velocity = step.reference.position, step.reference.velocity  # a perfect servo
    if pulling_since is None and pulls and t > 2.0 and math.dist(position, pulls[0]) < 0.003:
        pulling_since = t
        pulls.pop(0)
    force = (0.0, 0.0, 0.0)
    if pulling_since is not None:
        u = (t - pulling_since) / 0.2  # a 0.2 s half-sine pull
        force = tuple(math.sin(math.pi * u) * f for f in pull_force) if u < 1 else force
        pulling_since = None if u >= 1 else pulling_since
    step = engine.step(t, position=position, velocity=velocity, force=force)
    for event in step.events:
        if event["kind"] in ("impulse", "shape"):
            print(f"{event['t']:6.2f} s  {event['kind']}: "
                  f"{event.get('to', event.get('magnitude'))}")
print(f"after {t:.0f} s: {engine.shape} {engine.params}")
