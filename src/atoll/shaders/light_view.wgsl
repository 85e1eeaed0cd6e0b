// One light view (a sun cascade, the VSM's light box, a point light's cube face, the water
// reflection's mirrored camera), picked by a dynamic offset at group 0 binding 1 (draw/terrain.py
// light_view_layout); binding 0 is the Frame.
struct LightView {
    view_proj: mat4x4f,
    position_radius: vec4f,   // point lights: xyz position, w radius; the reflection: w water level
}

@group(0) @binding(1) var<uniform> light: LightView;
