"""Type stubs of tetraspec: reflectance spectra from colours, on numpy arrays."""

import os
from dataclasses import dataclass
from typing import Any, Literal, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

_Path = Union[str, os.PathLike]
_Colours = npt.ArrayLike
# A built-in name or CSV file; 81 values on WAVELENGTHS; (wavelengths, values); or a colour
# SpectralDistribution.
_Illuminant = Any
# "cie1931" / "cie1964", or their colour-matching functions (colour MultiSpectralDistributions
# or an (81, 3) array).
_Observer = Any
# An (..., m) array (on WAVELENGTHS unless wavelengths= is given), a CSV path, or colour
# SpectralDistribution / MultiSpectralDistributions.
_Spectra = Any

WAVELENGTHS: np.ndarray
ILLUMINANTS: Tuple[str, ...]
RGB_SPACES: Tuple[str, ...]
METHODS: Tuple[str, ...]

def threads() -> int: ...

@dataclass(frozen=True)
class Info:
    status: np.ndarray
    step: np.ndarray
    delta_e2000: np.ndarray
    input_xyz: np.ndarray
    output_xyz: np.ndarray
    blend_index: np.ndarray
    blend_weight: np.ndarray

class Upsampler:
    def __init__(
        self,
        method: Optional[str] = ...,
        illuminant: _Illuminant = ...,
        observer: _Observer = ...,
        base: Any = ...,
        *,
        table: Union["Table", _Path, None] = ...,
        default_base: Optional[bool] = ...,
        bouguer: Optional[str] = ...,
        bouguer_lengths: Optional[Sequence[float]] = ...,
        construction_space: Optional[str] = ...,
        surface_spectra: Optional[int] = ...,
        surface_steepness: Optional[float] = ...,
        fallback: Optional[bool] = ...,
        space: Optional[str] = ...,
        grid_resolution: Optional[int] = ...,
        grid_construction: Optional[str] = ...,
        sigmoid_resolution: Optional[int] = ...,
        maxent_space: Optional[str] = ...,
        neighbours: Optional[int] = ...,
        radius: Optional[float] = ...,
        radius_scale: Optional[str] = ...,
        kernel: Optional[str] = ...,
        surface_weight: Optional[float] = ...,
        surface_neighbours: Optional[int] = ...,
        surface_radius: Optional[float] = ...,
        surface_stride: Optional[int] = ...,
        blend_bouguer: Optional[bool] = ...,
    ) -> None: ...
    @property
    def method(self) -> str: ...
    @property
    def illuminant(self) -> str: ...
    @property
    def observer(self) -> str: ...
    @property
    def white(self) -> np.ndarray: ...
    @property
    def base_names(self) -> Tuple[str, ...]: ...
    @property
    def base_sources(self) -> Tuple[str, ...]: ...
    def base_spectra(self) -> np.ndarray: ...
    @overload
    def from_xyz(self, xyz: _Colours, return_info: Literal[False] = ...) -> np.ndarray: ...
    @overload
    def from_xyz(self, xyz: _Colours, return_info: Literal[True]) -> Tuple[np.ndarray, Info]: ...
    @overload
    def from_rgb(
        self, rgb: _Colours, space: str = ..., encoded: bool = ..., return_info: Literal[False] = ...
    ) -> np.ndarray: ...
    @overload
    def from_rgb(
        self, rgb: _Colours, space: str = ..., encoded: bool = ..., *, return_info: Literal[True]
    ) -> Tuple[np.ndarray, Info]: ...
    @overload
    def from_hex(self, hexes: Union[str, Sequence[str]], return_info: Literal[False] = ...) -> np.ndarray: ...
    @overload
    def from_hex(self, hexes: Union[str, Sequence[str]], return_info: Literal[True]) -> Tuple[np.ndarray, Info]: ...
    def evaluate(
        self,
        reference_spectra: _Spectra,
        wavelengths: Optional[npt.ArrayLike] = ...,
        inside_cube: bool = ...,
        ramps: int = ...,
        ramp_steps: int = ...,
        ramp_seed: int = ...,
        space: str = ...,
    ) -> dict[str, Any]: ...

class Table:
    @classmethod
    def bake(
        cls,
        method: str = ...,
        space: str = ...,
        resolution: Optional[int] = ...,
        illuminant: _Illuminant = ...,
        observer: _Observer = ...,
        base: Any = ...,
        **options: Any,
    ) -> "Table": ...
    @classmethod
    def load(
        cls,
        path: _Path,
        illuminant: _Illuminant = ...,
        observer: _Observer = ...,
        method: Optional[str] = ...,
        space: Optional[str] = ...,
    ) -> "Table": ...
    def save(self, path: _Path) -> None: ...
    @property
    def kind(self) -> str: ...
    @property
    def space(self) -> str: ...
    @property
    def illuminant(self) -> str: ...
    @property
    def observer(self) -> str: ...
    @property
    def resolution(self) -> int: ...
    @property
    def header(self) -> dict[str, Any]: ...
    def upsampler(self) -> Upsampler: ...
    def values(self, rgb: _Colours, wavelengths: Optional[npt.ArrayLike] = ...) -> np.ndarray: ...

def read_spectra(path: _Path) -> Tuple[list[str], np.ndarray]: ...
def xyz(
    spectra: _Spectra, illuminant: _Illuminant = ..., observer: _Observer = ..., wavelengths: Optional[npt.ArrayLike] = ...
) -> np.ndarray: ...
def lab(xyz: _Colours, illuminant: _Illuminant = ..., observer: _Observer = ...) -> np.ndarray: ...
def delta_e2000(lab1: _Colours, lab2: _Colours) -> np.ndarray: ...
def evaluate(
    reference_spectra: _Spectra,
    method: str = ...,
    illuminant: _Illuminant = ...,
    observer: _Observer = ...,
    base: Any = ...,
    *,
    wavelengths: Optional[npt.ArrayLike] = ...,
    inside_cube: bool = ...,
    ramps: int = ...,
    ramp_steps: int = ...,
    ramp_seed: int = ...,
    table: Union[Table, _Path, None] = ...,
    **options: Any,
) -> dict[str, Any]: ...
def to_colour(
    spectra: npt.ArrayLike, wavelengths: Optional[npt.ArrayLike] = ..., name: str = ..., labels: Optional[Sequence[str]] = ...
) -> Any: ...
