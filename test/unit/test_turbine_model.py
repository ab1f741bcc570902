"""The turbine geometry: rotor frame, blade angles, distances to its surfaces."""

import math

import numpy as np
import pytest

from wind_turbine_inspection.geometry import TurbineModel


def turbine(**kw):
    args = dict(hub_height=6.0, blade_length=3.5, facing_yaw=0.0, phase=math.pi / 2)
    args.update(kw)
    return TurbineModel(**args)


def test_rotor_frame_seen_from_the_front():
    t = turbine()  # faces +x: a viewer at +x looks along -x, their right is +y
    assert t.normal == pytest.approx([1, 0, 0])
    assert t.right == pytest.approx([0, 1, 0])
    assert t.hub == pytest.approx([t.overhang, 0, 6.0])
    assert t.blade_direction(0) == pytest.approx([0, 0, 1])  # phase 90 deg: blade 0 up (inverted Y)
    assert t.blade_tip(1)[1] < 0 and t.blade_tip(1)[2] < 6.0  # 210 deg: down to the viewer's left
    assert t.blade_tip(2)[1] > 0  # 330 deg: down to the right


@pytest.mark.parametrize("phase_deg", [0, 37, 90, 145, 260])
def test_blades_are_evenly_spread_whatever_the_phase(phase_deg):
    t = turbine(phase=math.radians(phase_deg), facing_yaw=0.7)
    angles = np.degrees(t.blade_angles)
    assert angles[0] == pytest.approx(phase_deg % 360)
    gaps = np.diff(np.sort(angles))
    assert gaps == pytest.approx([120, 120])
    for i in range(3):
        assert np.linalg.norm(t.blade_tip(i) - t.hub) == pytest.approx(3.5)
        assert t.blade_direction(i) @ t.normal == pytest.approx(0.0, abs=1e-12)  # in the rotor plane


def test_distances_to_each_part():
    t = turbine()
    hub = t.hub
    assert t.distance(hub + t.normal * 2.0)[0] == pytest.approx(2.0 - t.hub_radius)
    assert t.nearest_part(hub + t.normal * 2.0)[0] == "hub"
    assert t.distance([[5.0, 0.0, 1.0]])[0] == pytest.approx(5.0 - 0.35 + (0.35 - 0.2) * 1.0 / 5.6, abs=1e-3)
    tip = t.blade_tip(0)
    assert t.distance(tip + t.normal * 1.0)[0] == pytest.approx(1.0 - t.blade_tip_chord / 2, abs=1e-6)
    assert t.distance(t.nacelle_centre)[0] < 0  # inside the nacelle
    far = t.distance(np.array([[50.0, 0, 6.0], [0, 50.0, 6.0]]))
    assert np.all(far > 40)


def test_segment_clearance_finds_the_closest_approach():
    t = turbine()
    a = t.hub + t.normal * 3.0 + t.right * 5.0
    b = t.hub + t.normal * 3.0 - t.right * 5.0
    assert t.segment_clearance(a, b) == pytest.approx(3.0 - t.hub_radius, abs=0.01)


@pytest.mark.parametrize("kw", [dict(hub_height=-1.0), dict(blade_length=7.0), dict(hub_radius=math.nan),
                                dict(blade_length=0.2)])
def test_rejects_impossible_turbines(kw):
    with pytest.raises(ValueError):
        turbine(**kw)
