"""Scenario files: the shipped ones load, invalid keys are rejected by name, random ones are plausible."""

import math

import numpy as np
import pytest

from wind_turbine_inspection.paths import config_path
from wind_turbine_inspection.schema import ConfigError
from wind_turbine_inspection.sim.scenario import load_scenario, random_scenario, scenario_as_dict, scenario_from_mapping
from wind_turbine_inspection.sim.world import build_world


def test_shipped_scenarios_load():
    names = sorted(p.stem for p in config_path("scenarios").glob("*.yaml"))
    assert {"paper_sim", "paper_real"} <= set(names)
    for name in names:
        scenario = load_scenario(name)
        assert scenario.name == name
        build_world(scenario)


def test_paper_sim_is_the_papers_setting():
    scenario = load_scenario("paper_sim")
    world = build_world(scenario)
    hub_ground = world.turbine.hub[:2]
    assert np.linalg.norm(world.takeoff.translation[:2] - hub_ground) == pytest.approx(10.0)
    assert scenario.turbine.phase_deg == 90.0  # inverted Y
    # the drone faces the hub at takeoff
    forward = world.takeoff.rotation.apply([1, 0, 0])[:2]
    to_hub = (hub_ground - world.takeoff.translation[:2]) / 10.0
    assert forward @ to_hub == pytest.approx(1.0)


def test_paper_real_is_a_3_m_model_among_trees():
    scenario = load_scenario("paper_real")
    top = scenario.turbine.hub_height + scenario.turbine.blade_length
    assert 2.5 <= top <= 3.5
    assert scenario.environment.trees >= 20 and scenario.environment.horizon == "trees"


@pytest.mark.parametrize("data, path", [
    ({"name": "x", "turbin": {}}, "turbin"),
    ({"name": "x", "turbine": {"hub_hieght": 5}}, "turbine.hub_hieght"),
    ({"name": "x", "turbine": {"blade_length": "long"}}, "turbine.blade_length"),
    ({"name": "x", "turbine": {"blade_length": 6.0}}, "turbine.blade_length"),
    ({"name": "x", "turbine": {"colour": [300, 0, 0]}}, "turbine.colour"),
    ({"name": "x", "turbine": {"defects": [{"kind": "rust", "blade": 0, "position": 0.5, "size": 0.1}]}},
     "turbine.defects[0].kind"),
    ({"name": "x", "turbine": {"defects": [{"kind": "crack", "blade": 5, "position": 0.5, "size": 0.1}]}},
     "turbine.defects[0].blade"),
    ({"name": "x", "environment": {"ground": "lava"}}, "environment.ground"),
    ({"name": "x", "lighting": {"noise_std": -1}}, "lighting.noise_std"),
    ({"name": "x", "start": {"distance_to_hub": 0.5}}, "start.distance_to_hub"),
    ({"name": "x", "wind": {"speed": 50}}, "wind.speed"),
    ({"name": "x", "seed": -3}, "seed"),
    ({"name": "x", "camera": {"rate_hz": 0}}, "camera.rate_hz"),
    ({"name": "x", "camera": {"distortion": [0.1]}}, "camera.distortion"),
    ({"turbine": {}}, "name"),
])
def test_invalid_keys_are_rejected_naming_the_key(data, path):
    with pytest.raises(ConfigError) as err:
        scenario_from_mapping(data)
    assert err.value.path == path, str(err.value)


def test_scenario_files_report_their_name(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("name: mine\nlighting: {sun_elevation_deg: 120}\n")
    with pytest.raises(ConfigError, match=r"mine.yaml: lighting.sun_elevation_deg: must be within -10..90"):
        load_scenario(path)
    with pytest.raises(ConfigError, match="no scenario 'nowhere'"):
        load_scenario("nowhere")
    with pytest.raises(ConfigError, match="random:<seed>"):
        load_scenario("random:x")


@pytest.mark.parametrize("seed", range(12))
def test_random_scenarios_are_plausible_and_deterministic(seed):
    scenario = random_scenario(seed)
    assert scenario == random_scenario(seed) == load_scenario(f"random:{seed}")
    assert scenario_from_mapping(scenario_as_dict(scenario)) == scenario  # round-trips through plain data
    world = build_world(scenario)
    t = scenario.turbine
    assert t.blade_length + 1.0 < t.hub_height
    # the whole rotor fits a 49 deg vertical field of view from the takeoff distance
    assert math.degrees(math.atan(t.blade_length / scenario.start.distance_to_hub)) < 24.5
    assert world.turbine.distance(world.takeoff.translation[None, :])[0] > 5.0


def test_random_scenarios_differ():
    assert random_scenario(1) != random_scenario(2)


def test_docs_describe_every_scenario_key():
    """docs/simulator.md documents every key: it must not fall behind the schema."""
    import dataclasses
    import typing
    from pathlib import Path

    from wind_turbine_inspection.sim.scenario import DefectConfig, Scenario

    text = (Path(__file__).resolve().parents[2] / "docs" / "simulator.md").read_text()

    def keys(cls, prefix):
        hints = typing.get_type_hints(cls)
        for field in dataclasses.fields(cls):
            name = f"{prefix}{field.name}"
            if dataclasses.is_dataclass(hints[field.name]):
                yield from keys(hints[field.name], f"{name}.")
            elif field.name == "defects":
                yield name
                yield from keys(DefectConfig, f"{name}[].")
            else:
                yield name

    missing = [k for k in keys(Scenario, "") if f"`{k}`" not in text and f"`{k}," not in text
               and f", `{k}`" not in text]
    assert not missing, f"docs/simulator.md lacks {missing}"
