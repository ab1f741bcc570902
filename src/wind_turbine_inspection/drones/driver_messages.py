"""Python classes for the drivers' message types: the real ones where the driver's message package
is installed, otherwise built at run time with genpy from the definitions we keep as facts.

A class built here has the driver's type name and md5, so a subscriber of ours connects to the
real driver and the simulator publishes exactly what the real driver publishes.
"""

from __future__ import annotations

import functools
import importlib

from wind_turbine_inspection.drones.driver_message_definitions import DRIVER_MESSAGES


class UnknownMessageType(LookupError):
    pass


def _import_real(type_name: str):
    package, name = type_name.split("/")
    try:
        module = importlib.import_module(f"{package}.msg")
    except ImportError:
        return None
    return getattr(module, name, None)


def _message_text(type_name: str) -> str:
    """The full text genpy needs: the definition, then every standard type it refers to."""
    import std_msgs.msg  # Header, the only dependency our driver messages have

    header = std_msgs.msg.Header._full_text
    separator = "=" * 80
    return f"{DRIVER_MESSAGES[type_name].definition}\n{separator}\nMSG: std_msgs/Header\n{header}"


@functools.lru_cache(maxsize=None)
def generated_message_class(type_name: str):
    """The class genpy builds from our copy of the definition (even if the real package exists)."""
    if type_name not in DRIVER_MESSAGES:
        raise UnknownMessageType(f"no definition kept for {type_name!r} (known: {', '.join(sorted(DRIVER_MESSAGES))})")
    import genpy.dynamic

    return genpy.dynamic.generate_dynamic(type_name, _message_text(type_name))[type_name]


@functools.lru_cache(maxsize=None)
def message_class(type_name: str):
    """The class for `package/Type`: the installed package's if any, else generated from our copy."""
    real = _import_real(type_name)
    if real is not None:
        return real
    if type_name in DRIVER_MESSAGES:
        return generated_message_class(type_name)
    raise UnknownMessageType(f"{type_name!r} is not installed and no definition of it is kept here")
