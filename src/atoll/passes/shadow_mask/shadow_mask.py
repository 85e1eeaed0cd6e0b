"""The deferred shadow mask: a full-screen fragment pass writing one shadow factor per light.

The report: shadows go into a separate screen buffer so the main shaders need not sample shadow
maps; CryEngine 2 kept one light per channel. Per pixel: the world position from linear depth
(P = camera + view_vector * d), the geometric normal from the neighbouring depths (against acne
at the terminator: P moves along it by `normal_offset` texels times sin(N, L), and the compared
depth by `slope_bias` texels times tan(N, L), per cascade: shaders/shadow_sampling.wgsl
slope_normal_bias), then
  R: the sun: the smallest cascade whose box contains P (margin for the kernel); across the outer
     `blend` of the box the next cascade (after the last: lit) takes over for a share of pixels
     growing from 0 to 1, picked by a per-pixel threshold (a dithered blend: one lookup per
     pixel, the seam dissolves into the PCF noise), filtered by an 8-tap
     rotated disc of hardware 2x2 comparisons (every other tap from cascade `far_cascade` on;
     rotation from interleaved gradient noise per pixel: CE5's rotated kernel, our tap count and
     radius), then the darker of that and the terrain VSM
     (Chebyshev bound, light-bleeding cut-off);
  G, B, A: point lights 0..2: the cube face of the major axis of P - light, its tile in the atlas,
     the same rotated kernel clamped into the tile, distances compared with a bias in metres.
Lit is 1; sky pixels are (1, 1, 1, 1), as is the whole mask when the pass is disabled.
Choices where the sources are silent: rgba8unorm (8 bits are plenty for a factor), three lamps.
The light tables arrive as copies of the shadow passes' table textures in storage buffers, copied
at the start of the pass (rows of 16 vec4s, 32 for the lamps: whole multiples of 256 bytes).
On lavapipe every branch's texture taps run, so the WGSL counts taps (0 where nothing is looked
up) instead of branching around them, and stops the lamp loop at the first unused table row.
`show_cascade=1` puts (cascade + 1) / 8 into A instead of the third lamp (0: no cascade).
"""

from __future__ import annotations

from ...graph import Buffer, Fullscreen, Input, Pass, Sampler, Setting, Tex, Use

# (table texture, the buffer it is copied into, bytes per row in the buffer, rows)
TABLES = (("sun_cascades", "sun_table", 256, 5), ("point_shadow_lights", "point_table", 512, 3),
          ("terrain_vsm_light", "vsm_table", 256, 1))


def _vsm_tap(p, ctx) -> dict:
    """rg32float filters only with float32-filterable: without it, four loads mixed by hand."""
    return {"VSM_TAP": "vsm_moments_filtered" if ctx.gpu.has("float32-filterable") else "vsm_moments_bilinear"}


class ShadowMaskPass(Pass):
    name = "shadow_mask"
    purpose = "deferred shadow mask: per pixel one shadow factor per light (R sun, G/B/A lamps), 1 = lit"
    # depth: the prepass's, as the depth attachment that rejects sky pixels (a graph without it,
    # as pass tests build, shades every pixel)
    inputs = ("linear_depth", Input("depth", optional=True), "sun_shadow_maps", "sun_cascades",
              "point_shadow_atlas", "point_shadow_lights", "terrain_vsm", "terrain_vsm_light")
    outputs = (Tex("shadow_mask", "rgba8unorm", neutral=(1.0, 1.0, 1.0, 1.0), display="unit",
                   about="shadow factor per light: R sun, G, B, A point lights; 1 = lit"),)
    settings = {
        "pcf_radius": Setting(1.5, "PCF disc radius in texels", range=(0, 64)),
        "receiver_bias": Setting(0.5, "sun: bias in texels of depth", range=(-64, 64)),
        "normal_offset": Setting(1.0, "texels along the receiver's depth-buffer normal, times sin(N, L) "
                                 "(with slope_bias 0: off, saves 4 loads)", range=(0, 64)),
        "slope_bias": Setting(0.5, "sun: texels of depth times tan(N, L), clamped at 8 (slope-scaled receiver bias)",
                              range=(0, 64)),
        "blend": Setting(0.15, "fraction of a cascade box fading into the next", range=(0, 1)),
        "point_bias_m": Setting(0.04, "lamps: bias in metres of distance", range=(-10, 10)),
        "vsm_bias_m": Setting(0.5, "terrain VSM: bias in metres", range=(-100, 100)),
        "vsm_bleed": Setting(0.4, "light-bleeding reduction cut-off", range=(0, 0.99)),
        "show_cascade": Setting(0, "1: alpha = (cascade + 1) / 8 instead of the third lamp", choices=(0, 1)),
        "vsm_bias_per_m": Setting(0.002, "extra VSM bias per metre from the camera (far terrain is drawn coarser)",
                                  range=(0, 1)),
        "sun_bias_per_m": Setting(0.003, "the same for the cascades (terrain LOD error grows with distance)",
                                  range=(0, 1)),
        "far_cascade": Setting(2, "cascades from this one on filter with 4 taps instead of 8", range=(0, 5)),
        "point_bias_per_m": Setting(0.02, "extra lamp bias per metre of distance (rays from a low lamp graze the sand)",
                                    range=(0, 1)),
    }
    buffers = tuple(Buffer(buf, f"array<vec4f, {row // 16 * rows}>", kind="storage", size=row * rows)
                    for _, buf, row, rows in TABLES)
    samplers = (Sampler("shadow_cmp", "linear", compare="less-equal"), Sampler("vsm_sampler"))
    programs = {"mask": Fullscreen("shadow_mask.wgsl", (
        "frame", "linear_depth", Use("sun_shadow_maps", "sun_maps", wgsl="texture_depth_2d_array"), "sun_table",
        Use("point_shadow_atlas", "point_atlas"), "point_table", Use("terrain_vsm", "vsm"), "vsm_table",
        "shadow_cmp", "vsm_sampler", "settings"), targets=("shadow_mask",), defines=_vsm_tap,
        near_only=lambda p, ctx: "depth" in ctx.textures)}

    def encode(self, ctx, encoder) -> None:
        for tex, buf, row, _ in TABLES:
            w, h = ctx.size_of(tex)
            encoder.copy_texture_to_buffer({"texture": ctx.textures[tex], "mip_level": 0, "origin": (0, 0, 0)},
                                           {"buffer": ctx.pass_buffer(self, buf), "offset": 0, "bytes_per_row": row,
                                            "rows_per_image": h}, (w, h, 1))
        # Only pixels with geometry are shaded (the depth test, before the shader); the sky's
        # keep the clear: lit.
        depth = {"depth_stencil_attachment": {"view": ctx.view("depth"), "depth_read_only": True,
                                              "stencil_read_only": True}} if "depth" in ctx.textures else {}
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("shadow_mask"), "load_op": "clear", "clear_value": (1.0, 1.0, 1.0, 1.0),
             "store_op": "store"}], **depth)
        ctx.program(self, "mask").draw(ctx, rp)
        rp.end()
