"""Procedural textures of the simulated world, made once from the scenario's seed.

Feature-based SLAM needs corners and blobs at many scales, at every distance it looks at: the
ground (grass, dry grass, dirt or gravel, with patches, clumps, stones and flowers), the far
ring of scenery (hills, tree lines, buildings with windows), nearby trees, and a sky with clouds.
Everything comes from numpy/OpenCV noise and a fixed seed: nothing is downloaded, and the same
scenario always gives the same bytes. The sun's light is baked into the textures (it does not move).

Textures are cached per (environment, sun, seed): building them takes one or two seconds, and a
simulator, a test or a benchmark asks for the same ones many times. One set holds about 100 MB,
most of it the ground's finest mip level tiled 2 x 2 (see MAX_LEVEL_TEXELS).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Callable, Tuple

import cv2
import numpy as np

from wind_turbine_inspection.sim.render.lighting import Lighting
from wind_turbine_inspection.sim.render.noise import (
    fractal_noise,
    noise_1d,
    smooth_noise,
    smoothstep,
    wrapped_gradient,
)
from wind_turbine_inspection.sim.scenario import EnvironmentConfig, LightingConfig

GROUND_TILE = 2048  # texels: the ground texture repeats every GROUND_TILE * ground_texture_m metres
# Each mip level is tiled at least twice per side, so the camera always has half a tile of texture
# around it (warpPerspective is fast inside its source and slow where it must wrap around), and
# coarser levels further, up to this size, to cover the far ground they draw.
MAX_LEVEL_TEXELS = 2048
SKY_TEXELS = 1024
CLOUD_HEIGHT = 1000.0  # m, the cloud ceiling plane
SKY_EXTENT = 12000.0  # m, half the side of the sky plane's texture (beyond: the horizon colour)
RING_WIDTH = 4096  # texels around the full circle of distant scenery
RING_HEIGHT = 112  # texels from the ground up (the ring's texels are about as wide as they are tall)
RING_FACETS = 16  # vertical facets of the ring (RING_WIDTH / RING_FACETS texels each): few, as each costs a call
TREE_SIZE = (128, 256)  # (width, height) of a tree sprite
TREE_VARIANTS = 4


@dataclasses.dataclass(frozen=True, eq=False)
class GroundTexture:
    """The ground plane's texture as a mip pyramid; level L is tiled `tiles[L]` times per side."""

    levels: Tuple[np.ndarray, ...]  # RGB uint8, level L has texels of metres_per_texel * 2**L
    tiles: Tuple[int, ...]
    metres_per_texel: float
    mean_colour: Tuple[float, float, float]

    @property
    def tile_metres(self) -> float:
        return GROUND_TILE * self.metres_per_texel


@dataclasses.dataclass(frozen=True, eq=False)
class SkyTexture:
    """Sky gradient and clouds on a horizontal plane at `height` m, centred above the world origin."""

    image: np.ndarray  # RGB uint8, SKY_TEXELS square
    metres_per_texel: float
    height: float
    horizon_colour: Tuple[int, int, int]


@dataclasses.dataclass(frozen=True, eq=False)
class RingTexture:
    """The panorama of distant scenery; column RING_WIDTH repeats column 0 so facets can sample across."""

    rgb: np.ndarray  # RING_HEIGHT x (RING_WIDTH + 1) x 3 uint8, haze baked in
    alpha: np.ndarray  # RING_HEIGHT x (RING_WIDTH + 1) uint8, 255 = scenery, 0 = sky
    radius: float  # m, around the world origin (the tower base)
    height: float  # m of the top texel row above the ground


@dataclasses.dataclass(frozen=True, eq=False)
class TreeSprite:
    """A tree's picture for the two crossed vertical quads of a nearby tree."""

    rgb_lit_from_left: np.ndarray  # H x W x 3 uint8
    rgb_lit_from_right: np.ndarray
    alpha: np.ndarray  # H x W uint8, 255 = tree
    aspect: float  # width / height of the tree


@dataclasses.dataclass(frozen=True, eq=False)
class TextureSet:
    ground: GroundTexture
    sky: SkyTexture
    ring: RingTexture
    trees: Tuple[TreeSprite, ...]
    haze_colour: Tuple[int, int, int]


def haze_fraction(distance: float, fog_distance: float) -> float:
    """How far (0..1) the colour of something `distance` m away has faded into the horizon haze."""
    return 1.0 - 2.0 ** (-max(distance, 0.0) / fog_distance)


def build_textures(environment: EnvironmentConfig, lighting: LightingConfig, seed: int) -> TextureSet:
    """All textures of a scenario. Deterministic: the same arguments give identical arrays (read-only)."""
    # only the sun's direction and brightness reach the textures: noise or exposure changes reuse them
    return _build_textures(environment, LightingConfig(sun_azimuth_deg=lighting.sun_azimuth_deg,
                                                       sun_elevation_deg=lighting.sun_elevation_deg,
                                                       brightness=lighting.brightness), int(seed))


@functools.lru_cache(maxsize=3)
def _build_textures(environment: EnvironmentConfig, lighting: LightingConfig, seed: int) -> TextureSet:
    light = Lighting.from_config(lighting, environment)
    # one independent stream per texture, so changing one recipe leaves the others' bytes alone
    streams = [np.random.default_rng([seed, 0x7E47, i]) for i in range(4)]
    haze = tuple(int(c) for c in environment.sky_horizon)
    textures = TextureSet(ground=_ground_texture(environment, light, streams[0]),
                          sky=_sky_texture(environment, streams[1]),
                          ring=_ring_texture(environment, light, streams[2]),
                          trees=tuple(_tree_sprite(i, light, streams[3]) for i in range(TREE_VARIANTS)),
                          haze_colour=haze)
    for array in _arrays(textures):
        array.flags.writeable = False
    return textures


def _arrays(textures: TextureSet):
    yield from textures.ground.levels
    yield textures.sky.image
    yield textures.ring.rgb
    yield textures.ring.alpha
    for tree in textures.trees:
        yield from (tree.rgb_lit_from_left, tree.rgb_lit_from_right, tree.alpha)


def _to_uint8(image: np.ndarray) -> np.ndarray:
    return np.clip(image + 0.5, 0.0, 255.0).astype(np.uint8)


def _lerp(a, b, t: np.ndarray) -> np.ndarray:
    """Per-pixel blend of colours a and b (RGB or H x W x 3) by t (H x W), in two passes over the image."""
    a = np.asarray(a, dtype=np.float32)
    b = np.asarray(b, dtype=np.float32)
    out = (b - a) * np.asarray(t, dtype=np.float32)[..., None]
    out += a
    return out


def _mix(base: np.ndarray, colour, t: np.ndarray, scratch: np.ndarray) -> None:
    """base <- base + (colour - base) * t in place (scratch: a buffer shaped like base, to spare allocations)."""
    np.subtract(np.asarray(colour, dtype=np.float32), base, out=scratch)
    scratch *= np.asarray(t, dtype=np.float32)[..., None]
    base += scratch


def _draw_wrapped(image: np.ndarray, draw: Callable[[np.ndarray, Tuple[float, float]], None],
                  centre: Tuple[float, float], margin: float) -> None:
    """Draw a shape at `centre` and again at its periodic copies when it crosses the image border."""
    height, width = image.shape[:2]
    x, y = centre
    xs = [x] + ([x + width] if x < margin else []) + ([x - width] if x > width - margin else [])
    ys = [y] + ([y + height] if y < margin else []) + ([y - height] if y > height - margin else [])
    for cx in xs:
        for cy in ys:
            draw(image, (cx, cy))


# --- ground --------------------------------------------------------------------------------------


def _ground_texture(environment: EnvironmentConfig, light: Lighting, rng: np.random.Generator) -> GroundTexture:
    size = GROUND_TILE
    recipe = {"grass": _grass, "dry_grass": _dry_grass, "dirt": _dirt, "gravel": _gravel}[environment.ground]
    albedo, relief = recipe(rng, size)
    # relief shading: slopes facing the sun are brighter (the texture's x, y are the world's x, y)
    gx, gy = wrapped_gradient(relief)
    sun = light.sun_horizontal
    slope_light = 1.0 + np.clip(gx * sun[0] + gy * sun[1], -0.6, 0.6) * min(1.0, 2.0 * light.sun)
    lit = albedo * (light.ground_light * slope_light)[..., None]
    level0 = _to_uint8(lit)
    # the coarser levels: 2x2 box averages, which keep the tiling exact
    levels = [level0]
    while levels[-1].shape[0] > 2:
        prev = levels[-1]
        levels.append(cv2.resize(prev, (prev.shape[1] // 2, prev.shape[0] // 2), interpolation=cv2.INTER_AREA))
    tile_metres = size * environment.ground_texture_m
    coverage = 2.0 * (environment.horizon_distance + 100.0)  # the ground a camera inside the ring can see
    tiles, tiled = [], []
    for image in levels:
        count = min(int(math.ceil(coverage / tile_metres)), MAX_LEVEL_TEXELS // image.shape[0])
        count = max(2, count)
        tiles.append(count)
        tiled.append(np.ascontiguousarray(np.tile(image, (count, count, 1))) if count > 1 else image)
    mean = tuple(float(c) for c in levels[-1].reshape(-1, 3).mean(axis=0))
    return GroundTexture(levels=tuple(tiled), tiles=tuple(tiles), metres_per_texel=environment.ground_texture_m,
                         mean_colour=mean)


def _speckles(image: np.ndarray, rng: np.random.Generator, count: int, colours, radius: Tuple[float, float]):
    """Small round spots (flowers, pebbles): the sharp blobs ORB detects best."""
    size = image.shape[0]
    xs, ys = rng.uniform(0, size, count), rng.uniform(0, size, count)
    radii = rng.uniform(radius[0], radius[1], count)
    picks = rng.integers(0, len(colours), count)
    shades = rng.uniform(0.8, 1.15, count)
    for x, y, r, pick, shade in zip(xs, ys, radii, picks, shades):
        colour = tuple(float(c) * shade for c in colours[pick])
        _draw_wrapped(image, lambda img, c, rr=r, col=colour: cv2.circle(
            img, (int(round(c[0] * 4)), int(round(c[1] * 4))), max(1, int(round(rr * 4))), col, -1,
            cv2.LINE_AA, 2), (x, y), 8)


def _stones(rng: np.random.Generator, size: int, scale: float, coverage: float):
    """A field of stones: (mask 0..1, per-stone brightness, height) from thresholded fine noise."""
    body = fractal_noise(rng, (size, size), [scale, scale * 2.5], [1.0, 0.5])
    threshold = float(np.quantile(body[::4, ::4], 1.0 - coverage))
    mask = smoothstep(threshold, threshold + 0.35, body)
    tone = smooth_noise(rng, (size, size), scale * 0.8)
    height = mask * (0.6 + 0.4 * np.clip(body - threshold, 0, 2.0))
    return mask, tone, height


def _grass(rng: np.random.Generator, size: int):
    shape = (size, size)
    patches = fractal_noise(rng, shape, [160.0, 48.0], [1.0, 0.6])
    base = _lerp((48, 78, 30), (88, 120, 50), smoothstep(-1.6, 1.6, patches))
    clumps = fractal_noise(rng, shape, [10.0, 4.0, 1.5], [0.5, 0.8, 0.7])
    base *= (1.0 + 0.16 * clumps)[..., None]
    scratch = np.empty_like(base)
    dry = smoothstep(1.0, 1.7, fractal_noise(rng, shape, [30.0, 8.0], [1.0, 0.5]))
    _mix(base, (150, 140, 82), dry * 0.85, scratch)
    clover = smoothstep(1.2, 1.6, fractal_noise(rng, shape, [6.0, 2.0], [1.0, 0.4]))
    _mix(base, (38, 64, 28), clover * 0.8, scratch)
    soil = smoothstep(1.9, 2.3, fractal_noise(rng, shape, [14.0, 3.0], [1.0, 0.5]))
    _mix(base, (104, 86, 60), soil, scratch)
    _speckles(base, rng, size * size // 900, [(235, 225, 90), (240, 240, 235), (200, 160, 210)], (0.6, 1.6))
    return base, 0.8 * clumps


def _dry_grass(rng: np.random.Generator, size: int):
    shape = (size, size)
    patches = fractal_noise(rng, shape, [160.0, 48.0], [1.0, 0.6])
    base = _lerp((118, 102, 62), (166, 150, 96), smoothstep(-1.6, 1.6, patches))
    clumps = fractal_noise(rng, shape, [10.0, 3.0, 1.2], [0.5, 0.8, 0.8])
    base *= (1.0 + 0.24 * clumps)[..., None]
    scratch = np.empty_like(base)
    green = smoothstep(1.0, 1.6, fractal_noise(rng, shape, [36.0, 9.0], [1.0, 0.5]))
    _mix(base, (92, 104, 56), green * 0.8, scratch)
    soil = smoothstep(1.5, 2.0, fractal_noise(rng, shape, [12.0, 3.0], [1.0, 0.5]))
    _mix(base, (88, 72, 52), soil, scratch)
    tufts = smoothstep(1.3, 1.9, fractal_noise(rng, shape, [2.0, 0.8], [1.0, 0.5]))
    _mix(base, (70, 60, 40), tufts * 0.7, scratch)
    _speckles(base, rng, size * size // 700, [(70, 58, 42), (200, 190, 160), (60, 80, 40)], (0.6, 1.8))
    return base, 1.2 * clumps


def _dirt(rng: np.random.Generator, size: int):
    shape = (size, size)
    patches = fractal_noise(rng, shape, [200.0, 60.0, 16.0], [1.0, 0.6, 0.4])
    base = _lerp((96, 74, 54), (142, 114, 84), smoothstep(-1.8, 1.8, patches))
    grain = fractal_noise(rng, shape, [3.0, 1.0], [1.0, 0.6])
    base *= (1.0 + 0.12 * grain)[..., None]
    scratch = np.empty_like(base)
    wet = smoothstep(1.1, 1.7, fractal_noise(rng, shape, [40.0, 10.0], [1.0, 0.5]))
    _mix(base, (72, 56, 42), wet * 0.8, scratch)
    mask, tone, height = _stones(rng, size, 2.0, 0.10)
    stone = _lerp((120, 112, 100), (185, 175, 160), smoothstep(-1.5, 1.5, tone))
    _mix(base, stone, mask, scratch)
    _speckles(base, rng, size * size // 1600, [(60, 50, 40), (170, 160, 150)], (0.8, 2.2))
    return base, 1.6 * height + 0.4 * patches * 0.1


def _gravel(rng: np.random.Generator, size: int):
    shape = (size, size)
    patches = fractal_noise(rng, shape, [200.0, 50.0], [1.0, 0.5])
    gaps = _lerp((70, 68, 64), (104, 100, 94), smoothstep(-1.5, 1.5, patches))
    mask, tone, height = _stones(rng, size, 1.6, 0.55)
    stone = _lerp((105, 102, 96), (200, 196, 188), smoothstep(-1.6, 1.6, tone))
    warm = smoothstep(0.8, 1.6, smooth_noise(rng, shape, 3.0))
    scratch = np.empty_like(gaps)
    _mix(stone, (170, 140, 110), warm * 0.6, scratch)
    base = gaps
    _mix(base, stone, mask, scratch)
    base *= (1.0 + 0.08 * smoothstep(-2, 2, patches) - 0.04)[..., None]
    _speckles(base, rng, size * size // 2500, [(60, 58, 55), (215, 212, 205)], (1.0, 2.5))
    return base, 2.0 * height


# --- sky -----------------------------------------------------------------------------------------


def _sky_texture(environment: EnvironmentConfig, rng: np.random.Generator) -> SkyTexture:
    """Gradient and clouds on the cloud plane: a texel's elevation seen from the origin sets its colour."""
    size = SKY_TEXELS
    metres = 2.0 * SKY_EXTENT / size
    centre = (size - 1) / 2.0
    yy, xx = np.mgrid[0:size, 0:size].astype(np.float32)
    radius = np.hypot(xx - centre, yy - centre) * metres
    elevation = np.degrees(np.arctan2(CLOUD_HEIGHT, radius))
    # the horizon colour fills the lowest few degrees, the zenith colour wins quickly above
    t = smoothstep(3.0, 50.0, elevation) ** 0.55
    sky = _lerp(environment.sky_horizon, environment.sky_zenith, t.astype(np.float32))
    cover = environment.clouds
    if cover > 0.0:
        body = fractal_noise(rng, (size, size), [32.0, 12.0, 5.0, 2.0], [1.0, 0.7, 0.45, 0.25])
        threshold = float(np.quantile(body, 1.0 - cover)) if cover < 1.0 else float(body.min()) - 1.0
        density = smoothstep(threshold, threshold + 0.9, body)
        thickness = smoothstep(threshold + 0.2, threshold + 2.2, body)
        # clouds fade into the horizon haze (and would alias there anyway)
        density = density * smoothstep(3.5, 9.0, elevation)
        cloud = _lerp((246, 246, 248), (165, 170, 182), thickness * (0.4 + 0.5 * cover))
        sky = sky + (cloud - sky) * density[..., None]
    image = _to_uint8(sky)
    # pre-filter where the plane is seen at grazing angles (far from the centre)
    blurred = cv2.GaussianBlur(image, (0, 0), 2.0)
    far = smoothstep(0.15 * size, 0.4 * size, np.hypot(xx - centre, yy - centre))[..., None]
    image = _to_uint8(image + (blurred.astype(np.float32) - image) * far)
    return SkyTexture(image=image, metres_per_texel=metres, height=CLOUD_HEIGHT,
                      horizon_colour=tuple(int(c) for c in environment.sky_horizon))


# --- distant scenery -----------------------------------------------------------------------------


def _ring_texture(environment: EnvironmentConfig, light: Lighting, rng: np.random.Generator) -> RingTexture:
    width, height = RING_WIDTH, RING_HEIGHT
    texel_angle = 2.0 * math.pi / width
    radius = environment.horizon_distance
    metres = radius * math.tan(texel_angle)  # texel height in metres, about its width
    rgb = np.zeros((height, width, 3), np.float32)
    alpha = np.zeros((height, width), np.float32)
    kinds = {"hills": ("hills",), "trees": ("hills", "trees"), "buildings": ("hills", "buildings"),
             "mixed": ("hills", "trees", "buildings")}[environment.horizon]
    rows = np.arange(height, dtype=np.float32)[:, None]

    def paint(top: np.ndarray, colour: np.ndarray, extra_haze: float) -> None:
        """Cover everything below the silhouette `top` (texel rows from the ground) with `colour`."""
        coverage = np.clip(top[None, :] - (height - 1 - rows) + 0.5, 0.0, 1.0)  # 1 below the line
        colour = colour + (np.asarray(environment.sky_horizon, np.float32) - colour) * extra_haze
        rgb[:] = rgb + (colour - rgb) * coverage[..., None]
        alpha[:] = np.maximum(alpha, coverage)

    # far hills, then nearer hills: always there, so the sky never meets the ground directly
    for layer, (base, amplitude, haze) in enumerate(((34.0, 22.0, 0.35), (18.0, 12.0, 0.15))):
        profile = noise_1d(rng, width, 90.0 - 40.0 * layer) + 0.3 * noise_1d(rng, width, 12.0)
        top = np.clip(base + amplitude * profile, 6.0, height - 8.0)
        texture = fractal_noise(rng, (height, width), [24.0, 6.0, 1.5], [1.0, 0.6, 0.4])
        fields = smoothstep(0.3, 0.6, smooth_noise(rng, (height, width), 10.0))
        green = _lerp((70, 100, 56), (135, 150, 84), fields)
        forest = smoothstep(0.3, 0.7, fractal_noise(rng, (height, width), [8.0, 2.0], [1.0, 0.5]))
        colour = _lerp(green, (26, 44, 26), forest) * (1.0 + 0.25 * texture)[..., None]
        paint(top, colour, haze)
    if "trees" in kinds:
        present = _segments(rng, width, 0.75 if environment.horizon == "trees" else 0.35)
        crowns = _bumps(rng, width, spacing=(3, 8), height=(3.0, 7.0))
        top = np.where(present, 9.0 + 5.0 * noise_1d(rng, width, 40.0).clip(-1, 1) + crowns, 0.0)
        leaves = fractal_noise(rng, (height, width), [3.0, 1.2, 0.6], [1.0, 0.8, 0.5])
        colour = _lerp((16, 30, 14), (82, 112, 52), smoothstep(-1.5, 1.8, leaves))
        colour *= (0.75 + 0.35 * np.clip(rows / height, 0, 1))[..., None]  # darker under the crowns
        paint(top, colour, 0.0)
    if "buildings" in kinds:
        present = _segments(rng, width, 0.5 if environment.horizon == "buildings" else 0.25)
        _paint_buildings(rng, rgb, alpha, present)
    # sun on the scenery (mostly vertical surfaces, some facing it) and aerial perspective
    scenery_light = float(light.light(np.array([[0.0, 0.0, 1.0]]))[0]) * 0.55 + light.sky * 0.3
    haze = haze_fraction(radius, environment.fog_distance)
    colour = rgb * scenery_light
    colour = colour + (np.asarray(environment.sky_horizon, np.float32) - colour) * haze
    image = _to_uint8(colour)
    mask = np.where(alpha > 0.5, 255, 0).astype(np.uint8)
    image = np.concatenate([image, image[:, :1]], axis=1)
    mask = np.concatenate([mask, mask[:, :1]], axis=1)
    return RingTexture(rgb=np.ascontiguousarray(image), alpha=np.ascontiguousarray(mask), radius=radius,
                       height=height * metres)


def _segments(rng: np.random.Generator, width: int, fraction: float) -> np.ndarray:
    """Which columns (a periodic mask) carry a feature, in stretches of a few hundred texels."""
    profile = noise_1d(rng, width, 60.0)
    threshold = float(np.quantile(profile, 1.0 - fraction))
    return profile > threshold


def _bumps(rng: np.random.Generator, width: int, spacing: Tuple[int, int], height: Tuple[float, float]):
    """Tree crowns along a line: rounded bumps of random width and height (periodic)."""
    out = np.zeros(width, np.float32)
    x = 0.0
    while x < width:
        half = rng.uniform(*spacing)
        h = rng.uniform(*height)
        columns = np.arange(int(math.floor(x - half)), int(math.ceil(x + half)) + 1)
        d = (columns - x) / half
        bump = h * np.sqrt(np.clip(1.0 - d * d, 0.0, 1.0)).astype(np.float32)
        np.maximum.at(out, columns % width, bump)
        x += half * rng.uniform(1.2, 2.0)
    return out


def _paint_buildings(rng: np.random.Generator, rgb: np.ndarray, alpha: np.ndarray, present: np.ndarray) -> None:
    """Blocks of buildings with windows: hard corners the far ring needs for tracking."""
    height, width = alpha.shape
    palette = [(190, 182, 170), (150, 140, 130), (176, 120, 96), (205, 200, 188), (120, 124, 132)]
    x = 0
    while x < width:
        w = int(rng.integers(8, 40))
        if present[x % width] and rng.random() < 0.85:
            h = int(rng.integers(6, 30))
            colour = np.asarray(palette[int(rng.integers(len(palette)))], np.float32) * rng.uniform(0.85, 1.1)
            top = height - h
            block = np.empty((h, w, 3), np.float32)
            block[:] = colour
            block[:2] *= 0.6  # roof edge
            window = np.asarray((40, 46, 58), np.float32) * rng.uniform(0.8, 1.4)
            for wy in range(3, h - 2, 4):
                for wx in range(2, w - 2, 4):
                    if rng.random() < 0.85:
                        block[wy:wy + 2, wx:wx + 2] = window
            columns = (np.arange(x, x + w) % width)
            rgb[top:, columns] = block
            alpha[top:, columns] = 1.0
        x += w + int(rng.integers(0, 10))


# --- nearby trees --------------------------------------------------------------------------------


def _tree_sprite(variant: int, light: Lighting, rng: np.random.Generator) -> TreeSprite:
    """A tree picture: trunk and crown with leafy texture; two copies lit from either side."""
    width, height = TREE_SIZE
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    u = (xx - (width - 1) / 2.0) / (width / 2.0)  # -1..1 across
    v = 1.0 - yy / (height - 1)  # 0 at the ground, 1 at the top
    edge = fractal_noise(rng, (height, width), [4.0, 1.5], [1.0, 0.6])
    conifer = variant % 2 == 1
    if conifer:
        crown_bottom = 0.12
        half = np.clip((1.0 - v) / (1.0 - crown_bottom), 0.0, 1.0) * 0.95
        half = half * (0.85 + 0.15 * np.cos((v * 9.0 + variant) * math.pi) ** 2)  # tiers
        crown = (np.abs(u) < half + 0.06 * edge) & (v > crown_bottom)
    else:
        # a broadleaf crown: an ellipse with a ragged edge, bulging where random lobes stick out
        crown_bottom = rng.uniform(0.25, 0.35)
        centre_v = (1.0 + crown_bottom) / 2.0 + 0.02
        radius_v = (1.0 - crown_bottom) / 2.0
        lobes = np.zeros_like(u, dtype=bool)
        for _ in range(7):
            cu, cv = rng.uniform(-0.45, 0.45), centre_v + rng.uniform(-0.5, 0.5) * radius_v
            r = rng.uniform(0.35, 0.55)
            lobes |= ((u - cu) / r) ** 2 + ((v - cv) / (r * radius_v)) ** 2 < 1.0
        core = (u / 0.9) ** 2 + ((v - centre_v) / radius_v) ** 2 < 1.0
        crown = (lobes & core) | ((u / 0.85) ** 2 + ((v - centre_v) / (radius_v * 0.9)) ** 2 < 1.0 + 0.25 * edge)
        crown &= (v <= 1.0 - 0.01) & (np.abs(u) <= 0.99)
    trunk_width = 0.07 if conifer else 0.09
    trunk = (np.abs(u) < trunk_width * (1.0 - 0.3 * v)) & (v < crown_bottom + 0.1)
    leaves = fractal_noise(rng, (height, width), [3.0, 1.2], [1.0, 0.7])
    dark, bright = ((24, 52, 30), (62, 104, 52)) if conifer else ((34, 64, 26), (96, 136, 58))
    colour = _lerp(dark, bright, smoothstep(-1.5, 1.6, leaves))
    # the inside and the bottom of a crown are in its own shade
    depth_shade = 0.7 + 0.3 * smoothstep(crown_bottom, 1.0, v)
    colour *= depth_shade[..., None]
    bark = _lerp((58, 44, 32), (92, 72, 52), smoothstep(-1.0, 1.0, edge))
    colour = np.where(trunk[..., None] & ~crown[..., None], bark, colour)
    mask = crown | trunk
    base_light = light.sky * 0.5 + light.bounce * 0.5
    sun_side = light.sun * 0.8
    pictures = []
    for side in (-1.0, 1.0):  # the sun on the left (-u) or on the right (+u) of the picture
        facing = np.clip(0.5 + 0.5 * side * u + 0.25 * v, 0.0, 1.0)
        lit = colour * (base_light + sun_side * facing)[..., None]
        pictures.append(_to_uint8(lit))
    alpha = np.where(mask, 255, 0).astype(np.uint8)
    return TreeSprite(rgb_lit_from_left=pictures[0], rgb_lit_from_right=pictures[1], alpha=alpha,
                      aspect=0.55 if conifer else 0.8)
