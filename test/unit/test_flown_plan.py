"""control/flown_plan.py: /inspection/plan says the plan the executive flies, not the planner's last."""

from wind_turbine_inspection.control.flown_plan import FlownPlanTracker
from wind_turbine_inspection.planning.plan import PlannedWaypoint, WaypointKind


def plan(*xs):
    return tuple(PlannedWaypoint((float(x), 0.0, 5.0), 0.0, WaypointKind.HUB) for x in xs)


def test_the_first_plan_is_published_once_it_is_flown():
    tracker = FlownPlanTracker()
    first = plan(1, 2, 3)
    assert tracker.update(()) is None  # nothing flown yet
    tracker.offered(first, "first message")
    change = tracker.update(first)
    assert change.waypoints == first and change.message == "first message"
    assert tracker.update(first) is None  # unchanged: nothing to publish again


def test_a_refinement_the_executive_did_not_take_is_never_published():
    tracker = FlownPlanTracker()
    first, late = plan(1, 2, 3), plan(1, 2, 4)
    tracker.offered(first, "first")
    tracker.update(first)
    tracker.offered(late, "late")  # answered after refine_timeout: the executive flies on
    assert tracker.update(first) is None
    taken = plan(1, 2, 5)
    tracker.offered(taken, "taken")
    assert tracker.update(taken).message == "taken"


def test_a_plan_from_a_file_has_no_message_and_old_offers_are_dropped():
    tracker = FlownPlanTracker(keep=2)
    given = plan(7, 8)
    change = tracker.update(given)
    assert change.waypoints == given and change.message is None
    a, b, c = plan(1), plan(2), plan(3)
    for p, name in ((a, "a"), (b, "b"), (c, "c")):
        tracker.offered(p, name)
    assert tracker.update(a).message is None  # more than `keep` offers ago
    assert tracker.update(c).message == "c"


def test_it_keeps_at_least_the_last_offer():
    tracker = FlownPlanTracker(keep=1)
    tracker.offered(plan(1), "a")
    tracker.offered(plan(2), "b")
    assert tracker.offers == [(plan(2), "b")]
    try:
        FlownPlanTracker(keep=0)
    except ValueError as err:
        assert "keep" in str(err)
    else:
        raise AssertionError("keep=0 was accepted")
