from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
DESCRIPTORS: Tuple[str, ...]
BASELINE_KEYWORDS: Tuple[str, ...]
REFINEMENTS: Tuple[str, ...]

class AsmwError(Exception): ...
class MeshError(AsmwError): ...
class DescriptorError(AsmwError): ...
class MatchError(AsmwError): ...

_Path = Union[str, PathLike]
_Floats = npt.ArrayLike
_Ints = npt.ArrayLike
F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]

def read_mesh(path: _Path) -> Tuple[F64, I64]: ...
def write_mesh(path: _Path, V: _Floats, F: _Ints) -> None: ...
def describe(
    V: _Floats, F: _Ints, descriptor: str = "asmwd", *, k: int = 200,
    alpha: Union[float, Sequence[float]] = 10.0, angles: int = 8, scales: int = 5,
    e_low: Optional[float] = None, angle_range: str = "half", area_weighted_delta: bool = False,
    threads: int = 0, tol: float = 1e-10, dimensions: int = 48, smoothing_rings: int = 2,
    columns: str = "area-rms", vertex_areas: str = "voronoi",
    wft_taus: Optional[Sequence[float]] = None, wft_functions: Optional[Sequence[str]] = None,
    awft_taus: Optional[Sequence[float]] = None, awft_alphas: Optional[Sequence[float]] = None,
    awft_angles: Optional[int] = None, awft_functions: Optional[Sequence[str]] = None,
    awft_scaling: Optional[str] = None, dep_deltas: Optional[Sequence[float]] = None,
    dep_c: Optional[float] = None, dep_memory_budget: Optional[int] = None,
    memory_limit: Optional[int] = None,
) -> F64: ...
def describe_all(
    V: _Floats, F: _Ints, descriptors: Sequence[str] = ("asmwd",), *, k: int = 200,
    alpha: Union[float, Sequence[float]] = 10.0, angles: int = 8, scales: int = 5,
    e_low: Optional[float] = None, angle_range: str = "half", area_weighted_delta: bool = False,
    threads: int = 0, tol: float = 1e-10, dimensions: int = 48, smoothing_rings: int = 2,
    columns: str = "area-rms", vertex_areas: str = "voronoi",
    wft_taus: Optional[Sequence[float]] = None, wft_functions: Optional[Sequence[str]] = None,
    awft_taus: Optional[Sequence[float]] = None, awft_alphas: Optional[Sequence[float]] = None,
    awft_angles: Optional[int] = None, awft_functions: Optional[Sequence[str]] = None,
    awft_scaling: Optional[str] = None, dep_deltas: Optional[Sequence[float]] = None,
    dep_c: Optional[float] = None, dep_memory_budget: Optional[int] = None,
    memory_limit: Optional[int] = None,
) -> Dict[str, F64]: ...
def spectrum(
    V: _Floats, F: _Ints, k: int = 200, alpha: float = 0.0, theta: float = 0.0, *,
    tol: float = 1e-10,
) -> Tuple[F64, F64, F64]: ...
def match(desc_src: _Floats, desc_tgt: _Floats) -> I64: ...
def dense_map(
    V_src: _Floats, F_src: _Ints, desc_src: _Floats, V_tgt: _Floats, F_tgt: _Ints,
    desc_tgt: _Floats, refine: str = "fmap-zoomout", *, k_fit: int = 30, k_init: int = 20,
    k_final: int = 100, step: int = 5, orientation_weight: Optional[float] = None,
    samples: int = 2000, mirror: Optional[Sequence[int]] = None, second_fit: int = 20,
    trust: Optional[float] = None, nearest_opinion: bool = True, discrete_opinion: bool = True,
    joint_choice: bool = True, doubt: Optional[float] = None, coarse: int = 5000, coarse_above: int = 10000,
    bcicp_iterations: Optional[int] = None, bcicp_polish_below: Optional[float] = None, candidates: bool = False,
) -> Union[I64, Tuple[I64, List[Tuple[str, float, I64]]]]: ...
def mirror_columns(
    descriptor: str = "asmwd", *, alpha: Union[float, Sequence[float]] = 10.0, angles: int = 8,
    scales: int = 5, angle_range: str = "half", dimensions: int = 48, **baseline_recipes: Any,
) -> I64: ...
def functional_map(V_src: _Floats, F_src: _Ints, desc_src: _Floats, V_tgt: _Floats,
                   F_tgt: _Ints, desc_tgt: _Floats, *, k_fit: int = 30, **kw: Any) -> I64: ...
def zoomout(V_src: _Floats, F_src: _Ints, desc_src: _Floats, V_tgt: _Floats, F_tgt: _Ints,
            desc_tgt: _Floats, *, k_init: int = 20, k_final: int = 100, step: int = 5,
            **kw: Any) -> I64: ...
def refine(V_src: _Floats, F_src: _Ints, desc_src: _Floats, V_tgt: _Floats, F_tgt: _Ints,
           desc_tgt: _Floats, method: str = "best", **kw: Any) -> I64: ...
def geodesics(V: _Floats, F: _Ints, sources: _Ints, *, time_factor: float = 1.0) -> F64: ...
def geodesic_errors(V_tgt: _Floats, F_tgt: _Ints, predicted: _Ints, truth: _Ints) -> F64: ...
def evaluate(errors: _Floats, symmetric: Optional[_Floats] = None,
             ranks: Optional[_Ints] = None) -> Dict[str, Any]: ...
def area(V: _Floats, F: _Ints) -> float: ...
def synthetic_bodies(subjects: int = 1, poses: int = 2, levels: int = 2,
                     seed: int = 2019) -> List[Tuple[F64, I64]]: ...
