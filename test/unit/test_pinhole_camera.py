"""The one camera model: projection, back-projection and undistortion against known values."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from wind_turbine_inspection.geometry import PinholeCamera
from wind_turbine_inspection.schema import ConfigError

BEBOP2 = PinholeCamera(856, 480, 537.292878, 527.000348, 427.331854, 240.226888,
                       (0.004974, -0.000130, -0.001212, 0.002192, 0.0))
ARDRONE2 = PinholeCamera(640, 360, 569.883158, 568.007065, 331.403348, 135.879365,
                         (-0.526629, 0.274357, 0.021143, -0.006394, 0.0))
IDEAL = PinholeCamera(640, 360, 400.0, 400.0, 320.0, 180.0)


def test_ideal_projection_is_the_pinhole_formula():
    pixel = IDEAL.project([[1.0, -0.5, 4.0]])[0]
    assert pixel == pytest.approx([320 + 400 * 0.25, 180 - 400 * 0.125])


def test_points_behind_the_camera_project_to_nan():
    pixels = IDEAL.project([[0, 0, -1.0], [0, 0, 0.0], [0, 0, 2.0]])
    assert np.isnan(pixels[:2]).all()
    assert pixels[2] == pytest.approx([320, 180])


@pytest.mark.parametrize("camera", [BEBOP2, ARDRONE2, IDEAL], ids=["bebop2", "ardrone2", "ideal"])
def test_back_projection_inverts_projection_with_distortion(camera):
    rng = np.random.default_rng(4)
    points = np.column_stack([rng.uniform(-0.6, 0.6, 50), rng.uniform(-0.3, 0.3, 50), rng.uniform(2, 20, 50)])
    pixels = camera.project(points)
    assert camera.contains(pixels).all()
    back = camera.back_project(pixels, points[:, 2])
    assert np.abs(back - points).max() < 1e-4 * points[:, 2].max()


def test_undistortion_moves_pixels_of_a_distorted_lens_only():
    corner = np.array([[40.0, 30.0]])
    assert IDEAL.undistort_pixels(corner) == pytest.approx(corner)
    moved = ARDRONE2.undistort_pixels(corner)
    assert np.linalg.norm(moved - corner) > 10.0  # strong barrel distortion at the corner
    # the undistorted pixel is where the ideal pinhole sees that ray
    ray = ARDRONE2.rays(corner)[0]
    ideal = np.array([ARDRONE2.fx * ray[0] + ARDRONE2.cx, ARDRONE2.fy * ray[1] + ARDRONE2.cy])
    assert moved[0] == pytest.approx(ideal, abs=1e-6)


def test_undistortion_converges_at_the_corners_of_a_strong_lens():
    corners = np.array([[0.0, 0.0], [639.0, 0.0], [0.0, 359.0], [639.0, 359.0]])
    rays = ARDRONE2.rays(corners)
    assert ARDRONE2.project(rays) == pytest.approx(corners, abs=0.01)  # OpenCV's 5 iterations: 0.5 px off


def test_tum_simulator_camera_from_its_field_of_view():
    camera = PinholeCamera.from_horizontal_fov(640, 360, math.radians(81.0))
    assert camera.fx == pytest.approx(374.67, abs=0.01)
    assert (camera.cx, camera.cy) == (320.5, 180.5)
    assert math.degrees(camera.horizontal_fov) == pytest.approx(81.0)


def test_from_camera_info_and_back():
    info = SimpleNamespace(width=856, height=480, distortion_model="plumb_bob", D=list(BEBOP2.distortion),
                           K=BEBOP2.K.ravel().tolist())
    assert PinholeCamera.from_camera_info(info) == BEBOP2
    fields = BEBOP2.camera_info_fields()
    assert PinholeCamera.from_camera_info(SimpleNamespace(**fields)) == BEBOP2
    assert fields["P"][0] == BEBOP2.fx and fields["P"][6] == BEBOP2.cy


def test_from_calibration_yaml(tmp_path):
    path = tmp_path / "bebop2_camera_calib.yaml"
    path.write_text("""image_width: 856
image_height: 480
camera_name: bebop_front
camera_matrix: {rows: 3, cols: 3, data: [537.292878, 0, 427.331854, 0, 527.000348, 240.226888, 0, 0, 1]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [0.004974, -0.000130, -0.001212, 0.002192, 0]}
""")
    assert PinholeCamera.from_calibration_yaml(str(path)) == BEBOP2
    bad = tmp_path / "bad.yaml"
    bad.write_text("image_width: 856\n")
    with pytest.raises(ConfigError, match="bad.yaml: not a camera calibration file"):
        PinholeCamera.from_calibration_yaml(str(bad))


def test_scaling_keeps_the_field_of_view():
    half = BEBOP2.scaled(428, 240)
    assert half.horizontal_fov == pytest.approx(BEBOP2.horizontal_fov, rel=1e-3)
    point = [[0.3, -0.2, 5.0]]
    assert half.project(point)[0] == pytest.approx((BEBOP2.project(point)[0] + 0.5) / 2 - 0.5, abs=1e-3)


@pytest.mark.parametrize("kwargs, field", [
    (dict(width=0), "width"), (dict(fx=-1.0), "fx"), (dict(fy=math.nan), "fy"), (dict(cx=math.inf), "cx"),
    (dict(distortion=(0.1, 0.2)), "distortion"), (dict(distortion_model="equidistant"), "distortion_model"),
    (dict(distortion=(0.1, 0, 0, 0, math.nan)), "distortion"),
])
def test_rejects_unusable_calibrations(kwargs, field):
    base = dict(width=640, height=360, fx=400.0, fy=400.0, cx=320.0, cy=180.0)
    with pytest.raises(ConfigError) as err:
        PinholeCamera(**{**base, **kwargs})
    assert err.value.path == field


@pytest.mark.parametrize("name", ["bebop2", "ardrone2", "tum_sim"])
def test_each_drone_calibration_projects_by_the_plumb_bob_formula(name):
    """A known point through each default calibration, against the distortion model written out by hand."""
    from wind_turbine_inspection.drones import load_adapter

    camera = load_adapter(name).default_camera()
    point = np.array([0.4, -0.25, 2.0])
    x, y = point[0] / point[2], point[1] / point[2]
    k1, k2, p1, p2, k3 = camera.distortion
    r2 = x * x + y * y
    radial = 1 + k1 * r2 + k2 * r2 ** 2 + k3 * r2 ** 3
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    expected = [camera.fx * xd + camera.cx, camera.fy * yd + camera.cy]
    assert camera.project(point[None, :])[0] == pytest.approx(expected, abs=1e-6)
