"""The package gives what the Rust library gives: compared with the command line built from
the same checkout, on seeded samples, to 1e-12 (the same code, so in practice exactly)."""

import json

import numpy as np
import pytest

import tetraspec

from conftest import FIGURES

TOL = 1e-12


def seeded_xyz(up, n, seed):
    """Seeded colours across the linear sRGB cube and somewhat beyond (some are mapped)."""
    rng = np.random.default_rng(seed)
    rgb = rng.uniform(-0.05, 1.05, size=(n, 3))
    # XYZ through the library's own matrices, so that no colour is negative by rounding.
    _, info = up.from_rgb(rgb.clip(0, None), return_info=True)
    return info.input_xyz


def write_csv(path, header, rows):
    with open(path, "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(repr(float(v)) for v in r) + "\n")


def cli_json(cli, *args):
    out = json.loads(cli("upsample", "--format", "json", *args))
    return out if isinstance(out, list) else [out]


def compare(rows, spectra, info):
    assert len(rows) == spectra.shape[0]
    for i, r in enumerate(rows):
        np.testing.assert_allclose(spectra[i], r["reflectance"], rtol=0, atol=TOL)
        assert info.status[i] == r["status"]
        assert info.step[i] == r["step"]
        assert abs(info.delta_e2000[i] - r["delta_e2000"]) <= TOL
        np.testing.assert_allclose(info.input_xyz[i], r["input_xyz"], rtol=0, atol=TOL)
        np.testing.assert_allclose(info.output_xyz[i], r["output_xyz"], rtol=0, atol=TOL)
        # The command line lists the contributions of weight 1e-6 or more.
        ours = {int(k): w for k, w in zip(info.blend_index[i], info.blend_weight[i]) if k >= 0 and w >= 1e-6}
        theirs = {c["index"]: c["weight"] for c in r["blend"]}
        assert ours.keys() == theirs.keys()
        for k in ours:
            assert abs(ours[k] - theirs[k]) <= TOL


@pytest.mark.parametrize("method", ["tetra", "maxent", "grid"])
def test_from_xyz_equals_the_command_line(cli, up, tmp_path, method):
    xyz = seeded_xyz(up, 300, seed=7)
    path = tmp_path / "colours.csv"
    write_csv(path, ["X", "Y", "Z"], xyz)
    rows = cli_json(cli, "--input", path, "--method", method)
    ours = up if method == "tetra" else tetraspec.Upsampler(method)
    spectra, info = ours.from_xyz(xyz, return_info=True)
    compare(rows, spectra, info)
    FIGURES[f"{method}: statuses of the 300 seeded colours"] = dict(zip(*np.unique(info.status, return_counts=True)))


def test_sigmoid_table_file_equals_the_command_line(cli, sigmoid_table, tmp_path):
    up = tetraspec.Upsampler()
    xyz = seeded_xyz(up, 200, seed=3)
    path, table = tmp_path / "colours.csv", tmp_path / "sigmoid.tspec"
    write_csv(path, ["X", "Y", "Z"], xyz)
    sigmoid_table.save(table)
    rows = cli_json(cli, "--input", path, "--table", table)
    spectra, info = tetraspec.Upsampler(table=table).from_xyz(xyz, return_info=True)
    compare(rows, spectra, info)
    # The same table object, without the file.
    again, _ = sigmoid_table.upsampler().from_xyz(xyz, return_info=True)
    np.testing.assert_array_equal(again, spectra)


def test_from_rgb_and_hex_equal_the_command_line(cli, up, tmp_path):
    rng = np.random.default_rng(11)
    rgb = rng.uniform(0, 1, size=(100, 3))
    path = tmp_path / "rgb.csv"
    write_csv(path, ["R", "G", "B"], rgb)
    for encoded in (False, True):
        extra = ["--encoded"] if encoded else []
        rows = cli_json(cli, "--input", path, *extra)
        spectra, info = up.from_rgb(rgb, encoded=encoded, return_info=True)
        compare(rows, spectra, info)
    rows = cli_json(cli, "--input", path, "--space", "rec2020")
    spectra, info = up.from_rgb(rgb, space="rec2020", return_info=True)
    compare(rows, spectra, info)
    hexes = ["#c0392b", "#2980b9", "#fff", "#000000", "#27ae60"]
    rows = cli_json(cli, *[a for h in hexes for a in ("--hex", h)])
    spectra, info = up.from_hex(hexes, return_info=True)
    compare(rows, spectra, info)


def test_options_reach_the_library_as_the_command_line_gives_them(cli, up, tmp_path):
    xyz = seeded_xyz(up, 50, seed=5)
    path = tmp_path / "colours.csv"
    write_csv(path, ["X", "Y", "Z"], xyz)
    rows = cli_json(
        cli, "--input", path, "--illuminant", "D50", "--observer", "cie1964", "--bouguer", "paper",
        "--bouguer-lengths", "0.5,1.5", "--construction-space", "lab", "--surface-spectra", "500",
        "--no-fallback",
    )
    ours = tetraspec.Upsampler(
        illuminant="D50", observer="cie1964", bouguer="paper", bouguer_lengths=[0.5, 1.5],
        construction_space="lab", surface_spectra=500, fallback=False,
    )
    spectra, info = ours.from_xyz(xyz, return_info=True)
    compare(rows, spectra, info)
    rows = cli_json(cli, "--input", path, "--method", "maxent", "--neighbours", "8", "--kernel", "biweight",
                    "--surface-stride", "4")
    ours = tetraspec.Upsampler("maxent", neighbours=8, kernel="biweight", surface_stride=4)
    compare(rows, *ours.from_xyz(xyz, return_info=True))


def test_extra_base_files_and_arrays_equal_the_command_line(cli, up, tmp_path):
    rng = np.random.default_rng(2)
    # Smooth random reflectances, written at 10 nm.
    wl = np.arange(380, 781, 10.0)
    spectra = np.clip(0.5 + 0.4 * np.sin(np.outer(rng.uniform(0.5, 3, 40), wl / 100) + rng.uniform(0, 6, (40, 1))), 0, 1)
    base = tmp_path / "paints.csv"
    with open(base, "w") as f:
        f.write("wavelength," + ",".join(f"p{i}" for i in range(40)) + "\n")
        for j, l in enumerate(wl):
            f.write(f"{l}," + ",".join(repr(float(v)) for v in spectra[:, j]) + "\n")
    xyz = seeded_xyz(up, 50, seed=9) * 0.5
    path = tmp_path / "colours.csv"
    write_csv(path, ["X", "Y", "Z"], xyz)
    rows = cli_json(cli, "--input", path, "--base", base, "--no-default-base")
    from_file = tetraspec.Upsampler(base=base, default_base=False)
    compare(rows, *from_file.from_xyz(xyz, return_info=True))
    assert set(from_file.base_sources) >= {"paints.csv"}
    # The same spectra as an array on their own grid: resampled by the library alike.
    from_array = tetraspec.Upsampler(base=[("paints.csv", (wl, spectra))], default_base=False)
    a = from_file.from_xyz(xyz)
    np.testing.assert_array_equal(from_array.from_xyz(xyz), a)


def test_baked_tables_equal_the_command_line_byte_for_byte(cli, tmp_path):
    for method, res in (("sigmoid", 8), ("tetra", 6), ("maxent", 4)):
        theirs = tmp_path / f"{method}-cli.tspec"
        ours = tmp_path / f"{method}-py.tspec"
        cli("bake", "--method", method, "--resolution", res, "--output", theirs)
        tetraspec.Table.bake(method, resolution=res).save(ours)
        assert theirs.read_bytes() == ours.read_bytes(), method
        loaded = tetraspec.Table.load(theirs)
        assert loaded.resolution == res and loaded.kind == ("sigmoid" if method == "sigmoid" else "grid")


def test_evaluate_equals_tetraspec_eval(cli, tmp_path):
    names, refs = tetraspec.read_spectra(tetraspec_data("munsell"))
    refs = refs[::7][:150]
    path = tmp_path / "refs.csv"
    with open(path, "w") as f:
        f.write("wavelength," + ",".join(f"s{i}" for i in range(len(refs))) + "\n")
        for j, l in enumerate(tetraspec.WAVELENGTHS):
            f.write(f"{l}," + ",".join(repr(float(v)) for v in refs[:, j]) + "\n")
    for method in ("tetra", "grid"):
        theirs = json.loads(cli("eval", "--reference", path, "--json", "--ramps", "5", "--ramp-steps", "50",
                                "--method", method))
        ours = tetraspec.evaluate(path, method=method, ramps=5, ramp_steps=50)
        assert ours["report"] == theirs["report"]
        assert ours["smoothness"]["summary"] == theirs["smoothness"]["summary"]
        # The array gives the same figures as the file.
        assert tetraspec.evaluate(refs, method=method, ramps=0)["report"] == theirs["report"]
    FIGURES["evaluate(tetra) on 150 Munsell spectra, median RMSE"] = ours["report"]["rmse"]["median"]


def tetraspec_data(name):
    from conftest import REPO

    found = sorted((REPO / "data").rglob(f"*{name}*.csv"))
    assert found, f"no {name} data under data/"
    return found[0]


def test_colorimetry_equals_the_library(up):
    xyz = seeded_xyz(up, 100, seed=1)
    spectra, info = up.from_xyz(xyz, return_info=True)
    # The library's colour of the spectrum, and its CIEDE2000 round trip.
    np.testing.assert_allclose(tetraspec.xyz(spectra), info.output_xyz, rtol=0, atol=TOL)
    de = tetraspec.delta_e2000(tetraspec.lab(info.input_xyz), tetraspec.lab(info.output_xyz))
    np.testing.assert_allclose(de, info.delta_e2000, rtol=0, atol=TOL)
