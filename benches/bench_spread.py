"""How well the shipped rules read operators' gestures over a spread of cases.

For each gesture of the paper (pull out on the hypotenuse for a rectangle, collapse a corner
for a triangle, push corners in for a cross, lift the bottom for pick-and-place, push along a
side or pull out on opposite sides for width and height, pull out across the arms for
thickness), and of the shapes beyond it (diamond, ellipse), the bench replays a train of up
to six impulses on the kinematic backend, over
several path sizes, periods and operators (force, duration, aim and timing jittered by a
seeded random operator), and reports per gesture: how often the intended change happened,
how many impulses it took, and how often something else changed (a false reading).

Run:  python benches/bench_spread.py [--cases 4] [--seed 0]
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from nudge.sim.replay import run_script
from nudge.sim.script import Impulse, Script, Start

GEOMETRIES = [(0.30, 0.20), (0.20, 0.15), (0.36, 0.26), (0.16, 0.24)]
PERIODS = [6.0, 8.0, 12.0]


@dataclass(frozen=True)
class Gesture:
    name: str
    start: str
    points: Callable[[float, float, float], list[tuple[tuple[float, float], tuple[float, float]]]]
    expect: Callable[[dict], bool]  # judged on the run's summary
    within: float = 0.03


def _unit(x: float, z: float) -> np.ndarray:
    v = np.array([x, z], float)
    return v / np.linalg.norm(v)


def hyp_pulls(w, h, t):
    n = _unit(h, w)  # outward normal of the hypotenuse from (-w/2, h/2) to (w/2, -h/2)
    return [((w / 6, -h / 6), tuple(n)), ((-w / 6, h / 6), tuple(n))]


def collapse(w, h, t):
    d = _unit(w, -h)
    return [((-w / 2, h / 2), tuple(d)), ((w / 2, h / 2), tuple(_unit(-w, -h))),
            ((w / 2, -h / 2), tuple(-d))]


def corners_in(w, h, t):
    return [((-w / 2, -h / 2), tuple(_unit(w, h))), ((w / 2, -h / 2), tuple(_unit(-w, h))),
            ((-w / 2, h / 2), tuple(_unit(w, -h)))]


def lift_bottom(w, h, t):
    return [((0.0, -h / 2), (0.0, 1.0))]


def pick_to_rect(w, h, t):
    return [((-w / 2, -h / 2), tuple(_unit(-1, -1))), ((w / 2, -h / 2), tuple(_unit(1, -1)))]


def cross_to_rect(w, h, t):
    return [((w / 2, t / 2), tuple(_unit(1, 1))), ((-t / 2, h / 2), tuple(_unit(-1, 1))),
            ((-w / 2, -t / 2), tuple(_unit(-1, -1))), ((t / 2, -h / 2), tuple(_unit(1, -1)))]


def width_pulls(w, h, t):
    return [((-w / 2, 0.0), (-1.0, 0.0)), ((w / 2, 0.0), (1.0, 0.0))]


def height_pulls(w, h, t):
    return [((0.0, h / 2), (0.0, 1.0)), ((0.0, -h / 2), (0.0, -1.0))]


def width_push(w, h, t):
    return [((0.0, h / 2), (-1.0, 0.0))]  # along the motion on the top side (right to left)


def width_shrink(w, h, t):
    return [((0.0, h / 2), (1.0, 0.0))]  # against the motion on the top side


def height_push(w, h, t):
    return [((w / 2, 0.0), (0.0, 1.0))]  # along the motion on the right side (upward)


def thinner(w, h, t):
    return [(p, (-d[0], -d[1])) for p, d in thicker(w, h, t)]


def thicker(w, h, t):
    return [(((w + t) / 4, t / 2), (0.0, 1.0)), ((t / 2, (h + t) / 4), (1.0, 0.0)),
            ((-(w + t) / 4, t / 2), (0.0, 1.0)), ((-t / 2, (h + t) / 4), (-1.0, 0.0))]


def diamond_pulls(w, h, t):
    """Straight out at the middles of two adjacent sides, in turn."""
    return [((-w / 2, 0.0), (-1.0, 0.0)), ((0.0, h / 2), (0.0, 1.0))]


def diamond_to_rect(w, h, t):
    """Out at the middles of the diamond's sides, toward the box's corners."""
    return [((w / 4, h / 4), tuple(_unit(w, h))), ((-w / 4, -h / 4), tuple(_unit(-w, -h)))]


def round_corners(w, h, t):
    """Across the corners, at right angles to the direction from the centre."""
    return [((w / 2, h / 2), tuple(_unit(-h, w))), ((-w / 2, h / 2), tuple(_unit(-h, -w))),
            ((-w / 2, -h / 2), tuple(_unit(h, -w))), ((w / 2, -h / 2), tuple(_unit(h, w)))]


def ellipse_to_rect(w, h, t):
    r = 2 ** -0.5
    return [((r * w / 2, r * h / 2), tuple(_unit(w, h))),
            ((-r * w / 2, -r * h / 2), tuple(_unit(-w, -h)))]


def _shape_to(target):
    return lambda s: s["shapes"][:1] == [target] and not s["params"]


def _param(name, sign):
    return lambda s: (not s["shapes"] and bool(s["params"])
                      and all(p == name and d * sign > 0 for p, d in s["params"]))


GESTURES = [
    Gesture("triangle -> rectangle (pull out on hypotenuse)", "triangle", hyp_pulls,
            _shape_to("rectangle")),
    Gesture("rectangle -> triangle (along hypotenuse, collapse corner)", "rectangle", collapse,
            _shape_to("triangle"), within=0.04),
    Gesture("rectangle -> cross (push corners in)", "rectangle", corners_in, _shape_to("cross")),
    Gesture("rectangle -> pick (lift the bottom)", "rectangle", lift_bottom, _shape_to("pick")),
    Gesture("pick -> rectangle (pull out at bottom corners)", "pick", pick_to_rect,
            _shape_to("rectangle")),
    Gesture("cross -> rectangle (pull out at arm corners)", "cross", cross_to_rect,
            _shape_to("rectangle")),
    Gesture("width up (pull out on opposite sides)", "rectangle", width_pulls,
            _param("width", 1)),
    Gesture("height up (pull out on opposite sides)", "rectangle", height_pulls,
            _param("height", 1)),
    Gesture("width up (push along the top side)", "rectangle", width_push, _param("width", 1)),
    Gesture("width down (push against the motion on top)", "rectangle", width_shrink,
            _param("width", -1)),
    Gesture("height up (push along the right side)", "rectangle", height_push,
            _param("height", 1)),
    Gesture("thickness up (pull out across the arms)", "cross", thicker,
            _param("thickness", 1)),
    Gesture("thickness down (push in across the arms)", "cross", thinner,
            _param("thickness", -1)),
    # beyond the paper: shapes written in rule files alone (rules/diamond.nudge, ellipse.nudge)
    Gesture("rectangle -> diamond (pull out adjacent sides' middles)", "rectangle",
            diamond_pulls, _shape_to("diamond")),
    Gesture("diamond -> rectangle (pull out toward the box corners)", "diamond",
            diamond_to_rect, _shape_to("rectangle")),
    Gesture("rectangle -> ellipse (push across the corners)", "rectangle", round_corners,
            _shape_to("ellipse")),
    Gesture("ellipse -> rectangle (pull out toward the box corners)", "ellipse",
            ellipse_to_rect, _shape_to("rectangle")),
]


def script_for(gesture: Gesture, w: float, h: float, period: float, rng) -> Script:
    t = min(w, h) * 0.3
    targets = gesture.points(w, h, t)
    impulses, at = [], 1.0
    for k in range(6):
        point, direction = targets[k % len(targets)]
        angle = math.radians(rng.uniform(-15, 15))
        c, s = math.cos(angle), math.sin(angle)
        d = np.array([c * direction[0] - s * direction[1], s * direction[0] + c * direction[1]])
        force = tuple(float(v) for v in d * rng.uniform(10.0, 20.0))
        aim = tuple(float(p + rng.uniform(-0.005, 0.005)) for p in point)
        impulses.append(Impulse(force=force, duration=float(rng.uniform(0.2, 0.45)), near=aim,
                                after=at, within=gesture.within))
        at += period * float(rng.uniform(0.3, 0.7))
    return Script(start=Start(shape=gesture.start, width=w, height=h, thickness=t),
                  period=period, duration=at + 2 * period, seed=int(rng.integers(1 << 30)),
                  noise=0.3, impulses=tuple(impulses))


def summarise(result) -> dict:
    events = result.events
    shapes = [e["to"] for e in events.of_kind("shape")]
    params = [(e["name"], e["to"] - e["from"]) for e in events.of_kind("param")]
    first = next((e["t"] for e in events.events if e["kind"] in ("shape", "param")), None)
    used = sum(e["t"] <= first for e in events.of_kind("impulse")) if first else None
    return {"shapes": shapes, "params": params, "impulses": used}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=4, help="operators per gesture")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    start = time.perf_counter()
    print(f"{'gesture':<58} {'success':>8} {'impulses':>9} {'false':>6}")
    total_ok = total = 0
    for gesture in GESTURES:
        ok = false = 0
        needed = []
        for case in range(args.cases):
            w, h = GEOMETRIES[case % len(GEOMETRIES)]
            period = PERIODS[case % len(PERIODS)]
            summary = summarise(run_script(script_for(gesture, w, h, period, rng),
                                           backend="kinematic"))
            if gesture.expect(summary):
                ok += 1
                needed.append(summary["impulses"])
            elif summary["shapes"] or summary["params"]:
                false += 1
        total_ok += ok
        total += args.cases
        mean = f"{np.mean(needed):.1f}" if needed else "-"
        print(f"{gesture.name:<58} {ok:>4}/{args.cases:<3} {mean:>9} {false:>6}")
    print(f"overall {total_ok}/{total} ({100 * total_ok / total:.0f} %) in "
          f"{time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
