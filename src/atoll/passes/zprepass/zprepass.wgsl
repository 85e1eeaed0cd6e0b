// Z-prepass: hardware depth from the shared vertex stage, linear depth into the R32F target.
#include "geometry.wgsl"
#bindings

@vertex
fn vs_main(v: VertexIn) -> GeometryOut {
    return transform(v);
}

@fragment
fn fs_main(in: GeometryOut) -> @location(0) vec4f {
    // From the interpolated view z, not frag_coord.z: exact and linear in depth.
    return vec4f(in.view_z * frame.cam.z, 0.0, 0.0, 1.0);
}
