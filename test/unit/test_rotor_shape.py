"""Whether three blade directions can be one rotor's (detection/rotor_shape.py), and the blade
selection that keeps to such sets (grouping.select_blades)."""

import math

import numpy as np
import pytest

from wind_turbine_inspection.detection import grouping
from wind_turbine_inspection.detection.config import GroupingConfig
from wind_turbine_inspection.detection.rotor_shape import foreshortening


def seen_directions(phase_deg, tilt_deg, turn_deg=0.0, mirror=False):
    """The image directions of a rotor's blades (120 deg apart at `phase_deg`) seen orthographically
    with its plane turned `tilt_deg` about the image's vertical, the view then turned `turn_deg`."""
    out = []
    for k in range(3):
        a = math.radians(phase_deg + 120.0 * k)
        x, y = math.cos(a) * math.cos(math.radians(tilt_deg)), math.sin(a)
        if mirror:
            x = -x
        t = math.radians(turn_deg)
        out.append(math.atan2(math.sin(t) * x + math.cos(t) * y, math.cos(t) * x - math.sin(t) * y))
    return out


@pytest.mark.parametrize("phase", [0.0, 17.0, 90.0, 133.0, 271.0])
def test_a_rotor_face_on_is_not_foreshortened(phase):
    assert foreshortening([math.radians(phase + 120.0 * k) for k in range(3)]) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("tilt", [10.0, 35.0, 60.0, 80.0])
@pytest.mark.parametrize("phase", [5.0, 50.0, 100.0])
def test_a_turned_rotor_is_foreshortened_by_the_cosine_of_its_turn(tilt, phase):
    expected = math.cos(math.radians(tilt))
    for turn, mirror in ((0.0, False), (37.0, False), (-120.0, True)):  # neither the view's roll nor a mirror matter
        angles = seen_directions(phase, tilt, turn, mirror)
        assert foreshortening(angles) == pytest.approx(expected, abs=1e-9), (turn, mirror)
        assert foreshortening(angles[::-1]) == pytest.approx(expected, abs=1e-9)  # nor the order


def test_a_rotor_in_perspective_keeps_its_shape():
    """A pinhole camera near an oblique rotor: the directions from the hub's image are the view's
    derivative at the hub applied to the blades, so they stay a rotor's, about as foreshortened as the
    plane's turn away from the ray to the hub."""
    focal, hub = 500.0, np.array([4.0, -2.0, 20.0])  # camera frame, z forward
    tilt = math.radians(50.0)
    u = np.array([math.cos(tilt), 0.0, math.sin(tilt)])  # the rotor plane turned about the vertical
    v = np.array([0.0, 1.0, 0.0])

    def project(p):
        return focal * p[:2] / p[2]

    centre = project(hub)
    angles = []
    for k in range(3):
        a = math.radians(30.0 + 120.0 * k)
        tip = project(hub + 8.0 * (math.cos(a) * u + math.sin(a) * v))  # 8 m blades, 20 m away
        angles.append(math.atan2(tip[1] - centre[1], tip[0] - centre[0]))
    normal = np.cross(u, v)
    off_axis = abs(float(normal @ hub)) / float(np.linalg.norm(hub))  # cos of the plane's turn from the ray
    # the blade tips are not the infinitesimal rays the derivative maps: within a few hundredths
    assert foreshortening(angles) == pytest.approx(off_axis, abs=0.08)


@pytest.mark.parametrize("angles_deg", [
    (0.0, 60.0, 170.0),       # within a half-plane: no rotor
    (190.0, 247.0, 273.0),    # a patch of ground, a blade and the tower round a point on the tower
    (0.0, 90.0, 180.0),       # two opposite: the third has no room
    (30.0, 30.0, 200.0),      # two in one
])
def test_directions_in_a_half_plane_are_no_rotor(angles_deg):
    assert foreshortening([math.radians(a) for a in angles_deg]) == 0.0


def test_the_horizon_read_as_two_blades_is_an_edge_on_rotor():
    # the band's halves nearly opposite, a real blade between: only a rotor seen almost edge-on
    assert foreshortening([math.radians(a) for a in (178.2, 246.2, 358.8)]) < 0.02


def test_two_blades_are_seen_face_on_at_best_when_120_deg_apart():
    assert foreshortening([math.radians(10.0), math.radians(130.0)]) == pytest.approx(1.0)
    assert foreshortening([math.radians(10.0), math.radians(-110.0)]) == pytest.approx(1.0)  # either way round
    assert foreshortening([0.3, 0.3]) == 0.0
    assert foreshortening([0.3, 0.3 + math.pi]) == 0.0  # two blades are never opposite


def test_two_blades_imply_at_most_the_foreshortening_of_the_most_face_on_view():
    """Over random views (2 x 2 maps of the rotor plane), two blades' angle never allows a more
    face-on view than the bound, and views near the bound occur."""
    rng = np.random.default_rng(3)
    even = [np.array([math.cos(2.0 * math.pi * k / 3.0), math.sin(2.0 * math.pi * k / 3.0)]) for k in range(3)]
    slack = []
    for _ in range(3000):
        view = rng.normal(size=(2, 2))
        sigma = np.linalg.svd(view, compute_uv=False)
        seen = [view @ u for u in even]
        for i, j in ((0, 1), (1, 2), (0, 2)):
            bound = foreshortening([math.atan2(seen[i][1], seen[i][0]), math.atan2(seen[j][1], seen[j][0])])
            assert sigma[1] / sigma[0] <= bound + 1e-9
            slack.append(bound - sigma[1] / sigma[0])
    assert min(slack) < 0.01


def test_directions_that_are_not_numbers_are_no_rotor():
    nan = float("nan")
    assert foreshortening([nan, 0.0, 2.0]) == 0.0
    assert foreshortening([nan, 1.0]) == 0.0
    assert foreshortening([float("inf"), 0.0, 2.0]) == 0.0


def test_only_two_or_three_directions_are_asked():
    with pytest.raises(ValueError, match="two or three blade directions"):
        foreshortening([0.0, 1.0, 2.0, 3.0])


def blade(angle_deg, length, hub=(300.0, 200.0)):
    direction = math.radians(angle_deg)
    tip = np.array(hub) + length * np.array([math.cos(direction), -math.sin(direction)])
    return grouping.Arm(index=0, kind="blade", direction=direction, length=length, extent=length, fill=1.0, tip=tip)


def test_the_selection_leaves_out_a_band_that_makes_no_rotor():
    hub = np.array([300.0, 200.0])
    rotor = [blade(90.0, 150.0), blade(210.0, 160.0), blade(330.0, 155.0)]
    band = blade(4.0, 260.0)  # the horizon's band: longer, scored higher than the upward blade
    arms = rotor[1:] + [band, rotor[0]]

    def chosen(config):
        return sorted(round(math.degrees(b.direction)) for b in grouping.select_blades(arms, hub, config))

    # the greedy choice (the band and the two lower blades, within a half-plane) is no rotor; the
    # band and the two left blades are one, seen 67 deg off face on (0.39): views about face on take
    # the rotor, any view the most score
    assert chosen(GroupingConfig(min_foreshortening=0.25)) == [90, 210, 330]
    assert chosen(GroupingConfig()) == [4, 90, 210]
    assert chosen(GroupingConfig(rotor_shape=False)) == [4, 210, 330]  # as the detector did before


def test_the_selection_keeps_two_when_no_three_are_a_rotor():
    hub = np.array([300.0, 200.0])
    # a patch of ground, a blade and the tower (random scenario 26's Bebop 2 view): no three are a rotor
    arms = [blade(190.0, 200.0), blade(247.0, 150.0), blade(273.0, 120.0)]
    chosen = grouping.select_blades(arms, hub, GroupingConfig())
    assert [round(math.degrees(b.direction)) for b in chosen] == [190, 247]  # any view: the two best
    # views about face on: 190 and 273 deg (83 deg apart, 0.51 at best) before 190 and 247 (57 deg, 0.31)
    chosen = grouping.select_blades(arms, hub, GroupingConfig(min_foreshortening=0.25))
    assert [round(math.degrees(b.direction)) for b in chosen] == [190, 273]


def test_two_blades_too_close_for_a_face_on_rotor_are_not_kept_as_one():
    hub = np.array([300.0, 200.0])
    lobes = [blade(30.0, 60.0), blade(348.0, 50.0)]  # two lobes of a cloud, 42 deg apart: 0.22 at best
    assert len(grouping.select_blades(lobes, hub, GroupingConfig())) == 2
    assert len(grouping.select_blades(lobes, hub, GroupingConfig(min_foreshortening=0.25))) == 1


def test_a_rotor_seen_too_foreshortened_is_left_out_only_when_asked():
    hub = np.array([300.0, 200.0])
    flat = [blade(174.0, 150.0), blade(273.0, 80.0), blade(355.0, 150.0)]  # from below the hub: 0.05
    assert len(grouping.select_blades(flat, hub, GroupingConfig())) == 3
    assert len(grouping.select_blades(flat, hub, GroupingConfig(min_foreshortening=0.25))) == 2


def test_the_foreshortening_bound_is_checked():
    with pytest.raises(ValueError, match="min_foreshortening"):
        GroupingConfig(min_foreshortening=1.0).validate()
