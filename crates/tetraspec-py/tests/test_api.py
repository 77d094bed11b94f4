"""Shapes, dtypes, and every bad input: refused with a ValueError (or OSError for files, or
TypeError for unknown options) that names the problem and the row; the interpreter survives."""

import concurrent.futures
import pathlib

import numpy as np
import pytest

import tetraspec


def test_wavelengths_are_the_canonical_grid():
    w = tetraspec.WAVELENGTHS
    assert w.dtype == np.float64 and w.shape == (81,)
    assert w[0] == 380 and w[-1] == 780 and np.all(np.diff(w) == 5)
    with pytest.raises(ValueError):
        w[0] = 1.0
    assert "D65" in tetraspec.ILLUMINANTS and "srgb" in tetraspec.RGB_SPACES
    assert set(tetraspec.METHODS) == {"tetra", "maxent", "grid", "sigmoid"}


@pytest.mark.parametrize("lead", [(), (0,), (1,), (5,), (2, 3), (2, 1, 2)])
def test_any_leading_shape(up, lead):
    rng = np.random.default_rng(0)
    rgb = rng.uniform(0, 1, size=lead + (3,))
    spectra, info = up.from_rgb(rgb, return_info=True)
    assert spectra.shape == lead + (81,) and spectra.dtype == np.float64
    assert info.status.shape == lead and info.step.shape == lead and info.delta_e2000.shape == lead
    assert info.input_xyz.shape == lead + (3,) and info.output_xyz.shape == lead + (3,)
    assert info.blend_index.shape[:-1] == lead and info.blend_index.dtype == np.int64
    assert info.blend_weight.shape == info.blend_index.shape
    flat = up.from_rgb(rgb.reshape(-1, 3))
    np.testing.assert_array_equal(spectra.reshape(-1, 81), flat)
    assert tetraspec.xyz(spectra).shape == lead + (3,)
    assert tetraspec.lab(info.input_xyz).shape == lead + (3,)
    assert tetraspec.delta_e2000(tetraspec.lab(info.input_xyz), [50, 0, 0]).shape == lead


def test_spectra_are_reflectances_with_exact_colour(up):
    spectra, info = up.from_xyz([[0.2, 0.3, 0.1], [0.6, 0.25, 0.0]], return_info=True)
    assert np.all((spectra >= 0) & (spectra <= 1))
    assert list(info.status) == ["exact", "mapped"]
    assert info.delta_e2000[0] < 1e-6 and info.delta_e2000[1] > 1
    w = np.where(info.blend_index >= 0, info.blend_weight, 0).sum(axis=-1)
    np.testing.assert_allclose(w, 1, atol=1e-12)
    names = up.base_names
    assert all(0 <= i < len(names) for i in info.blend_index[0] if i >= 0)
    assert up.base_spectra().shape == (len(names), 81)


def test_inputs_of_other_dtypes_and_layouts(up):
    rgb = np.random.default_rng(1).uniform(0, 1, size=(4, 6))
    view = rgb[:, ::2]  # not contiguous
    want = up.from_rgb(np.ascontiguousarray(view))
    np.testing.assert_array_equal(up.from_rgb(view), want)
    np.testing.assert_array_equal(up.from_rgb(view.astype(np.float32)), up.from_rgb(view.astype(np.float32).astype(float)))
    np.testing.assert_array_equal(up.from_rgb(view.tolist()), want)
    assert up.from_hex("#abc").shape == (81,)
    np.testing.assert_array_equal(up.from_hex("#aabbcc"), up.from_hex(["#abc"])[0])


def test_table_lookups_shapes_and_agreement(sigmoid_table):
    t = tetraspec.Table.bake("tetra", resolution=8)
    for table in (t, sigmoid_table):
        rng = np.random.default_rng(4)
        rgb = rng.uniform(0, 1, size=(2, 5, 3))
        full = table.values(rgb)
        assert full.shape == (2, 5, 81) and full.dtype == np.float32
        one = table.values(rgb, 550.0)
        assert one.shape == (2, 5) and one.dtype == np.float32
        np.testing.assert_allclose(one, full[..., 34], atol=2e-6)
        four = table.values(rgb, [430.0, 530.0, 630.0, 730.0])
        assert four.shape == (2, 5, 4)
        hero = 380 + 400 * rng.uniform(size=(2, 5, 4))
        per = table.values(rgb, hero)
        assert per.shape == (2, 5, 4)
        for idx in np.ndindex(2, 5):
            np.testing.assert_array_equal(per[idx], table.values(rgb[idx][None], hero[idx])[0])
        # The lookups of the table as a method with provenance.
        spectra, info = table.upsampler().from_rgb(rgb.reshape(-1, 3), return_info=True)
        np.testing.assert_allclose(spectra, full.reshape(-1, 81), atol=1e-6)
        assert info.blend_index.shape == (10, 0)
        assert table.values(np.zeros((0, 3)), 500.0).shape == (0,)


def test_table_save_load_round_trip(tmp_path):
    t = tetraspec.Table.bake("grid", resolution=4, illuminant="D50")
    path = tmp_path / "g.tspec"
    t.save(path)
    back = tetraspec.Table.load(path)
    assert (back.kind, back.space, back.illuminant, back.observer, back.resolution) == ("grid", "srgb", "D50", "cie1931", 4)
    rgb = np.random.default_rng(3).uniform(0, 1, (20, 3))
    np.testing.assert_array_equal(back.values(rgb), t.values(rgb))
    assert back.header["kind"] == "grid"
    with pytest.raises(ValueError, match="illuminant D50, not D65"):
        tetraspec.Table.load(path, illuminant="D65")
    with pytest.raises(ValueError, match="method"):
        tetraspec.Table.load(path, method="sigmoid")
    with pytest.raises(ValueError, match="space"):
        tetraspec.Upsampler(table=path, illuminant="D50", space="rec2020")
    with pytest.raises(ValueError, match="directly"):
        tetraspec.Upsampler("tetra", table=path, illuminant="D50")


def test_batches_run_from_several_python_threads(up):
    rgb = np.random.default_rng(8).uniform(0, 1, (2000, 3))
    want = up.from_rgb(rgb)
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        for got in pool.map(lambda _: up.from_rgb(rgb), range(4)):
            np.testing.assert_array_equal(got, want)
    assert tetraspec.threads() >= 1


BAD_COLOURS = [
    ([[0.1, 0.2, np.nan]], r"row 0: invalid colour: XYZ \[0.1, 0.2, NaN\] has a non-finite component"),
    ([[0.1, 0.2, 0.3], [np.inf, 0, 0]], r"row 1: .*non-finite"),
    (np.array([[[0.1, 0.1, 0.1], [0.1, 0.1, 0.1]], [[0.1, 0.1, 0.1], [0.1, -np.inf, 0.1]]]), r"row \(1, 1\): .*non-finite"),
    ([[0.1, -0.2, 0.3]], r"row 0: XYZ \[0.1, -0.2, 0.3\]: XYZ values cannot be negative"),
    ([0.1, 0.2], r"xyz: expected an array of shape \(..., 3\), got \(2,\)"),
    (0.5, r"shape \(..., 3\)"),
    ([["a", "b", "c"]], r"xyz: not an array of numbers"),
    ([[0.1, 0.2, 0.3], [0.1, 0.2]], r"xyz: not an array of numbers"),
]


@pytest.mark.parametrize("xyz,message", BAD_COLOURS)
def test_bad_xyz_is_refused_naming_the_row(up, xyz, message):
    with pytest.raises(ValueError, match=message):
        up.from_xyz(xyz)


def test_bad_rgb_hex_and_lookups_are_refused(up, sigmoid_table):
    with pytest.raises(ValueError, match=r"row 2: invalid colour: RGB .* non-finite"):
        up.from_rgb([[0.1, 0.2, 0.3]] * 2 + [[np.nan, 0, 0]])
    with pytest.raises(ValueError, match=r"row 0: .*non-finite"):
        up.from_rgb([[0.1, 0.2, np.inf]], encoded=True)
    with pytest.raises(ValueError, match="unknown RGB space|unknown"):
        up.from_rgb([[0.1, 0.2, 0.3]], space="cmyk")
    with pytest.raises(ValueError, match=r"colour 1 \('#12345'\)"):
        up.from_hex(["#123456", "#12345"])
    with pytest.raises(ValueError, match="colour 0: expected a hex string"):
        up.from_hex([0x123456])
    with pytest.raises(ValueError, match=r"row \(0, 1\): invalid colour: RGB .*non-finite"):
        sigmoid_table.values([[[0.1, 0.2, 0.3], [np.nan, 0.1, 0.1]]], 550.0)
    with pytest.raises(ValueError, match=r"row 0: .*non-finite"):
        sigmoid_table.values([[np.inf, 0.1, 0.1]])
    with pytest.raises(ValueError, match="wavelengths: value 1"):
        sigmoid_table.values([[0.1, 0.1, 0.1]], [500.0, np.nan])
    with pytest.raises(ValueError, match=r"wavelengths: shape \(3, 2\)"):
        sigmoid_table.values(np.zeros((2, 3)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"rgb: expected an array of shape"):
        sigmoid_table.values([0.1, 0.2])


def test_bad_options_are_refused():
    cases = [
        (dict(method="lut"), "unknown method 'lut'"),
        (dict(illuminant="D66"), "unknown illuminant 'D66'"),
        (dict(observer="cie2006"), "unknown observer 'cie2006'"),
        (dict(illuminant=np.zeros(81)), "no visible power"),
        (dict(illuminant=np.ones(80)), "81 values"),
        (dict(illuminant=np.full(81, np.nan)), "not a finite number"),
        (dict(grid_resolution=1, method="grid"), "grid_resolution must be from 2 to 128, not 1"),
        (dict(sigmoid_resolution=10**9, method="sigmoid"), "sigmoid_resolution must be from 2"),
        (dict(surface_spectra=-1), "surface_spectra must be from 0 to 100000"),
        (dict(surface_steepness=0.0), "surface_steepness must be a positive number"),
        (dict(bouguer="sideways"), "sideways"),
        (dict(bouguer_lengths=[1.0, -2.0]), "positive"),
        (dict(bouguer_lengths=[1.0] * 17), "too many"),
        (dict(construction_space="hsv"), "hsv"),
        (dict(method="maxent", neighbours=0), "neighbours must be from 1 to 1024"),
        (dict(method="maxent", radius=float("nan")), "radius must be a finite number"),
        (dict(method="maxent", kernel="gauss"), "gauss"),
        (dict(default_base=False), "the base set is empty"),
        (dict(base=[np.full((5, 81), 50.0)]), "not reflectances in \\[0, 1\\] \\(percent\\?\\)"),
        (dict(base=[np.full((5, 81), 0.5)], default_base=False, surface_spectra=0), "span a volume"),
        (dict(base=[np.full((5, 80), 0.5)]), "last axis has 80 values"),
        (dict(grid_resolution="many", method="grid"), "grid_resolution"),
    ]
    for kwargs, message in cases:
        with pytest.raises(ValueError, match=message):
            tetraspec.Upsampler(**kwargs)
            pytest.fail(f"{sorted(kwargs)} was accepted")
    with pytest.raises(TypeError, match="unknown option"):
        tetraspec.Upsampler(resolutoin=4)
    with pytest.raises(ValueError, match="resolution must be from 2 to 256, not 1000"):
        tetraspec.Table.bake("sigmoid", resolution=1000)


def test_bad_files_are_refused(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.tspec"):
        tetraspec.Table.load(tmp_path / "missing.tspec")
    junk = tmp_path / "junk.tspec"
    junk.write_bytes(b"not a table at all")
    with pytest.raises(ValueError, match="junk.tspec"):
        tetraspec.Table.load(junk)
    with pytest.raises(OSError):
        tetraspec.Upsampler(base=tmp_path / "nope.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("wavelength,a\n400,0.1\n500,x\n700,0.2\n")
    with pytest.raises(ValueError, match="bad.csv:3"):
        tetraspec.Upsampler(base=bad)
    with pytest.raises(ValueError, match="bad.csv:3"):
        tetraspec.read_spectra(bad)
    with pytest.raises(OSError):
        tetraspec.Table.bake("tetra", resolution=2).save(tmp_path / "no" / "dir" / "t.tspec")


def test_bad_colorimetry_inputs_are_refused():
    with pytest.raises(ValueError, match="last axis has 3 values"):
        tetraspec.xyz(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="spectra: spectrum 1, 385 nm: NaN is not a finite number"):
        tetraspec.xyz(np.vstack([np.zeros(81), np.r_[0, np.nan, np.zeros(79)]]))
    with pytest.raises(ValueError, match="do not cover 420-680 nm"):
        tetraspec.xyz([[0.1, 0.2]], wavelengths=[0.4, 0.7])
    with pytest.raises(ValueError, match="wavelengths must increase"):
        tetraspec.xyz([[0.1, 0.2, 0.3]], wavelengths=[400, 700, 500])
    with pytest.raises(ValueError, match=r"row 1: invalid colour: XYZ .*non-finite"):
        tetraspec.lab([[0.1, 0.1, 0.1], [np.nan, 0, 0]])
    with pytest.raises(ValueError, match="do not broadcast"):
        tetraspec.delta_e2000(np.zeros((2, 3)), np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"row 0: .*Lab .*non-finite"):
        tetraspec.delta_e2000([[np.inf, 0, 0]], [[50, 0, 0]])
    with pytest.raises(ValueError, match="no spectra given"):
        tetraspec.evaluate(np.zeros((0, 81)))
    with pytest.raises(ValueError, match="ramps must be at most 10000"):
        tetraspec.evaluate(np.full((1, 81), 0.5), ramps=10**6)
    with pytest.raises(ValueError, match="observer 'custom': tetraspec computes with the CIE 1931 and CIE 1964"):
        tetraspec.xyz(np.full(81, 0.5), observer=np.ones((81, 3)))


def test_illuminant_and_observer_arrays():
    spectra = np.random.default_rng(5).uniform(0, 1, (3, 81))
    import tetraspec as t

    d50 = t.Upsampler(illuminant="D50")
    # The library's own D50 spectrum, given as an array: the same colours.
    d50_spd = np.loadtxt(pathlib.Path(__file__).resolve().parents[3] / "data" / "cie" / "illuminants.csv",
                         delimiter=",", skiprows=1)
    header = open(pathlib.Path(__file__).resolve().parents[3] / "data" / "cie" / "illuminants.csv").readline().strip().split(",")
    col = header.index("D50")
    wl, values = d50_spd[:, 0], d50_spd[:, col]
    np.testing.assert_allclose(t.xyz(spectra, illuminant=(wl, values)), t.xyz(spectra, illuminant="D50"), atol=1e-12)
    assert d50.illuminant == "D50"
    # The built-in spectrum, scaled, is the built-in illuminant; any other is named apart.
    assert tetraspec.Upsampler(illuminant=(wl, 3 * values)).illuminant == "D50"
    other = values * np.linspace(0.9, 1.1, len(values))
    assert tetraspec.Upsampler(illuminant=(wl, other)).illuminant == "spectrum:custom"
    assert tetraspec.Upsampler(illuminant=(wl, other)).white[1] == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(t.xyz(np.ones(81), illuminant="D50"), d50.white, atol=1e-12)


def test_the_gil_is_released_while_a_batch_runs(up):
    import threading
    import time

    xyz = np.random.default_rng(9).uniform(0.05, 0.3, (60_000, 3))
    span = {}

    def work():
        span["start"] = time.perf_counter()
        up.from_xyz(xyz)
        span["end"] = time.perf_counter()

    t = threading.Thread(target=work)
    ticks = []
    t.start()
    while t.is_alive():
        ticks.append(time.perf_counter())
    t.join()
    during = [x for x in ticks if span["start"] <= x <= span["end"]]
    length = span["end"] - span["start"]
    # With the GIL held, this thread would stand still for the whole batch.
    gaps = np.diff([span["start"], *during, span["end"]])
    assert length > 0.05 and gaps.max() < 0.5 * length, (length, gaps.max())
