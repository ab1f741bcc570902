"""SceneRenderer: the simulated camera's image, depth and labels of the world of a scenario.

Every frame is drawn back to front (the painter's algorithm) on an ideal pinhole canvas:

1. the sky: gradient and clouds on a cloud-ceiling plane, one cv2.warpPerspective above the horizon;
2. the ground plane z = 0 in strips of depth, each warped from the ground texture's mip level
   that matches its texel-per-pixel footprint (no shimmering far away), with distance haze;
3. the ring of distant scenery: the visible vertical facets, each warped into its bounding box;
4. trees and turbine parts, sorted by distance: textured half-quads, and flat-shaded convex
   polygons (fillConvexPoly, placed to 1/16 pixel; silhouettes anti-aliased);

then the lens (cv2.remap through a precomputed map), optional motion blur, the exposure (a lookup
table) and sensor noise (a window into a precomputed noise texture) make the published image.
Because every surface is a plane, the same drawing with plane ids instead of colours gives an
exact depth image and a label image.
"""

from __future__ import annotations

import math
from typing import List, Optional, Tuple

import cv2
import numpy as np

from wind_turbine_inspection.geometry import PinholeCamera, Transform, distance_to_segment
from wind_turbine_inspection.sim.render.lighting import Lighting, exposure_gain
from wind_turbine_inspection.sim.render.planar import (
    FIXED_SHIFT,
    NEAR,
    View,
    bounding_roi,
    clip_halfplane,
    clip_near,
    fill_polygon,
    polygon_area,
    rectangle,
    roi_mask,
    to_fixed,
    translated_inverse,
)
from wind_turbine_inspection.sim.render.scene import DefectShape, MeshPart, Scene, TexturedQuad, build_scene
from wind_turbine_inspection.sim.render.sensor import SensorNoise, exposure_table, lens_for, motion_blur
from wind_turbine_inspection.sim.render.textures import build_textures, haze_fraction
from wind_turbine_inspection.sim.scenario import Scenario
from wind_turbine_inspection.sim.world import World, build_world

_MIN_CAMERA_HEIGHT = 0.02  # m: a camera lower than this sees the ground as if from this height
_LEVEL_BIAS = 0.75  # < 1 picks sharper mip levels (a little aliasing rather than blur)
_BAND_OVERLAP_PX = 1.0  # strips of ground overlap so their shared edges leave no gaps
_MIN_BAND_ROWS = 10.0  # thinner strips of ground are merged with their neighbour (each costs a call)
_HAZE_STEPS = 64
_MIN_HAZE_STEP = 2  # haze below 2/64 (within about 10 m at the default fog) is not worth a pass
_DIRECT_LIMIT_PX = 1.0e5  # beyond this, polygons are clipped before their fixed-point conversion
_EXPOSURE_FRACTION = 0.5  # of the frame interval the shutter is open (motion blur)


class _QuadBatch:
    """Textured quads culled together: one matrix product for all their corners per frame."""

    def __init__(self, quads):
        self.quads: Tuple[TexturedQuad, ...] = tuple(quads)
        self.corners = np.array([q.corners for q in self.quads]).reshape(-1, 3) if self.quads else np.zeros((0, 3))
        self.centres = np.array([q.centre for q in self.quads]).reshape(-1, 3)

    def candidates(self, view: View, width: int, height: int):
        """(index, polygon, clipped) of the quads that may show in the canvas."""
        if not self.quads:
            return []
        camera = view.to_camera(self.corners).reshape(-1, 4, 3)
        z = camera[:, :, 2]
        front = z.max(axis=1) > NEAR
        whole = z.min(axis=1) >= NEAR
        out = []
        safe = np.where(z[..., None] >= NEAR, camera, np.array([0.0, 0.0, 1.0]))
        projected = (safe.reshape(-1, 3) @ view.K.T).reshape(-1, 4, 3)
        projected = projected[:, :, :2] / projected[:, :, 2:3]
        lo, hi = projected.min(axis=1), projected.max(axis=1)
        inside = (hi[:, 0] >= -1) & (lo[:, 0] <= width) & (hi[:, 1] >= -1) & (lo[:, 1] <= height)
        for i in np.nonzero(front & (inside | ~whole))[0]:
            if whole[i]:
                out.append((int(i), projected[i], False))
            else:
                polygon_camera = clip_near(camera[i])
                if len(polygon_camera) >= 3:
                    out.append((int(i), view.project(polygon_camera), True))
        return out


class SceneRenderer:
    """Renders the world of `scenario` through `camera` (published images match camera.project exactly).

    `render` gives the published RGB frame, `render_depth` the true depth and `render_labels` what
    each pixel sees (ground truth for segmentation). Building a renderer makes the textures (cached
    per environment, sun and seed) and the lens map; a frame then takes a few milliseconds on one core.
    Poses are world_from_camera, the camera frame being the optical one (z forward, x right, y down).
    """

    def __init__(self, scenario: Scenario, camera: PinholeCamera, world: Optional[World] = None):
        self.scenario = scenario
        self.camera = camera
        self.world = world if world is not None else build_world(scenario)
        self.lighting = Lighting.from_config(scenario.lighting, scenario.environment)
        self.textures = build_textures(scenario.environment, scenario.lighting, scenario.seed)
        self.scene: Scene = build_scene(scenario, self.world.turbine, self.textures, self.lighting,
                                        self.world.takeoff.translation)
        self.lens = lens_for(camera)
        width, height = self.lens.canvas_size
        self._canvas = np.zeros((height, width, 3), np.uint8)
        self._ids = np.zeros((height, width), np.uint16)
        if len(self.scene.plane_labels) >= 65535:
            raise ValueError("scene too large: more than 65535 planes")
        self._noise = SensorNoise(scenario.lighting.noise_std, camera.width, camera.height, scenario.seed)
        self._ring = _QuadBatch(self.scene.ring)
        self._tree_halves = _QuadBatch([half for tree in self.scene.trees for half in tree.halves])
        haze = np.asarray(self.textures.haze_colour, np.float64)
        values = np.arange(256, dtype=np.float64)[:, None]
        self._haze_tables = [np.clip(np.round(values + (haze[None, :] - values) * (k / _HAZE_STEPS)), 0, 255)
                             .astype(np.uint8).reshape(1, 256, 3) for k in range(_HAZE_STEPS + 1)]
        self._defect_colours = self._lit_defect_colours()
        self._previous_pose: Optional[Transform] = None
        self._truth_key = None
        self._truth_ids: Optional[np.ndarray] = None

    # --- public API ------------------------------------------------------------------------------

    def render(self, world_from_camera: Transform, time_s: float = 0.0, frame_index: int = 0) -> np.ndarray:
        """The published RGB image (H x W x 3 uint8, C-contiguous) at this camera pose.

        time_s drives the exposure drift, frame_index the sensor noise (both deterministic); motion
        blur, when the scenario enables it, smears along the image motion since the previous call.
        """
        if not math.isfinite(float(time_s)):
            raise ValueError(f"render time must be finite, got {time_s}")
        view = self._view(world_from_camera)
        self._draw(view, self._canvas, None)
        image = self.lens.publish(self._canvas)
        previous, self._previous_pose = self._previous_pose, world_from_camera
        if self.scenario.lighting.motion_blur and previous is not None:
            image = motion_blur(image, *self._image_motion(previous, view))
        gain = exposure_gain(self.scenario.lighting, self.scenario.seed, float(time_s))
        cv2.LUT(image, exposure_table(gain), dst=image)
        self._noise.apply(image, int(frame_index))
        return image

    def render_depth(self, world_from_camera: Transform) -> np.ndarray:
        """Optical depth (H x W float32, m: z in the camera frame) of what each published pixel sees.

        Exact for every pixel: its plane's inverse depth evaluated at the canvas point the lens map
        samples. NaN where nothing lies within the ring of scenery: the sky, and the ground seen
        beyond the ring (over low hills). Costs about half a render.
        """
        view = self._view(world_from_camera)
        ids = self._published_ids(view)
        q = view.inverse_depth_planes(self.scene.plane_normals, self.scene.plane_offsets).astype(np.float32)
        q[0] = 0.0
        inverse = np.take(q[:, 0], ids)
        inverse *= self.lens.ideal_x
        inverse += np.take(q[:, 1], ids) * self.lens.ideal_y
        inverse += np.take(q[:, 2], ids)
        with np.errstate(divide="ignore", invalid="ignore"):
            depth = np.float32(1.0) / inverse
        depth[~(inverse > 1e-7)] = np.nan
        # the id image marks the ground up to the ring's far side, but rasterises its edge to the pixel
        depth[(depth > self._ground_reach(view)) & (ids == self.scene.ground_plane)] = np.nan
        return depth

    def _ground_reach(self, view: View) -> float:
        """How far (optical depth) the ground has a depth: to the farthest point of the ring of scenery."""
        return self.textures.ring.radius + float(np.hypot(view.position[0], view.position[1]))

    def render_labels(self, world_from_camera: Transform) -> np.ndarray:
        """What each published pixel sees (H x W uint8): the label constants of render.scene (SKY, ..., DEFECT)."""
        view = self._view(world_from_camera)
        return np.take(self.scene.plane_labels, self._published_ids(view))

    # --- drawing ---------------------------------------------------------------------------------

    def _view(self, world_from_camera: Transform) -> View:
        """The view of a pose; a camera on or below the ground (a landed drone) looks from just above it,
        where the ground plane's homography is still invertible."""
        if world_from_camera.translation[2] < _MIN_CAMERA_HEIGHT:
            lifted = np.array(world_from_camera.translation, dtype=float)
            lifted[2] = _MIN_CAMERA_HEIGHT
            world_from_camera = Transform(world_from_camera.rotation, lifted)
        return View(world_from_camera, self.lens.canvas_K)

    def _published_ids(self, view: View) -> np.ndarray:
        pose = view.world_from_camera
        key = (tuple(pose.rotation.as_quat()), tuple(view.position))
        if key != self._truth_key or self._truth_ids is None:
            self._draw(view, None, self._ids)
            self._truth_ids = self.lens.publish_nearest(self._ids)
            self._truth_key = key
        return self._truth_ids

    def _draw(self, view: View, canvas: Optional[np.ndarray], ids: Optional[np.ndarray]) -> None:
        """Paint the frame into the canvas (colours) and/or the id canvas (plane ids), back to front."""
        width, height = self.lens.canvas_size
        up = view.up_line()
        frame = rectangle(width, height, margin=1.0)
        sky = clip_halfplane(frame, up)
        ground = clip_halfplane(frame, -up)
        if canvas is not None:
            if len(sky):
                self._draw_sky(view, canvas, sky)
            if len(ground):
                self._draw_ground(view, canvas, ground, up)
        if ids is not None:
            ids[:] = 0
            if len(ground):
                # the ground has a depth up to the farthest the ring of scenery can be; beyond, none
                h = max(float(view.position[2]), _MIN_CAMERA_HEIGHT)
                fill_polygon(ids, ground, self.scene.far_ground)
                near = clip_halfplane(ground, np.array([-up[0], -up[1], -up[2] - h / self._ground_reach(view)]))
                if len(near):
                    fill_polygon(ids, near, self.scene.ground_plane)
        for index, polygon, clipped in self._ring.candidates(view, width, height):
            self._draw_quad(view, self._ring.quads[index], polygon, clipped, canvas, ids)
        self._draw_objects(view, canvas, ids)

    def _draw_sky(self, view: View, canvas: np.ndarray, polygon: np.ndarray) -> None:
        """The sky plane at half resolution, doubled: the sky is smooth, and this halves its cost."""
        sky = self.textures.sky
        roi = bounding_roi(polygon, canvas.shape[1], canvas.shape[0])
        if roi is None:
            return
        m = sky.metres_per_texel
        c = (sky.image.shape[0] - 1) / 2.0
        H = view.homography(np.array([-c * m, -c * m, sky.height]), np.array([m, 0.0, 0.0]), np.array([0.0, m, 0.0]))
        x0, y0, x1, y1 = roi
        half_size = ((x1 - x0 + 1) // 2, (y1 - y0 + 1) // 2)
        # pixel i of the half-resolution image is where cv2.resize samples canvas x = 2 i + 0.5
        half_to_canvas = np.array([[2.0, 0.0, x0 + 0.5], [0.0, 2.0, y0 + 0.5], [0.0, 0.0, 1.0]])
        half = cv2.warpPerspective(sky.image, np.linalg.inv(H) @ half_to_canvas, half_size,
                                   flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_CONSTANT,
                                   borderValue=sky.horizon_colour)
        full_size = (half_size[0] * 2, half_size[1] * 2)
        target = canvas[y0:y1, x0:x1]
        if full_size == (x1 - x0, y1 - y0):
            cv2.resize(half, full_size, dst=target, interpolation=cv2.INTER_LINEAR)
        else:
            target[:] = cv2.resize(half, full_size, interpolation=cv2.INTER_LINEAR)[:y1 - y0, :x1 - x0]

    def _ground_bands(self, view: View) -> List[Tuple[float, float, int]]:
        """(near depth, far depth, mip level) strips of ground, near to far.

        A ground texel at optical depth z covers about z / f / m pixels across and z^2 / (f h m)
        along the view (grazing): level L is used where the geometric mean of the two is 2^L.
        """
        ground = self.textures.ground
        h = max(float(view.position[2]), _MIN_CAMERA_HEIGHT)
        f = float(self.lens.canvas_K[0, 0])
        horizontal = float(np.hypot(view.position[0], view.position[1]))
        far = self.textures.ring.radius + horizontal + 20.0
        bands = []
        near = 0.0
        for level in range(len(ground.levels)):
            edge = (2.0 ** (level + 1) * ground.metres_per_texel * f * math.sqrt(h) / _LEVEL_BIAS) ** (2.0 / 3.0)
            last = edge >= far or level == len(ground.levels) - 1
            bands.append((near, far if last else edge, level))
            if last:
                break
            near = edge
        # strips only a few rows tall (near the horizon) are grouped until a group is _MIN_BAND_ROWS tall;
        # a group takes the level of its middle strip
        slope = max(float(np.hypot(*view.up_line()[:2])), 1e-12)
        grouped = []
        group: List[Tuple[float, float, int]] = []
        for band in bands:
            group.append(band)
            near, far_edge = group[0][0], group[-1][1]
            rows = h * (1.0 / near - 1.0 / far_edge) / slope if near > 0.0 else math.inf
            if rows >= _MIN_BAND_ROWS or band is bands[-1]:
                grouped.append((near, far_edge, group[len(group) // 2][2]))
                group = []
        return grouped

    def _draw_ground(self, view: View, canvas: np.ndarray, polygon: np.ndarray, up: np.ndarray) -> None:
        ground = self.textures.ground
        fog = self.scenario.environment.fog_distance
        h = max(float(view.position[2]), _MIN_CAMERA_HEIGHT)
        width, height = canvas.shape[1], canvas.shape[0]
        slope = float(np.hypot(up[0], up[1]))  # |gradient| of g(p) = -up . p, per pixel
        bands = self._ground_bands(view)
        far = bands[-1][1]
        # beyond the last strip (hidden by the ring of scenery anyway): the ground's mean colour, hazed
        beyond = clip_halfplane(polygon, np.array([up[0], up[1], up[2] + h / far]))
        if len(beyond):
            colour = np.asarray(ground.mean_colour)
            haze = haze_fraction(far, fog)
            colour = colour + (np.asarray(self.textures.haze_colour) - colour) * haze
            fill_polygon(canvas, beyond, tuple(float(c) for c in colour))
        tile_metres = ground.tile_metres
        for near, far_edge, level in reversed(bands):
            # depth z = h / g with g = -up . p: the strip is h / far_edge <= g <= h / near
            band = clip_halfplane(polygon, np.array([-up[0], -up[1], -up[2] - h / far_edge + _BAND_OVERLAP_PX * slope]))
            if near > 0.0:
                band = clip_halfplane(band, np.array([up[0], up[1], up[2] + h / near]))
            if len(band) < 3:
                continue
            texture = ground.levels[level]
            metres = ground.metres_per_texel * 2 ** level
            extent = ground.tiles[level] * tile_metres
            # the texture's origin: a whole number of tiles, its centre within half a tile of the camera
            ox = tile_metres * math.floor((view.position[0] - extent / 2.0) / tile_metres + 0.5)
            oy = tile_metres * math.floor((view.position[1] - extent / 2.0) / tile_metres + 0.5)
            H = view.homography(np.array([ox + metres / 2.0, oy + metres / 2.0, 0.0]), np.array([metres, 0.0, 0.0]),
                                np.array([0.0, metres, 0.0]))
            # wrapping around is slow in warpPerspective: only where the strip may reach beyond the texture
            margin = (extent - tile_metres) / 2.0
            border = cv2.BORDER_CONSTANT if 1.5 * far_edge < margin else cv2.BORDER_WRAP
            haze = haze_fraction(math.sqrt(max(near, far_edge / 4.0) * far_edge), fog)
            step = int(round(haze * _HAZE_STEPS))
            table = self._haze_tables[step] if step >= _MIN_HAZE_STEP else None
            for piece in _slices(band, width, height):
                self._warp_ground_piece(canvas, texture, H, piece, border, table)

    def _warp_ground_piece(self, canvas: np.ndarray, texture: np.ndarray, H: np.ndarray, piece: np.ndarray,
                           border: int, table: Optional[np.ndarray]) -> None:
        roi = bounding_roi(piece, canvas.shape[1], canvas.shape[0])
        if roi is None:
            return
        x0, y0, x1, y1 = roi
        size = (x1 - x0, y1 - y0)
        flags = cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP
        target = canvas[y0:y1, x0:x1]
        M = translated_inverse(H, roi)
        if polygon_area(piece) >= 0.99 * size[0] * size[1]:
            cv2.warpPerspective(texture, M, size, dst=target, flags=flags, borderMode=border)
            if table is not None:
                cv2.LUT(target, table, dst=target)
        else:
            # masked-out pixels may lie beyond the horizon, far outside the texture: never wrap for them
            strip = cv2.warpPerspective(texture, M, size, flags=flags, borderMode=border)
            if table is not None:
                cv2.LUT(strip, table, dst=strip)
            cv2.copyTo(strip, roi_mask(piece, roi), target)

    def _draw_quad(self, view: View, quad: TexturedQuad, polygon: np.ndarray, clipped: bool,
                   canvas: Optional[np.ndarray], ids: Optional[np.ndarray], haze: float = 0.0) -> None:
        target = canvas if canvas is not None else ids
        roi = bounding_roi(polygon, target.shape[1], target.shape[0])
        if roi is None or polygon_area(polygon) < 0.25:
            return
        H = view.homography(quad.origin, quad.axis_u, quad.axis_v)
        try:
            M = translated_inverse(H, roi)
        except np.linalg.LinAlgError:  # the quad is seen exactly edge-on
            return
        x0, y0, x1, y1 = roi
        size = (x1 - x0, y1 - y0)
        mask = cv2.warpPerspective(quad.alpha, M, size, flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP,
                                   borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        if clipped:  # part of the quad's plane is behind the camera: keep only the visible polygon
            cv2.bitwise_and(mask, roi_mask(polygon, roi), dst=mask)
        if canvas is not None:
            rgb = cv2.warpPerspective(quad.rgb, M, size, flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                                      borderMode=cv2.BORDER_REPLICATE)
            step = int(round(haze * _HAZE_STEPS))
            if step >= _MIN_HAZE_STEP:
                cv2.LUT(rgb, self._haze_tables[step], dst=rgb)
            cv2.copyTo(rgb, mask, canvas[y0:y1, x0:x1])
        if ids is not None:
            ids[y0:y1, x0:x1][mask != 0] = quad.plane

    def _draw_objects(self, view: View, canvas: Optional[np.ndarray], ids: Optional[np.ndarray]) -> None:
        """Trees and turbine parts, farthest first."""
        width, height = self.lens.canvas_size
        items = []
        position = view.position
        for index, polygon, clipped in self._tree_halves.candidates(view, width, height):
            distance = float(np.linalg.norm(self._tree_halves.centres[index] - position))
            items.append((distance, 0, index, polygon, clipped))
        vertices = view.to_camera(self.scene.vertices)
        for index, part in enumerate(self.scene.parts):
            items.append((distance_to_segment(position, *part.segment) - part.radius, 1, index, None, False))
        items.sort(key=lambda item: -item[0])
        projected = None
        for distance, kind, index, polygon, clipped in items:
            if kind == 0:
                self._draw_quad(view, self._tree_halves.quads[index], polygon, clipped, canvas, ids,
                                haze=haze_fraction(distance, self.scenario.environment.fog_distance))
                continue
            if projected is None:
                safe = np.where(vertices[:, 2:3] >= NEAR, vertices, np.array([0.0, 0.0, 1.0]))
                projected = view.project(safe)
                # vertices that fillConvexPoly can take as they are: in front, not absurdly far outside
                direct = (vertices[:, 2] >= NEAR) & (np.abs(projected).max(axis=1) < _DIRECT_LIMIT_PX)
                fixed = np.round(projected * float(1 << FIXED_SHIFT)).astype(np.int32)
            self._draw_part(view, self.scene.parts[index], vertices, projected, fixed, direct, canvas, ids)

    def _draw_part(self, view: View, part: MeshPart, vertices: np.ndarray, projected: np.ndarray,
                   fixed: np.ndarray, direct: np.ndarray, canvas: Optional[np.ndarray],
                   ids: Optional[np.ndarray]) -> None:
        facing = np.einsum("ij,ij->i", view.position[None, :] - part.centres, part.normals) > 0.0
        if not facing.any():
            return
        polygons, colours, planes = [], [], []
        for k in np.nonzero(facing)[0]:
            face = part.faces[k]
            if direct[face].all():
                polygon = fixed[face]
            else:
                clipped = clip_near(vertices[face])
                if len(clipped) < 3:
                    continue
                polygon = to_fixed(view.project(clipped), self.lens.canvas_size[0], self.lens.canvas_size[1])
                if len(polygon) < 3:
                    continue
            polygons.append(polygon)
            colours.append(part.colours[k])
            planes.append(int(part.planes[k]))
        if not polygons:
            return
        if canvas is not None:
            if len(polygons) > 1:
                # anti-aliased silhouette in the part's mean colour, then the faces exactly on top
                hull = cv2.convexHull(np.vstack(polygons))
                cv2.fillConvexPoly(canvas, hull, tuple(np.mean(colours, axis=0)), cv2.LINE_AA, FIXED_SHIFT)
                for polygon, colour in zip(polygons, colours):
                    cv2.fillConvexPoly(canvas, polygon, colour, cv2.LINE_8, FIXED_SHIFT)
            else:
                cv2.fillConvexPoly(canvas, polygons[0], colours[0], cv2.LINE_AA, FIXED_SHIFT)
        if ids is not None:
            for polygon, plane in zip(polygons, planes):
                cv2.fillConvexPoly(ids, polygon, plane, cv2.LINE_8, FIXED_SHIFT)
        if part.blade is not None:
            front = bool(facing[0])
            for defect in self.scene.defects:
                if defect.config.blade == part.blade and defect.front == front:
                    self._draw_defect(view, defect, canvas, ids)

    def _draw_defect(self, view: View, defect: DefectShape, canvas: Optional[np.ndarray],
                     ids: Optional[np.ndarray]) -> None:
        colours = self._defect_colours[defect.index]
        for (points, _), colour in zip(defect.polygons, colours):
            camera = view.to_camera(points)
            if (camera[:, 2] < NEAR).any():
                continue
            polygon = view.project(camera)
            if canvas is not None:
                fill_polygon(canvas, polygon, colour, antialiased=True)
            if ids is not None:
                fill_polygon(ids, polygon, defect.plane)
        for (points, _, width_m), colour in zip(defect.lines, colours[len(defect.polygons):]):
            camera = view.to_camera(points)
            if (camera[:, 2] < NEAR).any():
                continue
            line = to_fixed(view.project(camera), 1 << 20, 1 << 20)
            thickness = max(1, int(round(width_m * float(view.K[0, 0]) / float(camera[:, 2].mean()))))
            if canvas is not None:
                cv2.polylines(canvas, [line], False, colour, thickness, cv2.LINE_AA, 4)
            if ids is not None:
                cv2.polylines(ids, [line], False, defect.plane, thickness, cv2.LINE_8, 4)

    def _lit_defect_colours(self):
        """Each defect's colours under the light its blade face gets."""
        turbine = self.world.turbine
        out = []
        for defect in self.scene.defects:
            normal = turbine.normal if defect.front else -turbine.normal
            light = float(self.lighting.light(normal[None, :])[0])
            albedo = [c for _, c in defect.polygons] + [c for _, c, _ in defect.lines]
            out.append([tuple(float(min(255.0, v * light)) for v in c) for c in albedo])
        return out

    def _image_motion(self, previous: Transform, view: View) -> Tuple[float, float]:
        """Median canvas displacement (px) of scene points over the exposure, from the previous pose."""
        width, height = self.lens.canvas_size
        xs, ys = np.meshgrid(np.linspace(0.2, 0.8, 3) * width, np.linspace(0.2, 0.8, 3) * height)
        pixels = np.column_stack([xs.ravel(), ys.ravel(), np.ones(9)])
        rays = pixels @ view.K_inv.T
        world_rays = rays @ view.R_wc.T
        h = max(float(view.position[2]), _MIN_CAMERA_HEIGHT)
        depth = np.where(world_rays[:, 2] < -1e-6, h / np.maximum(-world_rays[:, 2], 1e-6), 1000.0)
        depth = np.minimum(depth, self.world.distance_to_hub * 3.0)
        points = view.position + world_rays * depth[:, None]
        try:
            before = View(previous, view.K)
        except ValueError:
            return 0.0, 0.0
        camera = before.to_camera(points)
        ok = camera[:, 2] > NEAR
        if not ok.any():
            return 0.0, 0.0
        moved = pixels[ok, :2] - before.project(camera[ok])
        dx, dy = np.median(moved, axis=0) * _EXPOSURE_FRACTION
        return float(dx), float(dy)


def _slices(polygon: np.ndarray, width: int, height: int) -> List[np.ndarray]:
    """A slanted strip cut into vertical slices, so their bounding boxes waste few pixels."""
    roi = bounding_roi(polygon, width, height)
    if roi is None:
        return []
    x0, y0, x1, y1 = roi
    area = polygon_area(polygon)
    box = float((x1 - x0) * (y1 - y0))
    if area >= 0.4 * box or x1 - x0 < 64:
        return [polygon]
    count = int(min(6, math.ceil(box / max(area, 1.0)), (x1 - x0) // 32))
    edges = np.linspace(x0 - 0.5, x1 - 0.5, count + 1)
    pieces = []
    for a, b in zip(edges[:-1], edges[1:]):
        piece = clip_halfplane(clip_halfplane(polygon, np.array([1.0, 0.0, -a])), np.array([-1.0, 0.0, b + 0.5]))
        if len(piece) >= 3:
            pieces.append(piece)
    return pieces



__all__ = ["SceneRenderer"]
