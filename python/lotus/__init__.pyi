# Type stubs of the lotus package (python/lotus/__init__.py and its compiled part lotus._lotus).
# python/tests/test_stubs.py checks that every public name here exists in the module and that
# every public name of the module is here.
from typing import Any, Callable, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
Progress = Optional[Callable[[str], Any]]

__version__: str
FORCE_PRESETS: tuple[str, ...]
G0_M_S2: float
MU_EARTH_KM3_S2: float
MU_VALLADO_KM3_S2: float
RE_EARTH_KM: float
OUTCOMES: dict[int, str]

def keplerian_to_cartesian(a_km: ArrayLike, e: ArrayLike, i_deg: ArrayLike, raan_deg: ArrayLike = ...,
                           argp_deg: ArrayLike = ..., ta_deg: ArrayLike = ...,
                           mu_km3_s2: float = ...) -> FloatArray: ...
def cartesian_to_keplerian(state: ArrayLike, mu_km3_s2: float = ...) -> dict[str, Any]: ...
def cartesian_to_mee(state: ArrayLike, mu_km3_s2: float = ..., retrograde: bool = ...) -> dict[str, Any]: ...
def mee_to_cartesian(p_km: ArrayLike, f: ArrayLike, g: ArrayLike, h: ArrayLike, k: ArrayLike, L_deg: ArrayLike,
                     mu_km3_s2: float = ..., retrograde: bool = ...) -> FloatArray: ...
def keplerian_to_mee(a_km: ArrayLike, e: ArrayLike, i_deg: ArrayLike, raan_deg: ArrayLike = ...,
                     argp_deg: ArrayLike = ..., ta_deg: ArrayLike = ..., retrograde: bool = ...) -> dict[str, Any]: ...
def mee_to_keplerian(p_km: ArrayLike, f: ArrayLike, g: ArrayLike, h: ArrayLike, k: ArrayLike, L_deg: ArrayLike,
                     retrograde: bool = ...) -> dict[str, Any]: ...

def force_preset(name: str, epoch_utc: str = ..., cd: float = ..., drag_area_m2: float = ..., cr: float = ...,
                 srp_area_m2: float = ..., hpop_degree: int = ...) -> dict[str, Any]: ...
def tle_state(text: str, at_utc: str = ...) -> dict[str, Any]: ...

def propagate(states: ArrayLike, duration_s: ArrayLike, *, epoch_utc: Union[str, Sequence[str]] = ...,
              mass_kg: ArrayLike = ..., forces: str = ..., gravity: str = ..., drag: str = ..., cd: float = ...,
              cr: float = ..., area_m2: float = ..., sun: bool = ..., moon: bool = ..., srp: bool = ...,
              integrator: str = ..., rtol: float = ..., atol: float = ..., step_s: float = ...,
              record_every_s: float = ..., threads: int = ..., progress: Progress = ...) -> dict[str, Any]: ...
def fly_batch(cases: Mapping[str, Any], defaults: Optional[Mapping[str, Any]] = ..., *, threads: int = ...,
              errors: str = ..., progress: Progress = ..., chunk_cases: int = ...) -> dict[str, Any]: ...

def run_scenario(file: str, out_dir: str, forces: Optional[str] = ..., compare: bool = ..., plots: bool = ...,
                 overwrite: bool = ..., progress: Progress = ...) -> dict[str, Any]: ...
def run_sweep(file: str, out_dir: str, threads: Optional[int] = ..., overwrite: bool = ...,
              progress: Progress = ...) -> dict[str, Any]: ...
def run_pareto(file: str, out_dir: str, forces: Optional[str] = ..., laws: Sequence[str] = ..., population: int = ...,
               generations: int = ..., seed: int = ..., eps_points: int = ..., eps_evaluations: int = ...,
               hv_reference: Optional[tuple[float, float]] = ..., qlaw_node: str = ..., thrust_n: str = ...,
               start_delay_days: str = ..., threads: int = ..., plots: bool = ..., overwrite: bool = ...,
               progress: Progress = ...) -> dict[str, Any]: ...
def run_gto_geo_front(out_dir: str, population: int = ..., generations: int = ..., seed: int = ...,
                      step_deg: float = ..., adaptive_check: bool = ..., threads: int = ..., plots: bool = ...,
                      overwrite: bool = ..., progress: Progress = ...) -> dict[str, Any]: ...
def run_batch_file(file: str, out_dir: str, threads: int = ..., overwrite: bool = ...,
                   progress: Progress = ...) -> dict[str, Any]: ...
def plot_python() -> str: ...
def read_oem(path: str) -> dict[str, Any]: ...
