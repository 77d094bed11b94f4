"""Cross-checks with colour-science, when it is installed: our colorimetry against colour's
integration on the same tabulated 5 nm data, and our sigmoid method against colour's Jakob
2019 implementation; and the interop itself (colour objects in, colour objects out)."""

import numpy as np
import pytest

import tetraspec

from conftest import FIGURES

colour = pytest.importorskip("colour")

SHAPE = colour.SpectralShape(380, 780, 5)


def cmfs(name="CIE 1931 2 Degree Standard Observer"):
    return colour.MSDS_CMFS[name].copy().align(SHAPE)


def d65():
    return colour.SDS_ILLUMINANTS["D65"].copy().align(SHAPE)


def test_xyz_matches_colour_integration_on_the_same_5nm_data():
    rng = np.random.default_rng(21)
    spectra = rng.uniform(0, 1, (25, 81))
    ours = tetraspec.xyz(spectra, illuminant=d65(), observer=cmfs())
    for s, x in zip(spectra, ours):
        sd = tetraspec.to_colour(s)
        theirs = colour.sd_to_XYZ(sd, cmfs=cmfs(), illuminant=d65(), method="Integration", shape=SHAPE) / 100
        np.testing.assert_allclose(x, theirs, rtol=0, atol=1e-6)
    # colour's tabulations are the library's built-in D65 and CIE 1931, to far below 1e-6.
    np.testing.assert_allclose(ours, tetraspec.xyz(spectra), rtol=0, atol=1e-6)
    FIGURES["xyz vs colour.sd_to_XYZ(Integration)/100, largest difference"] = float(
        max(
            np.abs(x - colour.sd_to_XYZ(tetraspec.to_colour(s), cmfs=cmfs(), illuminant=d65(), method="Integration",
                                        shape=SHAPE) / 100).max()
            for s, x in zip(spectra, ours)
        )
    )


def test_colour_objects_go_in_and_come_out():
    up = tetraspec.Upsampler(illuminant=d65(), observer=cmfs())
    assert (up.illuminant, up.observer) == ("D65", "cie1931")  # colour's tabulations are the built-in ones
    a = colour.SDS_ILLUMINANTS["A"].copy().align(SHAPE)
    assert tetraspec.Upsampler(illuminant=a).illuminant == "A"
    s = up.from_hex(["#c0392b", "#2980b9", "#27ae60"])
    msds = tetraspec.to_colour(s, labels=["red", "blue", "green"])
    assert isinstance(msds, colour.MultiSpectralDistributions) and list(msds.labels) == ["red", "blue", "green"]
    sd = tetraspec.to_colour(s[0])
    assert isinstance(sd, colour.SpectralDistribution)
    np.testing.assert_allclose(sd.values, s[0])
    # Spectra as colour objects, on colour's own (1 nm) grid: resampled by the library.
    np.testing.assert_allclose(tetraspec.xyz(msds), tetraspec.xyz(s), atol=1e-12)
    fine = colour.SpectralShape(380, 780, 1)
    np.testing.assert_allclose(tetraspec.xyz(sd.copy().align(fine)), tetraspec.xyz(s[0]), atol=1e-12)
    # A colour object as a base set and as reference spectra.
    assert msds.name in tetraspec.Upsampler(base=msds).base_sources
    report = tetraspec.evaluate(msds, ramps=0)["report"]
    assert report["count"] == 3
    # The 10 degree observer is recognised; another observer is refused, not misused.
    assert tetraspec.Upsampler(observer=cmfs("CIE 1964 10 Degree Standard Observer")).observer == "cie1964"
    with pytest.raises(ValueError, match="CIE 1931 and CIE 1964 observers only"):
        tetraspec.Upsampler(observer=colour.MSDS_CMFS["CIE 2015 2 Degree Standard Observer"])


def test_sigmoid_method_against_colour_jakob_2019(sigmoid_table):
    pytest.importorskip("scipy")
    rng = np.random.default_rng(2019)
    rgb = rng.uniform(0.05, 0.95, (12, 3))
    up = sigmoid_table.upsampler()
    ours, info = up.from_rgb(rgb, return_info=True)
    rmse = []
    for s, xyz in zip(ours, info.input_xyz):
        sd = colour.XYZ_to_sd(xyz, method="Jakob 2019", cmfs=cmfs(), illuminant=d65())
        theirs = sd.copy().align(SHAPE).values
        rmse.append(float(np.sqrt(np.mean((s - theirs) ** 2))))
    median = float(np.median(rmse))
    FIGURES["sigmoid vs colour Jakob 2019 on 12 seeded sRGB colours, median spectral RMSE"] = median
    FIGURES["sigmoid vs colour Jakob 2019, largest spectral RMSE"] = max(rmse)
    assert median < 0.01
