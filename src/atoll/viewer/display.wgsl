// The viewer's screen: one resource of the frame graph drawn into the window (letterboxed), in a
// chosen channel and value range, and a probe that reads the raw texel under the cursor.
// {{TEX}} and {{LOAD}} are chosen by texture kind (float, depth, uint; 2D or array) in display.py.

struct View {
    rect: vec4f,      // image area in window pixels: x0, y0, width, height
    lo: f32,          // value range mapped to black..white
    hi: f32,
    mode: u32,        // 0 linear lo..hi, 1 HDR (1 - e^-x, then sRGB), 2 depth (far plane white, sqrt stretch to hi)
    channel: i32,     // -1 = RGB, 0..3 = one channel in grey
    layer: i32,       // array layer of a layered resource
    probe_x: i32,     // texel under the cursor
    probe_y: i32,
    _pad: i32,
}

@group(0) @binding(0) var<uniform> v: View;
@group(0) @binding(1) var src: {{TEX}};

fn fetch(p: vec2i) -> vec4f {
    return {{LOAD}};
}

struct VsOut { @builtin(position) pos: vec4f }

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> VsOut {
    // one triangle that covers the window
    let uv = vec2f(f32((i << 1u) & 2u), f32(i & 2u));
    return VsOut(vec4f(uv * 2.0 - 1.0, 0.0, 1.0));
}

fn srgb(x: vec3f) -> vec3f {
    let c = clamp(x, vec3f(0.0), vec3f(1.0));
    return select(1.055 * pow(c, vec3f(1.0 / 2.4)) - 0.055, c * 12.92, c <= vec3f(0.0031308));
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4f {
    let q = (in.pos.xy - v.rect.xy) / v.rect.zw;
    if (any(q < vec2f(0.0)) || any(q >= vec2f(1.0))) {
        return vec4f(0.09, 0.09, 0.1, 1.0);
    }
    let size = vec2f(textureDimensions(src).xy);
    let p = vec2i(min(q * size, size - 1.0));   // nearest texel: the inspector shows values as they are
    var x = fetch(p);
    var rgb = x.rgb;
    if (v.channel >= 0) {
        rgb = vec3f(x[v.channel]);
    }
    if (v.mode == 1u) {
        return vec4f(srgb(1.0 - exp(-max(rgb, vec3f(0.0)))), 1.0);
    }
    if (v.mode == 2u) {
        let d = rgb.x;
        let g = select(sqrt(clamp(d / max(v.hi, 1e-12), 0.0, 1.0)) * (235.0 / 255.0), 1.0, d >= 1.0);
        return vec4f(vec3f(g), 1.0);
    }
    return vec4f(clamp((rgb - v.lo) / max(v.hi - v.lo, 1e-12), vec3f(0.0), vec3f(1.0)), 1.0);
}

@group(0) @binding(2) var<storage, read_write> probe: vec4f;

@compute @workgroup_size(1)
fn probe_main() {
    let size = vec2i(textureDimensions(src).xy);
    let p = clamp(vec2i(v.probe_x, v.probe_y), vec2i(0), size - 1);
    probe = fetch(p);
}
