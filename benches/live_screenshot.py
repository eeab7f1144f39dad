"""Make docs/live.png: the `nudge live` view of the Figure 6 session, as a person sees it.

The Figure 6 script (examples/figure6.yaml) runs on the MuJoCo backend with the live scene
of `nudge live` (`nudge.sim.live_scene`) and the task camera, and the frame at `--at`
seconds is rendered offscreen at 1280 x 800 by MuJoCo's renderer: the arm, the reference
path, the tool's trail, the numbered impulse arrows and the overlay, as in the viewer.

Run:  python benches/live_screenshot.py [--at 5.4] [--out docs/live.png]
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported: no display needed

import argparse  # noqa: E402
from pathlib import Path  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import mujoco  # noqa: E402

from nudge.live_cmd import HELP_LINE, build  # noqa: E402
from nudge.sessions.script import load_script  # noqa: E402
from nudge.sim.live_scene import LiveScene, OffscreenView, set_camera  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--at", type=float, default=5.4, help="[s] the moment to show")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "live.png")
    args = parser.parse_args()
    script = load_script(Path("examples") / "figure6.yaml") if Path("examples").is_dir() \
        else load_script(ROOT / "examples" / "figure6.yaml")  # the name the overlay shows
    network, backend, events, _ = build(script, base=ROOT / "examples", seed=script.seed,
                                        rules=None, noise=script.noise)
    live = LiveScene(network, backend, events, title=script.source, help_text=HELP_LINE)
    t = 0.0
    while t < args.at:
        t = min(t + 1.0 / 60.0, args.at)
        network.run_until(t)
        live.update(t)
    view = OffscreenView(backend.m, width=1280, height=800)
    camera = mujoco.MjvCamera()
    set_camera(camera, "task", backend.m)
    plt.imsave(args.out, view.render(backend.d, camera, live))
    view.close()
    print(f"wrote {args.out} ({len(events.of_kind('impulse'))} impulses, "
          f"shape {network.value('shape')} at {t:.1f} s)")


if __name__ == "__main__":
    main()
