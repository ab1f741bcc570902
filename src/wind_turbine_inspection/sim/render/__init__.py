"""The simulated camera: renders the world of a scenario into the images a drone's camera publishes.

`SceneRenderer(scenario, camera).render(world_from_camera, time_s, frame_index)` gives the RGB
image, `render_depth` the true optical depth and `render_labels` what each pixel sees (the label
constants below). Modules: `noise` and `textures` (procedural, from the seed), `lighting` (sun,
sky, exposure drift), `scene` (the world as plane patches), `planar` (homographies, clipping),
`sensor` (lens map, exposure table, noise, motion blur), `renderer` (the painter's algorithm).
"""

from wind_turbine_inspection.sim.render.renderer import SceneRenderer
from wind_turbine_inspection.sim.render.scene import (
    BLADE,
    DEFECT,
    GROUND,
    HUB,
    LABEL_NAMES,
    NACELLE,
    SCENERY,
    SKY,
    TOWER,
    TREE,
)

__all__ = ["BLADE", "DEFECT", "GROUND", "HUB", "LABEL_NAMES", "NACELLE", "SCENERY", "SKY", "TOWER", "TREE",
           "SceneRenderer"]
