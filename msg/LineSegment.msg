# One image line segment used by the turbine detector, in pixels (+u right, +v down).
float64 u1
float64 v1
float64 u2
float64 v2
# Index of the blade the segment was grouped into (0, 1, 2 in blade_angles order); -1 = not used.
int32 blade
