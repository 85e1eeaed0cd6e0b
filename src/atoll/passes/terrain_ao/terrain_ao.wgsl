// Terrain AO (docs/ambient-occlusion.md#terrain_ao), into the AO target's G channel.
// vs_box/fs_box: every patch's stretched AABB in one instanced draw, counting in the stencil
// (no colour writes). vs_rect/fs_rect: every patch's screen rectangle in one instanced draw,
// stencil NOT-EQUAL 0, each writing G and the mask where the surface lies over its own patch.
#include "depth.wgsl"

struct Patch {
    lo: vec4f,     // x0, y0, z_min, 1 / patch size
    hi: vec4f,     // x1, y1, z_max, 1 = drawn (0: the patch lies under the sea, skipped)
    tile: vec4f,   // xy: tile origin in the TerrainInfo atlases (texels); z: metres above hi.z
                   // where the patch's AO is 1 everywhere (terrain_ao.py open_above)
}

#bindings

const TILE_INTERVALS = 64.0;   // texels per patch side - 1 (scene/terrain_info.py TILE)
const VEG_UNIT_M = 32.0;       // TerrainInfo1.G * 32 m = vegetation height

// Boxes grow by a few centimetres so that a surface lying exactly on a face shared by two patches
// (their seams) is inside one of them despite rounding; overlaps are harmless, each patch's
// rectangle takes only the surface over its own footprint.
const BOX_MARGIN_M = 0.05;

fn box_corner(p: Patch, unit: vec3f) -> vec3f {
    let lo = vec3f(p.lo.xy, p.lo.z) - BOX_MARGIN_M;                        // bottom at the lowest point
    // stretched upward, no higher than the AO has anything to darken
    let hi = vec3f(p.hi.xy + BOX_MARGIN_M, p.hi.z + min(settings.box_height, p.tile.z));
    return mix(lo, hi, unit);
}

const OFF_SCREEN = vec4f(2.0, 2.0, 2.0, 1.0);   // every corner here: nothing is rasterised

fn box_clip(unit: vec3f, k: u32) -> vec4f {
    let p = patches[k];
    return select(OFF_SCREEN, frame.view_proj * vec4f(box_corner(p, unit), 1.0), p.hi.w > 0.5);
}

@vertex
fn vs_box(@location(0) unit: vec3f, @builtin(instance_index) k: u32) -> @builtin(position) vec4f {
    return box_clip(unit, k);
}

struct Targets {
    @location(0) ao: vec4f,
    @location(1) mask: vec4f,
}

@fragment
fn fs_box() -> Targets {
    return Targets(vec4f(0.0), vec4f(0.0));   // write masks are 0: stencil only
}

struct RectOut {
    @builtin(position) position: vec4f,
    @location(0) view_vec: vec3f,
    @interpolate(flat) @location(1) patch_index: u32,
}

// The screen rectangle of the projected box (a little wider than the box's pixels); the whole
// screen when a corner is at or behind the eye plane, where projecting it means nothing.
fn screen_rect(p: Patch) -> vec4f {
    var lo = vec2f(1.0);
    var hi = vec2f(-1.0);
    for (var c = 0u; c < 8u; c++) {
        let unit = vec3f(f32(c & 1u), f32((c >> 1u) & 1u), f32((c >> 2u) & 1u));
        let clip = frame.view_proj * vec4f(box_corner(p, unit), 1.0);
        if (clip.w <= frame.cam.x) { return vec4f(-1.0, -1.0, 1.0, 1.0); }
        let ndc = clip.xy / clip.w;
        lo = min(lo, ndc);
        hi = max(hi, ndc);
    }
    let pad = 4.0 * frame.screen.zw;   // two pixels in NDC
    return clamp(vec4f(lo - pad, hi + pad), vec4f(-1.0), vec4f(1.0));
}

@vertex
fn vs_rect(@builtin(vertex_index) i: u32, @builtin(instance_index) k: u32) -> RectOut {
    let r = screen_rect(patches[k]);
    // Two triangles: corners (0,0) (1,0) (1,1) / (0,0) (1,1) (0,1) of the rectangle.
    let cx = select(0.0, 1.0, i == 1u || i == 2u || i == 4u);
    let cy = select(0.0, 1.0, i == 2u || i == 4u || i == 5u);
    let ndc = mix(r.xy, r.zw, vec2f(cx, cy));
    var out: RectOut;
    out.position = select(OFF_SCREEN, vec4f(ndc, 0.0, 1.0), patches[k].hi.w > 0.5);
    // The per-vertex view vector (the report's extra vertex stream): linear across the screen.
    out.view_vec = view_vector(vec2f(0.5 + 0.5 * ndc.x, 0.5 - 0.5 * ndc.y));
    out.patch_index = k;
    return out;
}

fn rect_world(in: RectOut) -> vec4f {
    let d = textureLoad(linear_depth, vec2i(in.position.xy), 0).r;
    return vec4f(frame.cam_pos.xyz + in.view_vec * d, d);      // one MAD
}

// Patch by patch: the stencil holds only this patch's marks. No discard here: with one, the
// software rasteriser tests the stencil after the shader, shading the whole rectangle.
@fragment
fn fs_rect(in: RectOut) -> Targets {
    return terrain_ao_at(rect_world(in), patches[in.patch_index]);
}

// Patch by patch with the eye outside the box: its front faces take the marks, shading where the
// depth test passes (the surface lies behind them: inside the box) and zeroing where it fails
// (the surface is in front of the box). Each pixel the box covers has one front-face fragment,
// so this does the front-face clear and the rectangle in one draw over the box's own pixels.
struct FaceOut {
    @builtin(position) position: vec4f,
    @interpolate(flat) @location(0) patch_index: u32,
}

@vertex
fn vs_face(@location(0) unit: vec3f, @builtin(instance_index) k: u32) -> FaceOut {
    var out: FaceOut;
    out.position = box_clip(unit, k);
    out.patch_index = k;
    return out;
}

@fragment
fn fs_face(in: FaceOut) -> Targets {
    let d = textureLoad(linear_depth, vec2i(in.position.xy), 0).r;
    let world = world_position(in.position.xy * frame.screen.zw, d);
    return terrain_ao_at(vec4f(world, d), patches[in.patch_index]);
}

// Batched: the stencil says the surface lies in some patch's box; this rectangle takes it where
// it lies over this patch (the boxes stand side by side: the footprint says which). A discarded
// fragment leaves the stencil for the patch it belongs to.
@fragment
fn fs_rect_own(in: RectOut) -> Targets {
    let w = rect_world(in);
    let p = patches[in.patch_index];
    if (any(w.xy < p.lo.xy) || any(w.xy >= p.hi.xy)) {
        discard;
    }
    return terrain_ao_at(w, p);
}

fn terrain_ao_at(w: vec4f, p: Patch) -> Targets {
    let world = w.xyz;
    let d = w.w;
    // Patch UV from the corner nearest the origin, / patch size; into the patch's atlas tile.
    let uv = saturate((world.xy - p.lo.xy) * p.lo.w);
    let atlas = vec2f(textureDimensions(info0));
    let tc = (p.tile.xy + 0.5 + uv * TILE_INTERVALS) / atlas;
    let s0 = textureSampleLevel(info0, bilinear, tc, 0.0);
    let s1 = textureSampleLevel(info1, bilinear, tc, 0.0);
    let z_terrain = s1.a * (p.hi.z - p.lo.z) + p.lo.z;
    let z_veg = z_terrain + VEG_UNIT_M * s1.g;

    var a = saturate(1.0 - settings.canopy_darkening * (z_veg - world.z));   // darker deeper under the canopy
    let s = s0.a * saturate(1.0 - 0.025 * (z_terrain - world.z));         // static sky, gone 40 m underground
    a = mix(a, 1.0, s);
    a = mix(s, a, saturate(0.5 * (world.z - z_terrain)));                 // the ground itself: static AO
    let f = saturate(pow(d * frame.cam.y / settings.fade_distance, 3.0));   // distance fade
    a = mix(1.0, a, settings.strength * (1.0 - f));
    return Targets(vec4f(0.0, a, 0.0, 0.0), vec4f(1.0));
}
