"""What moving shapes into rule files costs: per-impulse features and loading the rules.

Both figures are ratios against a baseline measured in the same run, since the machines
are shared and noisy:
- features: the whole per-impulse feature computation (`compute_features`, the generic
  contract plus the rule files' computed features, on the new `Path`) against the old
  hard-coded Python that named the rectangle's and the triangle's corners, on the old `Path`
  (both kept in tests/reference/), on the same random impulses over the four paper
  families, fifty on each random path; the target is at most 1.2x;
- loading: `load_program` on the shipped rules (families, geometry checks and all) in a
  fresh interpreter, against the rule files and the language as they were before families
  (taken from git, when the repository is there); the target is under 0.3 s.

Run:  python benches/bench_preprocessing.py  [--impulses 2000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from reference import legacy_features  # noqa: E402

from nudge.runtime.features import compute_features  # noqa: E402
from nudge.runtime.paths import Path as TracePath  # noqa: E402

FAMILIES = ("rectangle", "triangle", "cross", "pick")
OLD_RULES = "b595721"  # the last commit with families in Python
LOAD = ("import time, sys; from nudge.dsl import load_program; t = time.perf_counter(); "
        "load_program([sys.argv[1]]); print(time.perf_counter() - t)")


def best_of(repeat: int, fn) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def impulses(n: int, per_path: int = 50, seed: int = 0):
    """Random impulses on random paths, `per_path` on each (in a run the path changes far
    less often than impulses come), with the old `Path` through the same corners."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        if i % per_path == 0:
            family = FAMILIES[(i // per_path) % len(FAMILIES)]
            params = {"width": rng.uniform(0.10, 0.40), "height": rng.uniform(0.08, 0.30),
                      "thickness": rng.uniform(0.02, 0.15)}
            path = TracePath.from_family(family, params, center=rng.uniform(-0.02, 0.02, 2))
            old_path = legacy_features.legacy_path(path)
        point = path.point_at(rng.uniform(0, path.length)) + rng.normal(0, 0.01, 2)
        angle = rng.uniform(-np.pi, np.pi)
        force = rng.uniform(3, 40) * np.array([np.cos(angle), np.sin(angle)])
        out.append((point, force, path.tangent_at_point(point), path, old_path))
    return out


def package_tree(target: Path, commit: str | None) -> Path:
    """`nudge.dsl` and `nudge.rules` laid out as importable packages under `target`, from
    the working tree or from a commit, so that both loads run the same way."""
    src = target / "src"
    src.mkdir(parents=True)
    if commit is None:
        for name in ("nudge_dsl", "rules"):
            shutil.copytree(ROOT / name, src / name,
                            ignore=shutil.ignore_patterns("__pycache__"))
    else:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit, "nudge_dsl",
                                  "rules"], check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(src)], input=archive, check=True)
    package = target / "pkg" / "nudge"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "dsl").symlink_to(src / "nudge_dsl")
    (package / "rules").symlink_to(src / "rules")
    return target


def load_seconds(tree: Path, repeat: int) -> float:
    """Best `load_program` of a tree's rules in a fresh interpreter (imports not counted)."""
    site = [p for p in sys.path if p.endswith("site-packages")]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tree / "pkg"), *site])}
    runs = [float(subprocess.run([sys.executable, "-S", "-c", LOAD, str(tree / "src" / "rules")],
                                 check=True, capture_output=True, text=True, env=env,
                                 cwd=tree).stdout)
            for _ in range(repeat)]
    return min(runs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--impulses", type=int, default=2000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    cases = impulses(args.impulses)
    kw = {"duration": 0.3, "t_start": 1.0, "previous": None}

    def new():
        for point, force, direction, path, _ in cases:
            compute_features(point, force, direction, path, **kw)

    def old():
        for point, force, direction, _, old_path in cases:
            legacy_features.compute_features(point, force, direction, old_path, **kw)

    new()  # warm the caches both will use (drawn families, compiled definitions)
    old()
    t_new, t_old = best_of(args.repeat, new), best_of(args.repeat, old)
    n = len(cases)
    print(f"features per impulse: {t_new / n * 1e6:.1f} us (rule files), "
          f"{t_old / n * 1e6:.1f} us (old Python): {t_new / t_old:.2f}x (target <= 1.2x)")
    with tempfile.TemporaryDirectory() as tmp:
        t_load = load_seconds(package_tree(Path(tmp) / "now", None), args.repeat)
        line = f"load the shipped rules: {t_load * 1e3:.0f} ms (target < 300 ms)"
        try:
            before = package_tree(Path(tmp) / "before", OLD_RULES)
        except (subprocess.CalledProcessError, FileNotFoundError):
            before = None  # not a git checkout: no "before" to compare with
        if before is not None:
            t_before = load_seconds(before, args.repeat)
            line += (f"; {t_load / t_before:.2f}x the rules and checker before families "
                     f"({t_before * 1e3:.0f} ms)")
    print(line)


if __name__ == "__main__":
    main()
