"""The simulated world as plane patches, built once per renderer from the scenario.

- the ground: the plane z = 0 (drawn by the renderer from the ground texture's mip levels);
- the ring of distant scenery: RING_FACETS vertical textured facets at horizon_distance;
- nearby trees: each two crossed vertical textured quads, split at the trunk into four halves so
  the painter's algorithm can order them;
- the turbine: convex parts (a tapered tower prism, the nacelle box, a tessellated spinner sphere)
  and the blades as flat plates in the rotor plane, every face flat-shaded with the sun's light;
- defects: small shapes on a blade face's plane.

Every patch has an entry in the plane table (normal n, offset d with n . X = d, and a label), so
the renderer can turn an image of plane ids into an exact depth image.
"""

from __future__ import annotations

import dataclasses
import math
from typing import List, Optional, Tuple

import numpy as np

from wind_turbine_inspection.geometry import TurbineModel, distance_to_segment
from wind_turbine_inspection.sim.detection_truth import defect_frame
from wind_turbine_inspection.sim.render.lighting import Lighting
from wind_turbine_inspection.sim.render.textures import RING_FACETS, RING_HEIGHT, RING_WIDTH, TextureSet
from wind_turbine_inspection.sim.scenario import DefectConfig, Scenario

# labels of `SceneRenderer.render_labels`
SKY, GROUND, SCENERY, TREE, TOWER, NACELLE, HUB, BLADE, DEFECT = range(9)
LABEL_NAMES = ("sky", "ground", "scenery", "tree", "tower", "nacelle", "hub", "blade", "defect")

TOWER_SIDES = 24
HUB_RINGS, HUB_SEGMENTS = 6, 12
TREE_DISTANCE = (15.0, 60.0)  # m from the tower
TREE_HEIGHT = (5.0, 11.0)  # m
TREE_CLEAR_SECTOR = math.radians(40.0)  # no trees within this angle of the takeoff side or the rotor's front
TREE_CLEAR_CORRIDOR = 6.0  # m (plus half the tree's height) around the line from the takeoff spot to the hub
DEFECT_COLOURS = {"erosion": (96, 94, 90), "crack": (34, 32, 30), "lightning": (28, 22, 18)}
BURN_HALO = (92, 64, 44)


@dataclasses.dataclass(frozen=True, eq=False)
class TexturedQuad:
    """A textured plane patch: texel (s, t) (pixel centres) lies at origin + s * axis_u + t * axis_v."""

    origin: np.ndarray
    axis_u: np.ndarray
    axis_v: np.ndarray
    rgb: np.ndarray  # H x W x 3 uint8 (may be a view into a larger texture)
    alpha: np.ndarray  # H x W uint8, nonzero = opaque
    corners: np.ndarray  # 4 x 3 world corners of the opaque area's rectangle, in polygon order
    plane: int  # row of the plane table

    @property
    def centre(self) -> np.ndarray:
        return self.corners.mean(axis=0)


@dataclasses.dataclass(frozen=True, eq=False)
class MeshPart:
    """Flat-shaded faces of one convex turbine part: its front faces never overlap, so need no ordering."""

    name: str
    label: int
    faces: np.ndarray  # F x 4 vertex indices (a triangle repeats its last vertex)
    centres: np.ndarray  # F x 3
    normals: np.ndarray  # F x 3, outward
    colours: Tuple[Tuple[float, float, float], ...]
    planes: np.ndarray  # F plane-table rows
    segment: Tuple[np.ndarray, np.ndarray]  # the part's axis, for the painter's order
    radius: float  # how far the surface stands off that axis
    blade: Optional[int] = None


@dataclasses.dataclass(frozen=True, eq=False)
class DefectShape:
    """A defect drawn on a blade face: filled convex polygons and poly-lines (world points)."""

    index: int
    config: DefectConfig
    front: bool  # drawn on the front face (the rotor's normal side) or the back
    centre: np.ndarray
    polygons: Tuple[Tuple[np.ndarray, Tuple[float, float, float]], ...]
    lines: Tuple[Tuple[np.ndarray, Tuple[float, float, float], float], ...]  # points, colour, width (m)
    plane: int


@dataclasses.dataclass(frozen=True, eq=False)
class Tree:
    base: np.ndarray
    height: float
    halves: Tuple[TexturedQuad, ...]


class PlaneTable:
    """Rows: (normal, offset, label); row 0 is the sky (no plane)."""

    def __init__(self):
        self.normals: List[np.ndarray] = [np.zeros(3)]
        self.offsets: List[float] = [0.0]
        self.labels: List[int] = [SKY]

    def add(self, normal: np.ndarray, point: np.ndarray, label: int) -> int:
        normal = np.asarray(normal, dtype=float)
        normal = normal / np.linalg.norm(normal)
        self.normals.append(normal)
        self.offsets.append(float(normal @ np.asarray(point, dtype=float)))
        self.labels.append(label)
        return len(self.labels) - 1

    def add_unbounded(self, label: int) -> int:
        """A row without a plane (no depth, like the sky) but with a label: the ground beyond the scenery."""
        self.normals.append(np.zeros(3))
        self.offsets.append(0.0)
        self.labels.append(label)
        return len(self.labels) - 1

    def arrays(self):
        return np.array(self.normals), np.array(self.offsets), np.array(self.labels, dtype=np.uint8)


@dataclasses.dataclass(frozen=True, eq=False)
class Scene:
    turbine: TurbineModel
    vertices: np.ndarray  # V x 3, the turbine's
    parts: Tuple[MeshPart, ...]
    defects: Tuple[DefectShape, ...]
    ring: Tuple[TexturedQuad, ...]
    trees: Tuple[Tree, ...]
    ground_plane: int
    far_ground: int  # the ground beyond the ring of scenery: labelled ground, no depth ("beyond the horizon")
    plane_normals: np.ndarray
    plane_offsets: np.ndarray
    plane_labels: np.ndarray


def build_scene(scenario: Scenario, turbine: TurbineModel, textures: TextureSet, lighting: Lighting,
                takeoff: np.ndarray) -> Scene:
    """The world's plane patches; `takeoff` (world position) keeps the trees out of the flight zone."""
    planes = PlaneTable()
    ground = planes.add([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], GROUND)
    far_ground = planes.add_unbounded(GROUND)
    ring = _ring_facets(textures, planes)
    trees = _trees(scenario, turbine, textures, lighting, planes, np.asarray(takeoff, dtype=float))
    vertices: List[np.ndarray] = []
    colour = np.asarray(scenario.turbine.colour, dtype=float)
    parts = [_tower(turbine, vertices, planes, lighting, colour), _nacelle(turbine, vertices, planes, lighting, colour),
             _hub(turbine, vertices, planes, lighting, colour)]
    parts += [_blade(turbine, i, vertices, planes, lighting, colour) for i in range(turbine.n_blades)]
    defects = tuple(_defect(turbine, i, d, planes, scenario.seed) for i, d in enumerate(scenario.turbine.defects))
    normals, offsets, labels = planes.arrays()
    return Scene(turbine=turbine, vertices=np.vstack(vertices), parts=tuple(parts), defects=defects,
                 ring=ring, trees=trees, ground_plane=ground, far_ground=far_ground, plane_normals=normals,
                 plane_offsets=offsets, plane_labels=labels)


# --- scenery -------------------------------------------------------------------------------------


def _ring_facets(textures: TextureSet, planes: PlaneTable) -> Tuple[TexturedQuad, ...]:
    """The ring's facets, each cut down to the rows where its scenery is (above is sky: no pixels to warp)."""
    ring = textures.ring
    columns = RING_WIDTH // RING_FACETS
    texel_height = ring.height / RING_HEIGHT
    up = np.array([0.0, 0.0, 1.0])
    facets = []
    for k in range(RING_FACETS):
        a0, a1 = 2.0 * math.pi * k / RING_FACETS, 2.0 * math.pi * (k + 1) / RING_FACETS
        p0 = ring.radius * np.array([math.cos(a0), math.sin(a0), 0.0])
        p1 = ring.radius * np.array([math.cos(a1), math.sin(a1), 0.0])
        c0 = k * columns
        alpha = ring.alpha[:, c0:c0 + columns + 1]
        opaque_rows = np.nonzero(alpha.any(axis=1))[0]
        top_row = int(opaque_rows[0]) if len(opaque_rows) else RING_HEIGHT - 1
        top = (RING_HEIGHT - top_row) * texel_height  # the top edge of the first opaque row
        # texel column 0 of the view sits on p0, column `columns` on p1; row 0's centre half a texel below `top`
        axis_u = (p1 - p0) / columns
        axis_v = -up * texel_height
        origin = p0 + up * (top - 0.5 * texel_height)
        corners = np.array([p0, p1, p1 + up * top, p0 + up * top])
        plane = planes.add(-(p0 + p1) / 2.0, p0, SCENERY)
        facets.append(TexturedQuad(origin=origin, axis_u=axis_u, axis_v=axis_v,
                                   rgb=ring.rgb[top_row:, c0:c0 + columns + 1], alpha=alpha[top_row:],
                                   corners=corners, plane=plane))
    return tuple(facets)



def _angle_between(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2.0 * math.pi) - math.pi)


def _trees(scenario: Scenario, turbine: TurbineModel, textures: TextureSet, lighting: Lighting,
           planes: PlaneTable, takeoff: np.ndarray) -> Tuple[Tree, ...]:
    """Trees 15-60 m from the tower, out of the flight zone.

    The flight zone: the corridor from the takeoff spot to the hub, and the sectors towards the
    takeoff spot and towards the rotor's front (the drone inspects from there).
    """
    rng = np.random.default_rng([int(scenario.seed), 0x7EE5])
    base = np.asarray(turbine.base, dtype=float)
    placed: List[Tree] = []
    sun = lighting.sun_horizontal
    takeoff_azimuth = math.atan2(takeoff[1] - base[1], takeoff[0] - base[0])
    attempts = 0
    while len(placed) < scenario.environment.trees and attempts < 50 * scenario.environment.trees:
        attempts += 1
        distance = rng.uniform(*TREE_DISTANCE)
        azimuth = rng.uniform(0.0, 2.0 * math.pi)
        height = rng.uniform(*TREE_HEIGHT)
        yaw = rng.uniform(0.0, math.pi / 2.0)
        variant = int(rng.integers(len(textures.trees)))
        if (_angle_between(azimuth, takeoff_azimuth) < TREE_CLEAR_SECTOR
                or _angle_between(azimuth, turbine.facing_yaw) < TREE_CLEAR_SECTOR):
            continue
        position = base + distance * np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
        if distance_to_segment(position[:2], takeoff[:2], turbine.hub[:2]) < TREE_CLEAR_CORRIDOR + height / 2.0:
            continue
        if any(np.linalg.norm(position[:2] - t.base[:2]) < 3.0 for t in placed):
            continue
        sprite = textures.trees[variant]
        width = height * sprite.aspect
        halves = []
        sprite_h, sprite_w = sprite.alpha.shape
        centre_column = (sprite_w - 1) / 2.0
        for quad_yaw in (yaw, yaw + math.pi / 2.0):
            across = np.array([math.cos(quad_yaw), math.sin(quad_yaw), 0.0])
            rgb = sprite.rgb_lit_from_right if across[:2] @ sun > 0.0 else sprite.rgb_lit_from_left
            plane = planes.add(np.cross(across, [0.0, 0.0, 1.0]), position, TREE)
            axis_u = across * (width / sprite_w)
            axis_v = np.array([0.0, 0.0, -height / sprite_h])
            top = position + np.array([0.0, 0.0, height])
            for first, last in ((0, int(centre_column) + 2), (int(centre_column), sprite_w)):
                # texel column c lies at position + axis_u * (c - centre_column)
                origin = top + axis_u * (first - centre_column) + axis_v * 0.5
                left, right = (-0.5, centre_column) if first == 0 else (centre_column, sprite_w - 0.5)
                edge_a = position + axis_u * (left - centre_column)
                edge_b = position + axis_u * (right - centre_column)
                corners = np.array([edge_a, edge_b, edge_b + [0.0, 0.0, height], edge_a + [0.0, 0.0, height]])
                halves.append(TexturedQuad(origin=origin, axis_u=axis_u, axis_v=axis_v, rgb=rgb[:, first:last],
                                           alpha=sprite.alpha[:, first:last], corners=corners, plane=plane))
        placed.append(Tree(base=position, height=height, halves=tuple(halves)))
    return tuple(placed)


# --- the turbine ---------------------------------------------------------------------------------


def _shade(colour: np.ndarray, lighting: Lighting, normals: np.ndarray) -> Tuple[Tuple[float, float, float], ...]:
    lit = np.clip(colour[None, :] * lighting.light(normals)[:, None], 0.0, 255.0)
    return tuple(tuple(float(c) for c in row) for row in lit)


def _part(name: str, label: int, vertex_list: List[np.ndarray], points: np.ndarray, faces: np.ndarray,
          outward: np.ndarray, planes: PlaneTable, lighting: Lighting, colour: np.ndarray,
          segment: Tuple[np.ndarray, np.ndarray], radius: float, blade: Optional[int] = None):
    """A part from its faces; each face's normal is that of its plane, turned to the `outward` side."""
    offset = sum(len(v) for v in vertex_list)
    vertex_list.append(points)
    corners = points[faces]
    centres = corners.mean(axis=1)
    # the diagonals' cross product: the plane normal of a planar quad, or of a triangle with a repeated vertex
    normals = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    normals *= np.sign(np.sum(normals * outward, axis=1))[:, None]
    plane_ids = np.array([planes.add(n, c, label) for n, c in zip(normals, centres)])
    return MeshPart(name=name, label=label, faces=faces + offset, centres=centres, normals=normals,
                    colours=_shade(colour, lighting, normals), planes=plane_ids, segment=segment, radius=radius,
                    blade=blade)


def _tower(turbine: TurbineModel, vertices, planes, lighting, colour) -> MeshPart:
    base = np.asarray(turbine.base, dtype=float)
    top = turbine.tower_top
    angles = 2.0 * math.pi * np.arange(TOWER_SIDES) / TOWER_SIDES
    ring = np.column_stack([np.cos(angles), np.sin(angles), np.zeros(TOWER_SIDES)])
    # vertices on a circle slightly larger than the radius, so the prism's faces touch the true cylinder
    scale = 1.0 / math.cos(math.pi / TOWER_SIDES) ** 0.5
    bottom = base + ring * turbine.tower_base_radius * scale
    upper = top + ring * turbine.tower_top_radius * scale
    points = np.vstack([bottom, upper])
    i = np.arange(TOWER_SIDES)
    j = (i + 1) % TOWER_SIDES
    faces = np.column_stack([i, j, j + TOWER_SIDES, i + TOWER_SIDES])
    mid = angles + math.pi / TOWER_SIDES
    outward = np.column_stack([np.cos(mid), np.sin(mid), np.zeros(TOWER_SIDES)])
    return _part("tower", TOWER, vertices, points, faces, outward, planes, lighting, colour, (base, top),
                 0.5 * (turbine.tower_base_radius + turbine.tower_top_radius))


def _nacelle(turbine: TurbineModel, vertices, planes, lighting, colour) -> MeshPart:
    centre = turbine.nacelle_centre
    axes = (turbine.normal, turbine.right, turbine.up)
    half = (turbine.nacelle_length / 2.0, turbine.nacelle_width / 2.0, turbine.nacelle_height / 2.0)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    points = centre + sum(signs[:, k:k + 1] * axes[k][None, :] * half[k] for k in range(3))
    # vertex index = 4 * (sx > 0) + 2 * (sy > 0) + (sz > 0)
    faces = np.array([[4, 5, 7, 6], [0, 2, 3, 1], [2, 6, 7, 3], [0, 1, 5, 4], [1, 3, 7, 5], [0, 4, 6, 2]])
    normals = np.array([axes[0], -axes[0], axes[1], -axes[1], axes[2], -axes[2]])
    return _part("nacelle", NACELLE, vertices, points, faces, normals, planes, lighting, colour * 0.97,
                 (centre, centre), min(half))


def _hub(turbine: TurbineModel, vertices, planes, lighting, colour) -> MeshPart:
    """The spinner: a sphere tessellated around the rotor axis, a vertex on its front pole."""
    axis, right, up = turbine.normal, turbine.right, turbine.up
    polar = np.linspace(0.0, math.pi, HUB_RINGS + 1)
    azimuth = 2.0 * math.pi * np.arange(HUB_SEGMENTS) / HUB_SEGMENTS
    points = []
    for theta in polar:
        for phi in azimuth:
            direction = math.cos(theta) * axis + math.sin(theta) * (math.cos(phi) * right + math.sin(phi) * up)
            points.append(turbine.hub + turbine.hub_radius * direction)
    points = np.array(points)
    faces = []
    for ring in range(HUB_RINGS):
        for k in range(HUB_SEGMENTS):
            a = ring * HUB_SEGMENTS + k
            b = ring * HUB_SEGMENTS + (k + 1) % HUB_SEGMENTS
            faces.append([a, b, b + HUB_SEGMENTS, a + HUB_SEGMENTS])
    faces = np.array(faces)
    outward = points[faces].mean(axis=1) - turbine.hub
    return _part("hub", HUB, vertices, points, faces, outward, planes, lighting, colour, (turbine.hub, turbine.hub),
                 turbine.hub_radius)


def _blade(turbine: TurbineModel, i: int, vertices, planes, lighting, colour) -> MeshPart:
    """A flat plate in the rotor plane (as TurbineModel.blade_outline), with a front and a back face."""
    outline = turbine.blade_outline(i, samples=2)  # root a, tip a, tip b, root b
    faces = np.array([[0, 1, 2, 3], [3, 2, 1, 0]])
    normals = np.array([turbine.normal, -turbine.normal])
    root = turbine.hub + turbine.blade_direction(i) * turbine.hub_radius
    return _part(f"blade{i}", BLADE, vertices, outline, faces, normals, planes, lighting, colour,
                 (root, turbine.blade_tip(i)), 0.0, blade=i)


def _defect(turbine: TurbineModel, index: int, defect: DefectConfig, planes: PlaneTable, seed: int) -> DefectShape:
    """The defect's shapes on the blade face, clipped to the blade's edges (deterministic from the seed)."""
    rng = np.random.default_rng([int(seed), 0xDEF, index])
    centre, axis, across, chord = defect_frame(turbine, defect)
    front = defect.face == "front"
    normal = turbine.normal if front else -turbine.normal
    plane = planes.add(normal, centre, DEFECT)
    centre_across = defect.offset * chord

    def half_chord(along: float) -> float:
        return 0.49 * float(turbine.blade_chord(defect.position + along / turbine.blade_length))

    def to_world(points_2d: np.ndarray) -> np.ndarray:
        """(along, across) offsets from the defect centre in metres to world points, inside the blade."""
        limited = points_2d.copy()
        for k, (along, off) in enumerate(points_2d):
            h = half_chord(along)
            limited[k, 1] = np.clip(off, -h - centre_across, h - centre_across)
        return centre[None, :] + limited[:, :1] * axis[None, :] + limited[:, 1:2] * across[None, :]

    def blob(radius: float, count: int, roughness: float) -> np.ndarray:
        angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, count))
        radii = radius * rng.uniform(1.0 - roughness, 1.0, count)
        points = np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])
        return _convex_hull_2d(points)

    size = defect.size
    polygons, lines = [], []
    colour = DEFECT_COLOURS[defect.kind]
    if defect.kind == "erosion":
        polygons.append((to_world(blob(size / 2.0, 12, 0.35)), colour))
        for _ in range(5):  # rough: darker pits inside the patch
            shift = rng.uniform(-0.25, 0.25, 2) * size
            pit = blob(size * rng.uniform(0.06, 0.14), 7, 0.4) + shift
            polygons.append((to_world(pit), tuple(0.7 * c for c in colour)))
    elif defect.kind == "crack":
        t = np.linspace(-0.5, 0.5, 7) * size
        wiggle = rng.normal(0.0, 0.06 * size, 7)
        wiggle[3] = 0.0  # the crack passes through its centre
        lines.append((to_world(np.column_stack([wiggle, t])), colour, max(0.004, 0.03 * size)))
    else:  # lightning: a burn spot, brown halo around a black core
        polygons.append((to_world(blob(size / 2.0, 10, 0.3)), BURN_HALO))
        polygons.append((to_world(blob(size * 0.28, 9, 0.35)), colour))
    return DefectShape(index=index, config=defect, front=front, centre=centre, polygons=tuple(polygons),
                       lines=tuple(lines), plane=plane)


def _convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain (counter-clockwise), for the few points of a defect shape."""
    pts = sorted(map(tuple, points))
    if len(pts) < 3:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])
