"""The continuum theory (colony-theory's ``predict``) from Python."""

from __future__ import annotations

import json
from typing import Any, Dict, Optional, Tuple

from . import _colony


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
) -> Dict[str, Any]:
    """Predict a strip's profiles, speed and phase from bulk numbers, as ``colony
    theory`` does. Inputs are in simulation units (σ = ε = m = 1, time τ): homeostatic
    pressure ``p_h`` (ε/σ²), density ``rho`` (1/σ²), growth response ``kappa``, friction
    per particle ``gamma`` (m/τ), ``k_a`` (1/τ); ``speed`` = (V, error) and ``dk_dx``
    in σ/τ. Returns the theory.json document as a dict (its velocities in σ·k_a, as the
    paper) with ``"table"`` (main model) and ``"delta_table"``: dicts of numpy arrays
    ``x_minus_x0``, ``p_x``, ``v``.
    """
    doc, main, delta = _colony.theory_predict(
        p_h, rho, kappa, gamma, k_a, v0, p_h_error, rho_error, kappa_error,
        speed, dk_dx, x0, dx, depth, points, label,
    )
    out = json.loads(doc)
    out["table"] = main
    out["delta_table"] = delta
    return out
