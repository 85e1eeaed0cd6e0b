// Objects into the z-prepass: hardware depth and linear depth, as the terrain's prepass does.
#include "objects_geometry.wgsl"

@vertex
fn vs_main(v: ObjectVertex, @builtin(instance_index) i: u32) -> ObjectOut {
    return object_transform(v, i);
}

@fragment
fn fs_main(in: ObjectOut) -> @location(0) vec4f {
    return vec4f(in.view_z * frame.cam.z, 0.0, 0.0, 1.0);
}
