// lavapipe hands each of its threads a contiguous run of a dispatch's workgroups: in dispatch
// order the top half of the screen (mostly sky) would go to one thread and the ground to the
// other, and a pass whose cost differs between sky and ground waits on the busier one. Workgroup
// rows are interleaved instead (even rows first, then odd), so both get the same mix. For 8x8
// workgroups dispatched over the screen; every pixel is still visited exactly once.
fn balanced_pixel(group: vec3u, groups: vec3u, local: vec3u) -> vec2u {
    let half = (groups.y + 1u) / 2u;
    let row = select(2u * (group.y - half) + 1u, 2u * group.y, group.y < half);
    return vec2u(group.x, row) * 8u + local.xy;
}
