"""Speed of the Python package against the Rust library, in the same run, two threads each.

    python crates/tetraspec-py/bench/bench.py [--colours N]

1. ``Upsampler().from_xyz`` on N (default 1,000,000) seeded colours of the linear sRGB cube,
   against the library's batch path on the same colours (``examples/batch_baseline.rs``:
   the default upsampler readied for the batch, spectra written into one (N, 81) block, rows
   spread over rayon's threads).
2. ``Table.values(rgb, 550.0)`` of the default grid on N seeded linear sRGB colours (float32),
   against the library's one-wavelength lookup of the same table file on the same colours.

Each side runs three times, the two taking turns so that both meet the same drifts in the
machine's load; each figure is the best of its three runs, in nanoseconds per colour. Run with
the package installed; the Rust side is built here (``cargo build --release --example``).
"""

import argparse
import json
import os
import pathlib
import subprocess
import tempfile
import time

THREADS = "2"
os.environ["RAYON_NUM_THREADS"] = THREADS  # before the package starts its threads

import numpy as np  # noqa: E402

import tetraspec  # noqa: E402

CRATE = pathlib.Path(__file__).resolve().parents[1]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--colours", type=int, default=1_000_000)
    n = p.parse_args().colours

    target = os.environ.get("CARGO_TARGET_DIR", str(CRATE.parents[1] / "target"))
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "--example", "batch_baseline", "--features", "pyo3/extension-module"],
        cwd=CRATE, check=True, env=dict(os.environ, CARGO_TARGET_DIR=target),
    )
    baseline = pathlib.Path(target) / "release" / "examples" / "batch_baseline"

    up = tetraspec.Upsampler()
    rng = np.random.default_rng(7)
    rgb = rng.uniform(0, 1, (n, 3))
    # XYZ through the library's own sRGB matrix: the colours of the primaries as columns.
    _, info = up.from_rgb(np.eye(3), return_info=True)
    xyz = np.ascontiguousarray(rgb @ info.input_xyz)
    rgb32 = np.ascontiguousarray(rng.uniform(0, 1, (n, 3)).astype(np.float32))

    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        xyz.astype("<f8").tofile(tmp / "xyz.bin")
        rgb32.astype("<f4").tofile(tmp / "rgb.bin")
        tetraspec.Table.bake().save(tmp / "grid.tspec")
        table = tetraspec.Table.load(tmp / "grid.tspec")

        def rust(*args):
            r = subprocess.run([str(baseline), *map(str, args)], check=True, capture_output=True, text=True,
                               env=dict(os.environ, RAYON_NUM_THREADS=THREADS))
            return json.loads(r.stdout)

        def python(f):
            start = time.perf_counter()
            f()
            return (time.perf_counter() - start) * 1e9 / n

        py_construct, rs_construct, py_lookup, rs_lookup = [], [], [], []
        for _ in range(3):
            py_construct.append(python(lambda: up.from_xyz(xyz)))
            rs_construct.append(rust("construct", tmp / "xyz.bin")["ns_per_colour"])
        for _ in range(3):
            py_lookup.append(python(lambda: table.values(rgb32, 550.0)))
            r = rust("lookup", tmp / "rgb.bin", tmp / "grid.tspec")
            rs_lookup.append(r["ns_per_colour"])
    runs = {"from_xyz": py_construct, "rust_batch": rs_construct, "table_values": py_lookup, "rust_lookup": rs_lookup}
    py_construct, rs_construct, py_lookup, rs_lookup = map(min, (py_construct, rs_construct, py_lookup, rs_lookup))
    result = {
        "colours": n,
        "threads": {"python": tetraspec.threads(), "rust": r["threads"]},
        "from_xyz_ns_per_colour": py_construct,
        "rust_batch_ns_per_colour": rs_construct,
        "from_xyz_over_rust": py_construct / rs_construct,
        "table_values_1wl_ns_per_colour": py_lookup,
        "rust_lookup_1wl_ns_per_colour": rs_lookup,
        "table_values_over_rust": py_lookup / rs_lookup,
        "runs_ns_per_colour": runs,
    }
    print(json.dumps(result, indent=2))
    ok = result["from_xyz_over_rust"] <= 1.0 and result["table_values_over_rust"] <= 3.0
    print("targets (from_xyz at most the Rust time per colour, table.values within 3x):", "met" if ok else "NOT met")


if __name__ == "__main__":
    main()
