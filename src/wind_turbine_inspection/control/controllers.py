"""The paper's controllers as pure functions, in the style of rpg_quadrotor_control's
PositionController::run(state, reference, params): P on altitude, PI on yaw, PI on the horizontal
position, each saturated, the PIs with conditional-integration anti-windup (the integral grows only
while neither the proportional term nor the output is saturated in the direction of the error, so
it learns steady disturbances near the setpoint and not the approach) and a clamped integral."""

from __future__ import annotations

import dataclasses
import math
from typing import Optional

import numpy as np

from wind_turbine_inspection.control.gains import PGains, PIGains


def _clamp(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


def p_control(error: float, gains: PGains) -> float:
    return _clamp(gains.kp * error, gains.limit)


@dataclasses.dataclass(frozen=True)
class PIState:
    integral: float = 0.0  # error-seconds


def pi_control(error: float, state: PIState, gains: PIGains, dt: float):
    """(output, next state) of one step; non-finite errors give zero output and keep the state."""
    if not (math.isfinite(error) and math.isfinite(dt)) or dt < 0:
        return 0.0, state
    integral = state.integral
    raw = gains.kp * error
    proportional = _clamp(raw, gains.p_limit)
    unsaturated = proportional + gains.ki * integral
    # conditional integration: not while cruising, nor pushing the output further into saturation
    if abs(raw) < gains.p_limit and (abs(unsaturated) < gains.limit or unsaturated * error < 0):
        integral += error * dt
    if gains.ki > 0:
        bound = gains.integral_limit / gains.ki
        integral = max(-bound, min(bound, integral))
    output = _clamp(proportional + gains.ki * integral, gains.limit)
    return output, PIState(integral)


@dataclasses.dataclass(frozen=True)
class VectorPIState:
    integral: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(2))


def pi_control_2d(error: np.ndarray, state: VectorPIState, gains: PIGains, dt: float, stalled: bool = False,
                  across: Optional[np.ndarray] = None, learn: bool = True):
    """The horizontal PI on a 2-vector error: saturates the vector's norm, so the direction is kept.

    While the proportional part cruises (saturated) the integral is frozen, so a long leg does not
    wind it up, unless `stalled`: the drone makes no headway (a wind stronger than the cruise
    command), and only the integral can give it more. `across`, the part of the error across the
    leg flown, is integrated while cruising too: a cross wind is no step to wind up on. `learn`
    False: the integral is used as it is and not changed."""
    error = np.asarray(error, dtype=float)
    if not (np.all(np.isfinite(error)) and math.isfinite(dt)) or dt < 0:
        return np.zeros(2), state
    integral = state.integral.copy()
    proportional = gains.kp * error
    cruising = np.linalg.norm(proportional) >= gains.p_limit
    if cruising:
        proportional *= gains.p_limit / np.linalg.norm(proportional)
    unsaturated = proportional + gains.ki * integral
    free = error if (stalled or not cruising) else (None if across is None else np.asarray(across, dtype=float))
    if learn and free is not None and np.all(np.isfinite(free)) and (
            np.linalg.norm(unsaturated) < gains.limit or float(unsaturated @ free) < 0):
        integral += free * dt
    if gains.ki > 0:
        bound = gains.integral_limit / gains.ki
        norm = np.linalg.norm(integral)
        if norm > bound:
            integral *= bound / norm
    output = proportional + gains.ki * integral
    norm = np.linalg.norm(output)
    if norm > gains.limit:
        output *= gains.limit / norm
    return output, VectorPIState(integral)
