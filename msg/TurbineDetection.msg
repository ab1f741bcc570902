# The turbine's hub and blades detected in one camera image.
# header.stamp is the image's stamp; header.frame_id is the camera's optical frame.
Header header

# False when no turbine was found; then every other field but method and the image size is empty.
bool found

# Hub position in pixels of the (distorted) image as published by the camera.
float64 hub_u
float64 hub_v

# One entry per blade: angle in radians counter-clockwise from the image +u axis, with v pointing
# down (so pi/2 points up in the image), in [0, 2*pi); and the visible blade length from the hub.
float64[] blade_angles
float64[] blade_lengths_px

# 0 (guess) to 1 (certain).
float64 confidence

# Which pipeline produced it, e.g. "hsv+hough" or "lab+lsd".
string method

# The line segments the estimate was built from, each tagged with its blade.
LineSegment[] segments

uint32 image_width
uint32 image_height
