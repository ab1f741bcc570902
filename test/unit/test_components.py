"""The component table the demo and README report from."""

from wind_turbine_inspection.components import COMPONENTS, component_status


def test_every_part_of_the_pipeline_is_listed_once_with_its_issue():
    names = [c.name for c in COMPONENTS]
    assert len(names) == len(set(names))
    assert {"simulator", "detector", "synthetic_depth", "slam", "planner", "mission", "run_mission"} <= set(names)
    assert all(3 <= c.issue <= 8 for c in COMPONENTS)


def test_status_reports_what_the_lookup_finds():
    found = {"detector_node": "/x/detector_node"}
    statuses = component_status(find=found.get)
    built = {s.component.name for s in statuses if s.built}
    assert built == {"detector"}
    as_dict = next(s for s in statuses if s.component.name == "detector").as_dict()
    assert as_dict["built"] and as_dict["path"] == "/x/detector_node" and as_dict["issue"] == 4
