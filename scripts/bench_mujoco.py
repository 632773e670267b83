#!/usr/bin/env python3
"""Python baseline for `hrigym bench`: MuJoCo's own Python bindings on the same compiled model.

Loads the MJB file the Rust side wrote (the composed hrigym scene), resets it to the same keyframe
and times either `mj_step` loops or `mujoco.Renderer` frames. Prints one JSON object.
"""
import argparse
import json
import os
import statistics
import sys
import time


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--model", required=True, help="MJB file written by hrigym")
    p.add_argument("--mode", choices=["physics", "render"], required=True)
    p.add_argument("--steps", type=int, default=5000, help="steps (physics) or frames (render) per repeat")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--keyframe", default="arm/home")
    p.add_argument("--camera", default="front")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    a = p.parse_args()
    if a.mode == "render":
        os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco  # noqa: E402  (MUJOCO_GL must be set first)

    m = mujoco.MjModel.from_binary_path(a.model)
    d = mujoco.MjData(m)
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, a.keyframe)
    if key >= 0:
        mujoco.mj_resetDataKeyframe(m, d, key)
    mujoco.mj_forward(m, d)
    rates = []
    if a.mode == "physics":
        for _ in range(200):
            mujoco.mj_step(m, d)
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            for _ in range(a.steps):
                mujoco.mj_step(m, d)
            rates.append(a.steps / (time.perf_counter() - t0))
    else:
        r = mujoco.Renderer(m, a.height, a.width)
        r.update_scene(d, camera=a.camera)
        r.render()
        for _ in range(a.repeats):
            t0 = time.perf_counter()
            for _ in range(a.steps):
                mujoco.mj_step(m, d)
                r.update_scene(d, camera=a.camera)
                r.render()
            rates.append(a.steps / (time.perf_counter() - t0))
        r.close()
    print(json.dumps({"mujoco": mujoco.__version__, "median_per_s": statistics.median(rates), "all_per_s": rates}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
