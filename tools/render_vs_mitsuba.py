#!/usr/bin/env python3
"""Samples per second of tetraspec's renderer against Mitsuba 3 on the Cornell box.

Both render Mitsuba 3's own `cornell_box()` (scenes/cornell-box.toml is a copy of it) at
256 x 256 and 64 samples per pixel with the path integrator, on all cores of this machine, in
the same run, alternating the contenders round after round and keeping each one's best:

- Mitsuba 3 (`llvm_ad_spectral`, its fastest CPU spectral variant, and `scalar_spectral`):
  wall clock around `mi.render(scene, spp=64)` after one warm-up render per variant, so that
  the JIT compilation of the LLVM variant is not counted;
- tetraspec: `tetraspec render scenes/cornell-box.toml --json`, its reported samples per
  second (the render alone, not loading the scene or writing files).

Needs `pip install mitsuba==3.9.1`, and for the `llvm_ad_*` variants an LLVM shared library
that Dr.Jit's code generation works with: LLVM 14 and 15 stop with "Cannot select: fminimum";
LLVM 19 works (Debian: `apt-get install libllvm19`, then
`DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so`). A variant that cannot run is
reported under "failed". Never run by the tests: it is a measurement for
docs/measurements.md. Prints one line of JSON.

    cargo build --release -p tetraspec-cli
    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so \
        python3 tools/render_vs_mitsuba.py --tetraspec target/release/tetraspec --rounds 2
"""

import argparse
import json
import os
import subprocess
import sys
import time

SIZE, SPP = 256, 64


def mitsuba_scene(mi):
    scene = mi.cornell_box()
    scene["sensor"]["film"]["width"] = SIZE
    scene["sensor"]["film"]["height"] = SIZE
    scene["sensor"]["sampler"]["sample_count"] = SPP
    scene["integrator"] = {"type": "path", "max_depth": 8}
    return mi.load_dict(scene)


def time_mitsuba(mi, dr, variant, scenes):
    mi.set_variant(variant)
    if variant not in scenes:
        scenes[variant] = mitsuba_scene(mi)
        image = mi.render(scenes[variant], spp=SPP)  # warm-up: JIT compilation
        dr.eval(image)
        dr.sync_thread()
    start = time.perf_counter()
    image = mi.render(scenes[variant], spp=SPP)
    dr.eval(image)
    dr.sync_thread()
    return SIZE * SIZE * SPP / (time.perf_counter() - start)


def time_tetraspec(binary, root):
    out = subprocess.run(
        [binary, "render", os.path.join(root, "scenes/cornell-box.toml"), "--spp", str(SPP), "--json"],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)["samples_per_s"]


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tetraspec", default=os.path.join(root, "target/release/tetraspec"))
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--variants", default="llvm_ad_spectral,scalar_spectral")
    args = ap.parse_args()

    import drjit as dr
    import mitsuba as mi

    variants = [v for v in args.variants.split(",") if v]
    best = {"tetraspec": 0.0, **{v: 0.0 for v in variants}}
    failed = {}
    scenes = {}
    for _ in range(args.rounds):
        best["tetraspec"] = max(best["tetraspec"], time_tetraspec(args.tetraspec, root))
        for v in variants:
            if v in failed:
                continue
            try:
                best[v] = max(best[v], time_mitsuba(mi, dr, v, scenes))
            except Exception as e:  # a variant this machine cannot run (no LLVM, say)
                failed[v] = str(e).splitlines()[0]
    result = {
        "size": SIZE,
        "spp": SPP,
        "cores": os.cpu_count(),
        "rounds": args.rounds,
        "samples_per_s": {k: v for k, v in best.items() if k not in failed},
        "tetraspec_over": {v: best["tetraspec"] / best[v] for v in variants if v not in failed},
        "failed": failed,
        "mitsuba": mi.__version__,
    }
    json.dump(result, sys.stdout)
    print()


if __name__ == "__main__":
    main()
