"""tetraspec: realistic reflectance spectra from colours, built from measured spectra.

The Rust library does all the work; this package hands it numpy arrays of any leading shape
(``(..., 3)`` colours in, ``(..., 81)`` spectra out, on :data:`WAVELENGTHS`), releases the
GIL while it runs and spreads the rows over threads (``RAYON_NUM_THREADS`` sets how many,
before the first call).

XYZ is under the method's illuminant and observer with the white's Y = 1 (the domain [0, 1]
colour-science's ``XYZ_to_sd`` takes). Bad input raises ``ValueError`` naming the problem and
the row; NaN and infinite values are refused, and so is negative XYZ.

>>> import tetraspec
>>> up = tetraspec.Upsampler()
>>> up.from_hex(["#c0392b", "#2980b9"]).shape
(2, 81)

colour-science is optional: where a function takes spectra, an illuminant or an observer it
also takes colour's ``SpectralDistribution`` and ``MultiSpectralDistributions``, and
:func:`to_colour` turns spectra into them.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np

from . import _tetraspec as _native

__all__ = [
    "WAVELENGTHS",
    "ILLUMINANTS",
    "RGB_SPACES",
    "METHODS",
    "Upsampler",
    "Info",
    "Table",
    "xyz",
    "lab",
    "delta_e2000",
    "evaluate",
    "read_spectra",
    "to_colour",
    "threads",
]

#: The canonical wavelengths, 380 to 780 nm in steps of 5 nm (81 values, read-only).
WAVELENGTHS: np.ndarray = _native.wavelengths()
WAVELENGTHS.setflags(write=False)

#: The names of the built-in illuminants.
ILLUMINANTS: Tuple[str, ...] = tuple(_native.illuminant_names())

#: The names of the RGB working spaces.
RGB_SPACES: Tuple[str, ...] = tuple(_native.rgb_spaces())

#: The names of the methods: ``maxent``, ``tetra``, ``grid``, ``sigmoid``.
METHODS: Tuple[str, ...] = tuple(_native.method_names())

# The keyword options of a method, as the command line's options name them.
_OPTIONS = (
    "default_base",
    "bouguer",
    "bouguer_lengths",
    "construction_space",
    "surface_spectra",
    "surface_steepness",
    "fallback",
    "space",
    "grid_resolution",
    "grid_construction",
    "sigmoid_resolution",
    "maxent_space",
    "neighbours",
    "radius",
    "radius_scale",
    "kernel",
    "surface_weight",
    "surface_neighbours",
    "surface_radius",
    "surface_stride",
    "blend_bouguer",
)


def threads() -> int:
    """The number of threads batches are spread over."""
    return _native.current_threads()


# ---------------------------------------------------------------------------------------
# Arguments to what the native module takes.


def _is_colour(obj: Any) -> bool:
    """Whether ``obj`` is one of colour-science's spectral objects (without importing it)."""
    return type(obj).__module__.split(".")[0] == "colour" and hasattr(obj, "wavelengths")


def _colour_triple(obj: Any, what: str):
    """``(name, labels, wavelengths, values (n, m))`` of a colour-science spectral object."""
    wl = np.ascontiguousarray(obj.wavelengths, dtype=np.float64)
    values = np.asarray(obj.values, dtype=np.float64)
    name = str(getattr(obj, "name", what))
    if values.ndim == 1:
        return name, [name], wl, np.ascontiguousarray(values[None, :])
    labels = [str(x) for x in getattr(obj, "labels", range(values.shape[1]))]
    return name, labels, wl, np.ascontiguousarray(values.T)


def _floats(x: Any, what: str) -> np.ndarray:
    try:
        return np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{what}: not an array of numbers ({e})") from None


def _illuminant(x: Any):
    if x is None or isinstance(x, str):
        return x
    if isinstance(x, os.PathLike):
        return os.fspath(x)
    if _is_colour(x):
        return _colour_triple(x, "illuminant")
    if isinstance(x, tuple) and len(x) == 2:
        wl, values = _floats(x[0], "illuminant wavelengths"), _floats(x[1], "illuminant")
        return "custom", ["custom"], np.ascontiguousarray(wl.ravel()), np.ascontiguousarray(values.reshape(1, -1))
    values = _floats(x, "illuminant")
    if values.shape != (len(WAVELENGTHS),):
        raise ValueError(
            f"illuminant: an array must hold {len(WAVELENGTHS)} values on WAVELENGTHS, not shape {values.shape}; "
            "give (wavelengths, values) for another grid"
        )
    return "custom", ["custom"], WAVELENGTHS, np.ascontiguousarray(values[None, :])


def _observer(x: Any):
    if x is None or isinstance(x, str):
        return x
    if _is_colour(x):
        return _colour_triple(x, "observer")
    values = _floats(x, "observer")
    if values.shape != (len(WAVELENGTHS), 3):
        raise ValueError(f"observer: an array must be ({len(WAVELENGTHS)}, 3) on WAVELENGTHS, not {values.shape}")
    return "custom", ["x", "y", "z"], WAVELENGTHS, np.ascontiguousarray(values.T)


def _spectra(x: Any, wavelengths: Any, what: str):
    """``(leading shape, wavelengths, (n, m) values, labels)`` of spectra in any form: an array
    (on ``wavelengths``, else :data:`WAVELENGTHS`), a ``(wavelengths, array)`` pair, a CSV
    path, or a colour object."""
    if isinstance(x, (str, os.PathLike)):
        names, values = read_spectra(x)
        return values.shape[:1], WAVELENGTHS, values, names
    if isinstance(x, tuple) and len(x) == 2 and wavelengths is None:
        wavelengths, x = x
    if _is_colour(x):
        name, labels, wl, values = _colour_triple(x, what)
        lead = () if np.ndim(x.values) == 1 else (values.shape[0],)
        return lead, wl, values, labels
    values = _floats(x, what)
    if values.ndim == 0:
        raise ValueError(f"{what}: expected spectra, got a number")
    wl = WAVELENGTHS if wavelengths is None else np.ascontiguousarray(_floats(wavelengths, "wavelengths").ravel())
    if values.shape[-1] != len(wl):
        raise ValueError(
            f"{what}: the last axis has {values.shape[-1]} values, the wavelengths {len(wl)}"
            + ("" if wavelengths is not None else " (WAVELENGTHS; pass wavelengths= for another grid)")
        )
    lead = values.shape[:-1]
    flat = np.ascontiguousarray(values.reshape(-1, len(wl)))
    return lead, wl, flat, [str(i) for i in range(flat.shape[0])]


def _base(base: Any):
    """The extra base sources: CSV paths, arrays of spectra, colour-science objects."""
    if base is None:
        return None
    items = base if isinstance(base, list) else [base]
    out = []
    for k, item in enumerate(items):
        if isinstance(item, (str, os.PathLike)):
            out.append(("csv", os.fspath(item)))
            continue
        name = f"base {k}"
        if isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str):
            name, item = item
        lead, wl, values, labels = _spectra(item, None, name)
        if _is_colour(item):
            name = str(getattr(item, "name", name))
        out.append(("spectra", (name, labels, np.ascontiguousarray(wl, dtype=np.float64), values)))
    return out


def _options(illuminant: Any, observer: Any, base: Any, options: dict) -> dict:
    unknown = sorted(set(options) - set(_OPTIONS) - {"method", "table", "resolution"})
    if unknown:
        raise TypeError(f"unknown option(s): {', '.join(unknown)} (known: {', '.join(_OPTIONS)})")
    d = {k: v for k, v in options.items() if v is not None}
    d["illuminant"] = _illuminant(illuminant)
    d["observer"] = _observer(observer)
    d["base"] = _base(base)
    return d


def _rows(x: Any, what: str) -> Tuple[np.ndarray, Tuple[int, ...]]:
    """An array of colours ``(..., 3)`` as contiguous ``(n, 3)`` float64 rows."""
    a = _floats(x, what)
    if a.ndim == 0 or a.shape[-1] != 3:
        raise ValueError(f"{what}: expected an array of shape (..., 3), got {a.shape}")
    lead = a.shape[:-1]
    return np.ascontiguousarray(a.reshape(-1, 3)), lead


# ---------------------------------------------------------------------------------------
# Methods.


@dataclass(frozen=True)
class Info:
    """How each colour of a batch was answered; arrays of the batch's leading shape ``L``.

    Attributes:
        status: ``exact``, ``fallback``, ``fitted`` (the sigmoid table) or ``mapped`` (no
            reflectance of the method has the colour; it was brought onto what one has).
        step: the step that answered (``paper-tetrahedra``, ..., ``grid``, ``sigmoid``).
        delta_e2000: the CIEDE2000 between the colour asked for and the spectrum's colour.
        input_xyz: the colour asked for, ``L + (3,)``.
        output_xyz: the spectrum's colour, ``L + (3,)``.
        blend_index: the base spectra blended (indices into ``Upsampler.base_names``),
            ``L + (k,)`` with ``k`` the longest blend of the batch, padded with -1; no
            columns for tables, whose nodes are not base spectra.
        blend_weight: their weights (summing to 1), padded with 0.
    """

    status: np.ndarray
    step: np.ndarray
    delta_e2000: np.ndarray
    input_xyz: np.ndarray
    output_xyz: np.ndarray
    blend_index: np.ndarray
    blend_weight: np.ndarray


def _info(raw, lead: Tuple[int, ...]) -> Info:
    status, status_names, step, step_names, de, inp, out, index, weight = raw
    names = np.asarray(status_names)
    steps = np.asarray(step_names if step_names else [""])
    return Info(
        status=names[status].reshape(lead),
        step=steps[step].reshape(lead),
        delta_e2000=de.reshape(lead),
        input_xyz=inp.reshape(lead + (3,)),
        output_xyz=out.reshape(lead + (3,)),
        blend_index=index.reshape(lead + (index.shape[1],)),
        blend_weight=weight.reshape(lead + (weight.shape[1],)),
    )


class Upsampler:
    """A method that makes reflectance spectra for colours.

    Args:
        method: ``tetra`` (the paper's construction, the default), ``maxent`` (the
            maximum-entropy blend of measured neighbours), ``grid`` (a table of constructions
            baked in memory) or ``sigmoid`` (the Jakob-Hanika 2019 table); with ``table``,
            the table's kind.
        illuminant: a built-in name (see :data:`ILLUMINANTS`), a CSV file of one spectrum,
            81 values on :data:`WAVELENGTHS`, ``(wavelengths, values)``, or a colour
            ``SpectralDistribution``; a spectrum proportional to a built-in illuminant's
            is that illuminant, any other is named ``spectrum:NAME``.
        observer: ``cie1931`` or ``cie1964``, or their colour-matching functions (a colour
            ``MultiSpectralDistributions`` such as ``colour.MSDS_CMFS[...]``).
        base: extra measured reflectances for the base set: a CSV path, an ``(n, 81)``
            array, a ``(name, array)`` pair, a colour object, or a list of them.
        default_base: whether the embedded Munsell and TM-30 sets are part of the base
            (``False``: only ``base``).
        table: a :class:`Table`, or a table file's path (as ``tetraspec bake`` writes it).
        bouguer, bouguer_lengths, construction_space, surface_spectra, surface_steepness,
        fallback: the base set's options (``bouguer`` is ``density``, ``paper`` or ``none``).
        space, grid_resolution, grid_construction, sigmoid_resolution: a table's working
            space and how it is baked in memory.
        maxent_space, neighbours, radius, radius_scale, kernel, surface_weight,
        surface_neighbours, surface_radius, surface_stride, blend_bouguer: the settings of
            the maximum-entropy blend.

    Options left at ``None`` take the library's defaults, as the command line does.
    """

    def __init__(
        self,
        method: Optional[str] = None,
        illuminant: Any = "D65",
        observer: Any = "cie1931",
        base: Any = None,
        *,
        table: Any = None,
        **options: Any,
    ) -> None:
        if isinstance(table, Table):
            table = table._native
        elif isinstance(table, os.PathLike):
            table = os.fspath(table)
        d = _options(illuminant, observer, base, dict(options, method=method, table=table))
        self._native = _native.NativeMethod(d)
        self._names: Optional[tuple] = None
        self._sources: Optional[tuple] = None

    @property
    def method(self) -> str:
        """The method's name."""
        return self._native.kind

    @property
    def illuminant(self) -> str:
        """The illuminant's name."""
        return self._native.illuminant

    @property
    def observer(self) -> str:
        """The observer's name."""
        return self._native.observer

    @property
    def white(self) -> np.ndarray:
        """The XYZ of the perfect white reflector (Y = 1)."""
        return np.array(self._native.white)

    @property
    def base_names(self) -> Tuple[str, ...]:
        """The names of the base spectra, by the indices of :attr:`Info.blend_index`."""
        if self._names is None:
            self._names = tuple(self._native.base_names())
        return self._names

    @property
    def base_sources(self) -> Tuple[str, ...]:
        """The source set of each base spectrum (``munsell``, ``tm30``, a file, ...)."""
        if self._sources is None:
            self._sources = tuple(self._native.base_sources())
        return self._sources

    def base_spectra(self) -> np.ndarray:
        """The base spectra, ``(n, 81)``, as the method blends them; empty for tables."""
        return self._native.base_spectra()

    def __repr__(self) -> str:
        return f"Upsampler(method={self.method!r}, illuminant={self.illuminant!r}, observer={self.observer!r})"

    def _finish(self, out, lead, return_info):
        spectra, raw = out
        spectra = spectra.reshape(lead + (spectra.shape[-1],))
        return (spectra, _info(raw, lead)) if return_info else spectra

    def from_xyz(self, xyz: Any, return_info: bool = False):
        """Spectra ``(..., 81)`` for XYZ ``(..., 3)`` (white Y = 1).

        With ``return_info=True``, returns ``(spectra, Info)``.
        """
        rows, lead = _rows(xyz, "xyz")
        return self._finish(self._native.answer_xyz_rows(rows, list(lead), bool(return_info)), lead, return_info)

    def from_rgb(self, rgb: Any, space: str = "srgb", encoded: bool = False, return_info: bool = False):
        """Spectra ``(..., 81)`` for RGB ``(..., 3)`` of ``space`` (see :data:`RGB_SPACES`).

        ``encoded=False``: linear RGB (components outside [0, 1] are colours outside the
        gamut, answered like any other); ``encoded=True``: sRGB transfer-encoded values.
        """
        rows, lead = _rows(rgb, "rgb")
        out = self._native.answer_rgb_rows(rows, str(space), bool(encoded), list(lead), bool(return_info))
        return self._finish(out, lead, return_info)

    def from_hex(self, hexes: Union[str, Sequence[str]], return_info: bool = False):
        """Spectra for sRGB hex colours (``#rrggbb`` or ``#rgb``): ``(81,)`` for one string,
        ``(n, 81)`` for a list."""
        single = isinstance(hexes, str)
        items = [hexes] if single else list(hexes)
        for i, h in enumerate(items):
            if not isinstance(h, str):
                raise ValueError(f"colour {i}: expected a hex string, got {type(h).__name__}")
        lead = () if single else (len(items),)
        return self._finish(self._native.answer_hex(items, bool(return_info)), lead, return_info)

    def evaluate(
        self,
        reference_spectra: Any,
        wavelengths: Any = None,
        inside_cube: bool = False,
        ramps: int = 50,
        ramp_steps: int = 400,
        ramp_seed: int = 1,
        space: str = "srgb",
    ) -> dict:
        """The figures of ``tetraspec eval --reference``: each reference spectrum is made
        again from its colour and compared (see :func:`evaluate`)."""
        _, wl, values, _ = _spectra(reference_spectra, wavelengths, "reference spectra")
        text = self._native.evaluate(
            list(map(float, wl)), values, bool(inside_cube), int(ramps), int(ramp_steps), int(ramp_seed), str(space)
        )
        return json.loads(text)


# ---------------------------------------------------------------------------------------
# Tables.


class Table:
    """A grid or sigmoid table: constant-time lookups of linear RGB of its working space.

    Make one with :meth:`Table.bake` or :meth:`Table.load`.
    """

    def __init__(self, native: Any) -> None:
        if not isinstance(native, _native.NativeTable):
            raise TypeError("use Table.bake(...) or Table.load(path)")
        self._native = native

    @classmethod
    def bake(
        cls,
        method: str = "tetra",
        space: str = "srgb",
        resolution: Optional[int] = None,
        illuminant: Any = "D65",
        observer: Any = "cie1931",
        base: Any = None,
        **options: Any,
    ) -> "Table":
        """Bakes a table, as ``tetraspec bake``: ``method`` ``sigmoid`` (the Jakob-Hanika
        table, 64 nodes per axis by default), ``grid`` or a direct method (``tetra``,
        ``maxent``) whose constructions a grid holds (16 nodes per axis by default); the other
        options as :class:`Upsampler`'s."""
        d = _options(illuminant, observer, base, dict(options, method=method, space=space, resolution=resolution))
        return cls(_native.NativeTable.bake(d))

    @classmethod
    def load(
        cls,
        path: Union[str, os.PathLike],
        illuminant: Any = None,
        observer: Any = None,
        method: Optional[str] = None,
        space: Optional[str] = None,
    ) -> "Table":
        """Reads a table file. Its illuminant and observer are the file's own unless given
        (a table baked under an illuminant read from a file needs that illuminant again);
        ``method`` and ``space``, when given, must be the file's."""
        d = {
            "illuminant": _illuminant(illuminant),
            "observer": _observer(observer),
            "method": method,
            "space": space,
        }
        return cls(_native.NativeTable.load(os.fspath(path), d))

    def save(self, path: Union[str, os.PathLike]) -> None:
        """Writes the table file."""
        self._native.save(os.fspath(path))

    @property
    def kind(self) -> str:
        """``grid`` or ``sigmoid``."""
        return self._native.kind

    @property
    def space(self) -> str:
        """The working space whose linear RGB the lookups take."""
        return self._native.space

    @property
    def illuminant(self) -> str:
        """The illuminant the table was made for."""
        return self._native.illuminant

    @property
    def observer(self) -> str:
        """The observer the table was made for."""
        return self._native.observer

    @property
    def resolution(self) -> int:
        """Nodes per axis."""
        return self._native.resolution

    @property
    def header(self) -> dict:
        """The file header."""
        return json.loads(self._native.header_json)

    def upsampler(self) -> Upsampler:
        """The table as a method with provenance (``from_xyz``, ``from_rgb``, ...)."""
        return Upsampler(table=self)

    def __repr__(self) -> str:
        return f"Table(kind={self.kind!r}, space={self.space!r}, resolution={self.resolution}, illuminant={self.illuminant!r})"

    def values(self, rgb: Any, wavelengths: Any = None) -> np.ndarray:
        """Reflectances (float32) for linear RGB ``(..., 3)`` of the table's space, as a
        renderer looks them up (RGB outside the unit cube is clamped onto it):

        - ``wavelengths=None``: whole spectra on :data:`WAVELENGTHS`, ``(..., 81)``;
        - a number: the reflectance at that wavelength (nm), ``(...)``;
        - ``(k,)``: the same ``k`` wavelengths for every colour, ``(..., k)``;
        - ``(..., k)`` with the colours' leading shape: each colour's own wavelengths (a
          path's four hero wavelengths, say), ``(..., k)``.
        """
        try:
            a = np.asarray(rgb, dtype=np.float32)
        except (TypeError, ValueError) as e:
            raise ValueError(f"rgb: not an array of numbers ({e})") from None
        if a.ndim == 0 or a.shape[-1] != 3:
            raise ValueError(f"rgb: expected an array of shape (..., 3), got {a.shape}")
        lead = a.shape[:-1]
        rows = np.ascontiguousarray(a.reshape(-1, 3))
        if wavelengths is None:
            return self._native.spectra(rows, list(lead)).reshape(lead + (len(WAVELENGTHS),))
        wl = _floats(wavelengths, "wavelengths").astype(np.float32)
        if wl.ndim == 0:
            out = self._native.values_shared(rows, np.ascontiguousarray(wl.reshape(1)), list(lead))
            return out.reshape(lead)
        if wl.ndim == 1:
            out = self._native.values_shared(rows, np.ascontiguousarray(wl), list(lead))
            return out.reshape(lead + (wl.shape[0],))
        if wl.shape[:-1] == lead:
            k = wl.shape[-1]
            out = self._native.values_per_row(rows, np.ascontiguousarray(wl.reshape(-1, k)), list(lead))
            return out.reshape(lead + (k,))
        raise ValueError(
            f"wavelengths: shape {wl.shape} is neither (k,) nor the colours' leading shape {lead} plus (k,)"
        )


# ---------------------------------------------------------------------------------------
# Colorimetry.


def read_spectra(path: Union[str, os.PathLike]) -> Tuple[list, np.ndarray]:
    """The spectra of a CSV file (a wavelength column and one column per spectrum, or one row
    per spectrum), resampled onto :data:`WAVELENGTHS`: ``(names, (n, 81) array)``."""
    return _native.read_spectra(os.fspath(path))


def xyz(spectra: Any, illuminant: Any = "D65", observer: Any = "cie1931", wavelengths: Any = None) -> np.ndarray:
    """XYZ ``(..., 3)`` (white Y = 1) of reflectances ``(..., 81)`` on :data:`WAVELENGTHS`
    (or ``(..., m)`` on ``wavelengths``, resampled; or colour objects)."""
    lead, wl, values, _ = _spectra(spectra, wavelengths, "spectra")
    d = {"illuminant": _illuminant(illuminant), "observer": _observer(observer)}
    out = _native.xyz(list(map(float, wl)), values, d)
    return out.reshape(tuple(lead) + (3,))


def lab(xyz: Any, illuminant: Any = "D65", observer: Any = "cie1931") -> np.ndarray:
    """CIELAB ``(..., 3)`` of XYZ ``(..., 3)``, relative to the illuminant's white (Y = 1)."""
    rows, lead = _rows(xyz, "xyz")
    d = {"illuminant": _illuminant(illuminant), "observer": _observer(observer)}
    return _native.lab(rows, list(lead), d).reshape(lead + (3,))


def delta_e2000(lab1: Any, lab2: Any) -> np.ndarray:
    """CIEDE2000 between CIELAB colours ``(..., 3)`` (broadcast against each other)."""
    a, b = _floats(lab1, "lab1"), _floats(lab2, "lab2")
    try:
        a, b = np.broadcast_arrays(a, b)
    except ValueError:
        raise ValueError(f"lab1 {a.shape} and lab2 {b.shape} do not broadcast") from None
    ra, lead = _rows(a, "lab1")
    rb, _ = _rows(b, "lab2")
    return _native.delta_e2000(ra, rb, list(lead)).reshape(lead)


def evaluate(
    reference_spectra: Any,
    method: str = "tetra",
    illuminant: Any = "D65",
    observer: Any = "cie1931",
    base: Any = None,
    *,
    wavelengths: Any = None,
    inside_cube: bool = False,
    ramps: int = 50,
    ramp_steps: int = 400,
    ramp_seed: int = 1,
    table: Any = None,
    **options: Any,
) -> dict:
    """The figures of ``tetraspec eval --reference FILE --json``: each reference reflectance
    (an ``(n, 81)`` array, a CSV path, or colour objects) is made again by ``method`` from its
    colour, and compared (spectral RMSE over 400-700 nm, round-trip and metamerism CIEDE2000,
    the steps that answered), plus the smoothness along seeded ramps unless ``ramps=0``.

    Returns ``{"method", "report", "smoothness"}`` as the command line's JSON has them.
    """
    space = options.get("space") or "srgb"
    up = Upsampler(method, illuminant, observer, base, table=table, **options)
    return up.evaluate(reference_spectra, wavelengths, inside_cube, ramps, ramp_steps, ramp_seed, space)


def to_colour(spectra: Any, wavelengths: Any = None, name: str = "tetraspec", labels: Optional[Sequence[str]] = None):
    """Spectra as colour-science objects: a ``SpectralDistribution`` for one spectrum
    ``(81,)``, a ``MultiSpectralDistributions`` for ``(..., 81)`` (rows flattened, labelled
    by their index unless ``labels`` is given). Needs colour-science."""
    import colour

    values = _floats(spectra, "spectra")
    wl = WAVELENGTHS if wavelengths is None else _floats(wavelengths, "wavelengths").ravel()
    if values.ndim == 0 or values.shape[-1] != len(wl):
        raise ValueError(f"spectra: the last axis must have {len(wl)} values, got shape {values.shape}")
    if values.ndim == 1:
        return colour.SpectralDistribution(dict(zip(wl.tolist(), values.tolist())), name=name)
    flat = values.reshape(-1, len(wl))
    if labels is None:
        labels = [str(i) for i in range(flat.shape[0])]
    if len(labels) != flat.shape[0]:
        raise ValueError(f"labels: {len(labels)} labels for {flat.shape[0]} spectra")
    return colour.MultiSpectralDistributions(flat.T, wl, name=name, labels=list(labels))
