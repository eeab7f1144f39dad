"""How fast the shipped rules evaluate: one impulse at a time, and 100,000 in one batch.

Figures are printed as times and as ratios against baselines measured in the same run, since
the machines are shared and noisy:
- one impulse: against a hand-written plain-Python function of one rule (a shoulder, a
  triangle on a circular angle and a minimum), the least any interpreter could do per rule;
  and the network's array evaluation (`evaluate_impulse`) against agent by agent;
- batch: against the same rule written directly in numpy over the same 100,000 impulses,
  and against the network evaluated agent by agent (each its own function, unchunked).

Run:  python benches/bench_dsl.py  [--repeat 7]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from nudge.dsl import compile_program, load_program
from nudge.rules import rules_dir


def best_of(repeat: int, fn, *args) -> float:
    """The fastest of `repeat` runs: the least disturbed by other work on the machine."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - start)
    return min(times)


def one_rule_python(f: dict) -> float:
    d = f["box_corner_distance"]
    near = max(0.0, min(1.0, (0.2 - d) / 0.12))
    a = (f["radial_angle"] + math.pi) % (2 * math.pi) - math.pi
    quarter = math.pi / 2
    outward = max(0.0, min(1.0, (a + quarter) / quarter, (quarter - a) / quarter))
    return min(near, outward)


def one_rule_numpy(b: dict) -> np.ndarray:
    near = np.clip((0.2 - b["box_corner_distance"]) / 0.12, 0.0, 1.0)
    a = np.mod(b["radial_angle"] + np.pi, 2 * np.pi) - np.pi
    outward = np.clip(np.minimum((a + np.pi / 2) / (np.pi / 2), (np.pi / 2 - a) / (np.pi / 2)),
                      0.0, 1.0)
    return np.minimum(near, outward)


def sample(program, n: int, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    out = {}
    for name, feature in program.features.items():
        if feature.categorical:
            out[name] = np.array(feature.values)[rng.integers(0, len(feature.values), n)]
        else:
            out[name] = rng.uniform(*feature.domain, n)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--batch", type=int, default=100_000)
    args = parser.parse_args()

    start = time.perf_counter()
    program = load_program([rules_dir()])
    loaded = time.perf_counter()
    network = compile_program(program)
    compiled = time.perf_counter()
    rules = sum(len(a.rules) for a in program.agents.values())
    print(f"shipped rules: {len(program.agents)} agents, {rules} rules, "
          f"{len(program.features)} features")
    print(f"load + check: {(loaded - start) * 1e3:.1f} ms; compile: "
          f"{(compiled - loaded) * 1e3:.1f} ms")

    batch = sample(program, args.batch)
    one = {k: (str(v[0]) if v.dtype.kind in "US" else float(v[0])) for k, v in batch.items()}
    calls = 2000

    def network_one():
        for _ in range(calls):
            network.evaluate_one(one)

    def baseline_one():
        for _ in range(calls):
            one_rule_python(one)

    t_one = best_of(args.repeat, network_one) / calls
    t_base_one = best_of(args.repeat, baseline_one) / calls
    print(f"one impulse, whole network: {t_one * 1e6:.1f} us "
          f"({1 / t_one:,.0f} impulses/s, {rules / t_one:,.0f} rule evaluations/s)")
    print(f"  baseline, one hand-written rule in Python: {t_base_one * 1e6:.2f} us; "
          f"network / baseline = {t_one / t_base_one:.1f} "
          f"(per rule: {t_one / rules / t_base_one:.2f})")

    def network_arrays():
        for _ in range(calls):
            network.evaluate_impulse(one)

    t_arrays = best_of(args.repeat, network_arrays) / calls
    print(f"  the same as arrays, every agent at once (`evaluate_impulse`): "
          f"{t_arrays * 1e6:.1f} us; arrays / agent by agent = {t_arrays / t_one:.2f} "
          f"(pays off from a few hundred agents: benches/bench_scale.py)")

    t_batch = best_of(args.repeat, network.evaluate, batch)
    t_base_batch = best_of(args.repeat, one_rule_numpy, batch)
    print(f"{args.batch:,} impulses in one batch, whole network: {t_batch * 1e3:.1f} ms "
          f"({args.batch / t_batch:,.0f} impulses/s)")
    print(f"  baseline, one hand-written rule in numpy: {t_base_batch * 1e3:.2f} ms; "
          f"network / baseline = {t_batch / t_base_batch:.1f} "
          f"(per rule: {t_batch / rules / t_base_batch:.2f})")
    print(f"batch speed-up over one-at-a-time: {t_one * args.batch / t_batch:.0f}x")

    def agent_by_agent(b):  # the network as separate programs: each agent its own function
        return {name: agent.evaluate(b) for name, agent in network.agents.items()}

    t_separate = best_of(args.repeat, agent_by_agent, batch)
    print(f"  the same batch agent by agent (no shared memberships, unchunked): "
          f"{t_separate * 1e3:.1f} ms; one program / agent by agent = "
          f"{t_batch / t_separate:.2f}")


if __name__ == "__main__":
    main()
