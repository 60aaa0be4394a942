"""The continuum theory (colony-theory's ``predict``) from Python."""

from __future__ import annotations

import json
import re
from typing import Any, Dict, Mapping, Optional, Tuple, Union

from . import _colony

# SI factors of the units a physical scale may be given in.
_UNITS = {
    "m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "μm": 1e-6, "nm": 1e-9,
    "s": 1.0, "min": 60.0, "h": 3600.0, "d": 86400.0,
    "J": 1.0, "pJ": 1e-12, "fJ": 1e-15,
}
_KEYS = {"sigma": "m", "inv_ka": "s", "epsilon": "J", "height": "m"}


def _si(key: str, value: Union[str, float]) -> float:
    """A scale in SI units from a number (SI) or a string with a unit ("20um", "120h")."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*([A-Za-zµμ]*)\s*", str(value))
    unit = m.group(2) if m else ""
    if not m or (unit and unit not in _UNITS):
        raise ValueError(
            f"physical[{key!r}] = {value!r}: a number in SI units or a number with one of "
            f"the units {', '.join(sorted(_UNITS))}"
        )
    factor = _UNITS[unit] if unit else 1.0
    if unit and not unit.endswith(_KEYS[key]) and not (_KEYS[key] == "s" and unit in ("min", "h", "d")):
        raise ValueError(f"physical[{key!r}] = {value!r}: {key} is measured in {_KEYS[key]}")
    return float(m.group(1)) * factor


def _physical(p: Optional[Mapping[str, Any]]):
    if p is None:
        return None
    unknown = set(p) - set(_KEYS)
    if unknown:
        raise ValueError(f"physical: unknown key(s) {sorted(unknown)}; the keys are {sorted(_KEYS)}")
    missing = [k for k in ("sigma", "inv_ka", "epsilon") if k not in p]
    if missing:
        raise ValueError(f"physical: missing {missing} (sigma, inv_ka and epsilon are needed)")
    h = p.get("height")
    return (
        _si("sigma", p["sigma"]),
        _si("inv_ka", p["inv_ka"]),
        _si("epsilon", p["epsilon"]),
        None if h is None else _si("height", h),
    )


def predict(
    p_h: float,
    rho: float,
    kappa: float,
    gamma: float,
    k_a: float,
    *,
    v0: float = 0.0,
    p_h_error: Optional[float] = None,
    rho_error: Optional[float] = None,
    kappa_error: Optional[float] = None,
    speed: Optional[Tuple[float, float]] = None,
    dk_dx: Optional[float] = None,
    x0: Optional[float] = None,
    dx: Optional[float] = None,
    depth: Optional[float] = None,
    points: int = 401,
    label: str = "python",
    physical: Optional[Mapping[str, Any]] = None,
) -> Dict[str, Any]:
    """Predict a strip's profiles, speed and phase from bulk numbers, as ``colony
    theory`` does. Inputs are in simulation units (σ = ε = m = 1, time τ): homeostatic
    pressure ``p_h`` (ε/σ²), density ``rho`` (1/σ²), growth response ``kappa``, friction
    per particle ``gamma`` (m/τ), ``k_a`` (1/τ); ``speed`` = (V, error) and ``dk_dx``
    in σ/τ. Returns the theory.json document as a dict (its velocities in σ·k_a, as the
    paper) with ``"table"`` (main model) and ``"delta_table"``: dicts of numpy arrays
    ``x_minus_x0``, ``p_x``, ``v``.

    ``physical`` gives the scales of ``colony theory --physical``: ``sigma`` (cell size),
    ``inv_ka`` (turnover time 1/k_a), ``epsilon`` (adhesion energy) and optionally
    ``height`` (for 3D stresses), each a number in SI units or a string with a unit,
    e.g. ``{"sigma": "20um", "inv_ka": "120h", "epsilon": "2e-12J"}``; the result then
    has a ``"physical"`` block (speeds in µm/h, stresses in mN/m, the motility speed).
    """
    doc, main, delta = _colony.theory_predict(
        p_h, rho, kappa, gamma, k_a, v0, p_h_error, rho_error, kappa_error,
        speed, dk_dx, x0, dx, depth, points, label, _physical(physical),
    )
    out = json.loads(doc)
    out["table"] = main
    out["delta_table"] = delta
    return out
