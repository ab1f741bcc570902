"""Strict configuration loading: unknown, missing and mistyped keys are rejected, naming the key."""

import dataclasses
import enum
import math
from typing import Dict, Literal, Optional, Tuple

import pytest

from wind_turbine_inspection.schema import ConfigError, from_mapping, load_yaml, read_yaml_mapping, require


class Colour(enum.Enum):
    RED = "red"
    BLUE = "blue"


@dataclasses.dataclass(frozen=True)
class Inner:
    gain: float
    name: str = "x"

    def validate(self):
        require(self.gain >= 0, "gain", "must be >= 0")


@dataclasses.dataclass(frozen=True)
class Outer:
    inner: Inner
    count: int
    flag: bool = False
    mode: Literal["a", "b"] = "a"
    xyz: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    many: Tuple[float, ...] = ()
    colours: Dict[int, Colour] = dataclasses.field(default_factory=dict)
    maybe: Optional[float] = None


def test_loads_a_complete_mapping():
    cfg = from_mapping(Outer, {"inner": {"gain": 2}, "count": 3, "flag": True, "mode": "b", "xyz": [1, 2, 3],
                               "many": [1.5], "colours": {0: "red", 1: "BLUE"}, "maybe": None})
    assert cfg.inner == Inner(gain=2.0)
    assert isinstance(cfg.inner.gain, float)
    assert cfg.xyz == (1.0, 2.0, 3.0) and cfg.many == (1.5,)
    assert cfg.colours == {0: Colour.RED, 1: Colour.BLUE}


@pytest.mark.parametrize("data, path, words", [
    ({"inner": {"gain": 1}, "count": 1, "cuont": 2}, "cuont", "unknown key"),
    ({"inner": {"gain": 1, "gian": 2}, "count": 1}, "inner.gian", "unknown key"),
    ({"inner": {"gain": 1}}, "count", "missing required key"),
    ({"inner": {"gain": "fast"}, "count": 1}, "inner.gain", "expected a number"),
    ({"inner": {"gain": True}, "count": 1}, "inner.gain", "expected a number"),
    ({"inner": {"gain": math.nan}, "count": 1}, "inner.gain", "finite"),
    ({"inner": {"gain": 1}, "count": 1.5}, "count", "expected an integer"),
    ({"inner": {"gain": 1}, "count": 1, "flag": "yes"}, "flag", "true or false"),
    ({"inner": {"gain": 1}, "count": 1, "mode": "c"}, "mode", "expected one of"),
    ({"inner": {"gain": 1}, "count": 1, "xyz": [1, 2]}, "xyz", "3 values"),
    ({"inner": {"gain": 1}, "count": 1, "many": [1, "x"]}, "many[1]", "expected a number"),
    ({"inner": {"gain": 1}, "count": 1, "colours": {0: "green"}}, "colours.0", "expected one of"),
    ({"inner": {"gain": -1}, "count": 1}, "inner.gain", "must be >= 0"),
    ({"inner": [1], "count": 1}, "inner", "expected a mapping"),
])
def test_rejects_bad_values_naming_the_key(data, path, words):
    with pytest.raises(ConfigError) as err:
        from_mapping(Outer, data)
    assert err.value.path == path
    assert words in str(err.value)
    assert str(err.value).startswith(f"{path}: ")


def test_yaml_errors_name_the_file(tmp_path):
    missing = tmp_path / "none.yaml"
    with pytest.raises(ConfigError, match="none.yaml: file not found"):
        read_yaml_mapping(missing)
    broken = tmp_path / "broken.yaml"
    broken.write_text("a: [1, 2\n")
    with pytest.raises(ConfigError, match="broken.yaml: not valid YAML"):
        read_yaml_mapping(broken)
    scalar = tmp_path / "scalar.yaml"
    scalar.write_text("42\n")
    with pytest.raises(ConfigError, match="expected a mapping at the top level"):
        read_yaml_mapping(scalar)
    typo = tmp_path / "typo.yaml"
    typo.write_text("inner: {gain: 1}\ncount: 1\nflga: true\n")
    with pytest.raises(ConfigError, match=r"typo.yaml: flga: unknown key"):
        load_yaml(Outer, typo)
