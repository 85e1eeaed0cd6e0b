"""The deferred shadow mask: a full-screen compute pass writing one shadow factor per light.

The report: shadows go into a separate screen buffer so the main shaders need not sample shadow
maps; CryEngine 2 kept one light per channel. Per pixel: the world position from linear depth
(P = camera + view_vector * d), optionally the geometric normal from the neighbouring depths
(`normal_offset` > 0 moves P along it against acne; off by default: with back faces in the
cascades the island shows no acne without it, measured against a heightfield ray march), then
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
On lavapipe every branch's texture taps run, so the WGSL counts taps (0 where nothing is looked
up) instead of branching around them, and stops the lamp loop at the first unused table row.
`show_cascade=1` puts (cascade + 1) / 8 into A instead of the third lamp (0: no cascade).
"""

from __future__ import annotations

import wgpu

from ...graph import Pass, Tex

# (resource, bytes per table row once copied into a buffer: whole multiples of 256 for the copy)
TABLES = (("sun_cascades", 256), ("point_shadow_lights", 512), ("terrain_vsm_light", 256))


class ShadowMaskPass(Pass):
    name = "shadow_mask"
    purpose = "deferred shadow mask: per pixel one shadow factor per light (R sun, G/B/A lamps), 1 = lit"
    reads = ("linear_depth", "sun_shadow_maps", "sun_cascades", "point_shadow_atlas", "point_shadow_lights",
             "terrain_vsm", "terrain_vsm_light")
    creates = (Tex("shadow_mask", "rgba8unorm", storage=True, neutral=(1.0, 1.0, 1.0, 1.0), display="unit",
                   about="shadow factor per light: R sun, G, B, A point lights; 1 = lit"),)
    params = {
        "pcf_radius": 1.5,      # texels
        "receiver_bias": 0.5,   # sun: texels of depth
        "normal_offset": 0.0,   # texels along the receiver's depth-buffer normal (0: off, saves 4 loads)
        "blend": 0.15,          # fraction of a cascade box fading into the next
        "point_bias_m": 0.04,   # metres
        "vsm_bias_m": 0.5,      # metres
        "vsm_bleed": 0.4,       # light-bleeding reduction cut-off
        "show_cascade": 0,      # 1: alpha = (cascade + 1) / 8
        "vsm_bias_per_m": 0.002,  # extra VSM bias per metre from the camera: far terrain is drawn coarser
        "sun_bias_per_m": 0.003,  # the same for the cascades (terrain LOD error grows with distance)
        "far_cascade": 2,       # cascades from this one on filter with 4 taps instead of 8
        "point_bias_per_m": 0.02,  # extra lamp bias per metre of distance: rays from a low lamp graze the sand
    }

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "shadow_mask.wgsl")
        self.pipeline = ctx.pipeline(self.name, lambda: ctx.device.create_compute_pipeline(
            label=self.name, layout="auto", compute={"module": module, "entry_point": "main"}))
        self.buffers = {}
        for name, row in TABLES:
            w, h = ctx.size_of(name)
            buf = ctx.device.create_buffer(label=f"{name}-copy", size=row * h,
                                           usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST)
            self.buffers[name] = (buf, row, w, h)
        filt = "linear"
        self.sampler = ctx.device.create_sampler(compare="less-equal", mag_filter=filt, min_filter=filt,
                                                 address_mode_u="clamp-to-edge", address_mode_v="clamp-to-edge")
        b = self.buffers
        entries = [
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 1, "resource": ctx.view("linear_depth")},
            {"binding": 2, "resource": ctx.view("sun_shadow_maps")},
            {"binding": 3, "resource": {"buffer": b["sun_cascades"][0]}},
            {"binding": 4, "resource": ctx.view("point_shadow_atlas")},
            {"binding": 5, "resource": {"buffer": b["point_shadow_lights"][0]}},
            {"binding": 6, "resource": ctx.view("terrain_vsm")},
            {"binding": 7, "resource": {"buffer": b["terrain_vsm_light"][0]}},
            {"binding": 8, "resource": self.sampler},
            {"binding": 9, "resource": {"buffer": ctx.params_buffer(self.name)}},
            {"binding": 10, "resource": ctx.view("shadow_mask")},
        ]
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=entries)
        self.grid = ctx.groups(*ctx.size_of("shadow_mask"))

    def encode(self, ctx, encoder) -> None:
        ctx.params_buffer(self.name)
        for name, (buf, row, w, h) in self.buffers.items():
            encoder.copy_texture_to_buffer({"texture": ctx.textures[name], "mip_level": 0, "origin": (0, 0, 0)},
                                           {"buffer": buf, "offset": 0, "bytes_per_row": row, "rows_per_image": h},
                                           (w, h, 1))
        cp = ctx.compute_pass(encoder)
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, self.bind)
        cp.dispatch_workgroups(*self.grid)
        cp.end()
