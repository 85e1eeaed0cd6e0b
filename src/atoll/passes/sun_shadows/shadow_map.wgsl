// Depth-only light views (sun cascades, terrain VSM, point-light cube faces): the geometry's own
// vertex stage, seen through one light view-projection chosen by a dynamic offset.
#include "light_depth.wgsl"
#bindings
