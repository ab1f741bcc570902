"""One flying-state vocabulary over the drivers' different state codes."""

from __future__ import annotations

import enum
from typing import Mapping, Sequence


class FlyingState(enum.Enum):
    LANDED = "landed"
    TAKING_OFF = "taking_off"
    HOVERING = "hovering"
    FLYING = "flying"
    LANDING = "landing"
    EMERGENCY = "emergency"
    UNKNOWN = "unknown"

    @property
    def airborne(self) -> bool:
        """In the air and taking commands."""
        return self in (FlyingState.HOVERING, FlyingState.FLYING)

    @property
    def on_ground(self) -> bool:
        return self is FlyingState.LANDED


class FlyingStateTable:
    """A driver's state codes and what each means; codes it does not list decode to UNKNOWN."""

    def __init__(self, codes: Mapping[FlyingState, Sequence[int]]):
        self._codes = {state: tuple(values) for state, values in codes.items()}
        self._states = {code: state for state, values in self._codes.items() for code in values}

    def decode(self, code: int) -> FlyingState:
        return self._states.get(int(code), FlyingState.UNKNOWN)

    def code_of(self, state: FlyingState) -> int:
        """The canonical (first listed) code the driver uses for the state: what a simulator publishes."""
        if state not in self._codes:
            raise KeyError(f"this driver has no code for {state.name}")
        return self._codes[state][0]
