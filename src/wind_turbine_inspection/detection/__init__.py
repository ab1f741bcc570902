"""Turbine detection (issue 4): hub pixel, blade angles and lengths from one image, ROS-free.

    from wind_turbine_inspection.detection import TurbineDetector, load_detector_config
    detector = TurbineDetector(load_detector_config("sim"))   # or "outdoor", or a YAML path
    detection = detector.detect(rgb)                          # H x W x 3 uint8 RGB

Modules, one concept each: `config` (the YAML schema), `segmentation` (HSV / L*a*b* / Otsu,
morphology), `lines` (blur, Canny, Hough, probabilistic Hough, LSD), `hub` (where lines meet),
`grouping` (segments -> blades, tower and clutter rejection), `detector` (the pipeline),
`temporal` (filtering across video frames), `overlay` (the debug image), `detection` (the result).
"""

from wind_turbine_inspection.detection.config import DetectorConfig, detector_config_from_mapping, load_detector_config
from wind_turbine_inspection.detection.detection import Detection, Segment
from wind_turbine_inspection.detection.detector import TurbineDetector
from wind_turbine_inspection.detection.temporal import TemporalFilter

__all__ = ["Detection", "DetectorConfig", "Segment", "TemporalFilter", "TurbineDetector",
           "detector_config_from_mapping", "load_detector_config"]
