"""lotus: low-thrust trajectory optimisation and trade studies, from Python.

The compiled part (lotus._lotus, python/src/) calls lotus's C++ code: the batch engine for
propagate() and fly_batch(), the commands of the `lotus` command line for run_scenario(),
run_sweep(), run_pareto(), run_gto_geo_front() and run_batch_file(). This file only shapes
arrays (broadcasting scalars to one value per case). Units are in the names: km, s, kg, deg, N.
A bad value raises ValueError with lotus's message (the field, the value and what is valid).
The GIL is released while lotus computes; a progress callback, progress(line: str), is called on
the calling thread with the GIL held.
"""
import numpy as _np

from . import _lotus
from ._lotus import (  # noqa: F401
    FORCE_PRESETS,
    G0_M_S2,
    MU_EARTH_KM3_S2,
    MU_VALLADO_KM3_S2,
    OUTCOMES,
    RE_EARTH_KM,
    __version__,
    force_preset,
    plot_python,
    read_oem,
    run_batch_file,
    run_gto_geo_front,
    run_pareto,
    run_scenario,
    run_sweep,
    tle_state,
)

__all__ = [
    "FORCE_PRESETS", "G0_M_S2", "MU_EARTH_KM3_S2", "MU_VALLADO_KM3_S2", "OUTCOMES", "RE_EARTH_KM",
    "__version__", "cartesian_to_keplerian", "cartesian_to_mee", "fly_batch", "force_preset",
    "keplerian_to_cartesian", "keplerian_to_mee", "mee_to_cartesian", "mee_to_keplerian",
    "plot_python", "propagate", "read_oem", "run_batch_file", "run_gto_geo_front", "run_pareto",
    "run_scenario", "run_sweep", "tle_state",
]


def _columns(*values):
    """Broadcast to 1-D float arrays of one length; also returns whether all were scalars."""
    arrays = [_np.asarray(v, dtype=float) for v in values]
    scalar = all(a.ndim == 0 for a in arrays)
    try:
        b = _np.broadcast_arrays(*arrays)
    except ValueError as e:
        raise ValueError(f"lotus: the inputs do not broadcast to one shape: {e}") from None
    return [_np.ascontiguousarray(x, dtype=float).reshape(-1) for x in b], scalar


def _unbatch(d, scalar):
    return {k: float(v[0]) for k, v in d.items()} if scalar else d


def _states(state):
    s = _np.asarray(state, dtype=float)
    if s.ndim == 1:
        return _np.ascontiguousarray(s.reshape(1, -1)), True
    return _np.ascontiguousarray(s), False


def keplerian_to_cartesian(a_km, e, i_deg, raan_deg=0.0, argp_deg=0.0, ta_deg=0.0,
                           mu_km3_s2=MU_EARTH_KM3_S2):
    """Classical elements -> Cartesian state [x, y, z km, vx, vy, vz km/s] (Vallado Algorithm 10).

    Scalars give an array of shape (6,), arrays (broadcast together) shape (N, 6)."""
    cols, scalar = _columns(a_km, e, i_deg, raan_deg, argp_deg, ta_deg)
    out = _lotus._keplerian_to_cartesian(*cols, mu_km3_s2)
    return out[0] if scalar else out


def cartesian_to_keplerian(state, mu_km3_s2=MU_EARTH_KM3_S2):
    """Cartesian state(s), shape (6,) or (N, 6) -> dict a_km, e, i_deg, raan_deg, argp_deg, ta_deg
    (Vallado Algorithm 9; the conventions at e = 0 and i = 0 of core/elements/elements.hpp)."""
    s, single = _states(state)
    return _unbatch(_lotus._cartesian_to_keplerian(s, mu_km3_s2), single)


def cartesian_to_mee(state, mu_km3_s2=MU_EARTH_KM3_S2, retrograde=False):
    """Cartesian state(s) -> modified equinoctial elements p_km, f, g, h, k, L_deg (Walker et al. 1985)."""
    s, single = _states(state)
    return _unbatch(_lotus._cartesian_to_mee(s, mu_km3_s2, retrograde), single)


def mee_to_cartesian(p_km, f, g, h, k, L_deg, mu_km3_s2=MU_EARTH_KM3_S2, retrograde=False):
    """Modified equinoctial elements -> Cartesian state, shape (6,) or (N, 6)."""
    cols, scalar = _columns(p_km, f, g, h, k, L_deg)
    out = _lotus._mee_to_cartesian(*cols, mu_km3_s2, retrograde)
    return out[0] if scalar else out


def keplerian_to_mee(a_km, e, i_deg, raan_deg=0.0, argp_deg=0.0, ta_deg=0.0, retrograde=False):
    """Classical -> modified equinoctial elements (dict p_km, f, g, h, k, L_deg)."""
    cols, scalar = _columns(a_km, e, i_deg, raan_deg, argp_deg, ta_deg)
    return _unbatch(_lotus._keplerian_to_mee(*cols, retrograde), scalar)


def mee_to_keplerian(p_km, f, g, h, k, L_deg, retrograde=False):
    """Modified equinoctial -> classical elements (dict a_km, e, i_deg, raan_deg, argp_deg, ta_deg)."""
    cols, scalar = _columns(p_km, f, g, h, k, L_deg)
    return _unbatch(_lotus._mee_to_keplerian(*cols, retrograde), scalar)


def propagate(states, duration_s, *, epoch_utc="2022-01-20T06:15:00Z", mass_kg=12.0, forces="j2",
              gravity="egm96", drag="none", cd=2.2, cr=1.3, area_m2=0.06, sun=False, moon=False,
              srp=False, integrator="dop853", rtol=1e-12, atol=1e-12, step_s=10.0,
              record_every_s=0.0, threads=0, progress=None):
    """Propagate N states (N x 6: km, km/s) for duration_s (scalar or one per state) through the
    batch engine (core/batch) on SIMD lanes and threads, with the force model and integrator of
    `lotus propagate` (the same options, the same defaults; a state gives bit for bit what
    `lotus propagate --state ...` gives). epoch_utc and mass_kg: one for all or one per state.

    Returns a dict of arrays: t_s (N,), state (N, 6), mass_kg, outcome (codes, see OUTCOMES),
    status (names), steps, rejected, and samples (with record_every_s > 0: per state a dict of
    t_s, state, mass_kg at t0 + k record_every_s and at the end; else None)."""
    s = _np.ascontiguousarray(_np.atleast_2d(_np.asarray(states, dtype=float)))
    n = s.shape[0]
    dur = _np.ascontiguousarray(_np.broadcast_to(_np.asarray(duration_s, dtype=float), (n,)))
    mass = _np.ascontiguousarray(_np.broadcast_to(_np.asarray(mass_kg, dtype=float), (n,)))
    epochs = [epoch_utc] * n if isinstance(epoch_utc, str) else [str(e) for e in epoch_utc]
    return _lotus._propagate(s, dur, mass, epochs, forces, gravity, drag, cd, cr, area_m2, sun, moon,
                             srp, integrator, rtol, atol, step_s, record_every_s, threads, progress)


def fly_batch(cases, defaults=None, *, threads=0, errors="raise", progress=None, chunk_cases=0):
    """Fly guided (or coasting) cases through the code of `lotus batch`.

    cases: a dict of columns keyed by the case file's keys (studies/batch/batch_file.hpp), dotted
    for sub-tables: "law", "keplerian.a_km", "thruster.thrust_n", "thruster.isp_s",
    "spacecraft.mass_kg", "qlaw.weights.f", "dag.a_km.value", ... A column is one value for every
    case or a list / array with one value per case (None leaves the key out for that case; for
    "cartesian_km_km_s" an N x 6 array). defaults: the same keys (or nested dicts) for the file's
    [defaults]. The columns become a case file that the command's own reader validates (the same
    checks and messages) and run_batch flies (the same grouping on SIMD lanes), so a case gives
    bit for bit what `lotus batch` gives.

    errors: "raise" (ValueError for the first bad case) or "status" (the case's row says
    "input_error" and its "error" holds the message). progress(line) is called after each chunk
    of chunk_cases cases (0: about a twentieth; chunks do not change any result).

    Returns a dict: name, status, law, scheme, error (lists); outcome (codes, OUTCOMES; -1 for an
    input error), group, steps, rejected, t_s, tof_s, propellant_kg, dv_m_s, final_state (N, 6),
    final_mass_kg, final_a_km, final_e, final_i_deg, final_raan_deg, final_argp_deg,
    final_ta_deg (arrays); samples (per case a dict of arrays or None); groups; case_file (the
    TOML text flown)."""
    return _lotus._fly_batch(cases, defaults, threads, errors, progress, chunk_cases)
