"""Water reflection texture: the frame's first drawing pass (docs/water.md#reflection).

The camera's view-projection composed with the mirror about z = level (scene/water.py), so a point
above the water lands at the screen position of its mirror image and the ocean fetches a flat
pixel's reflection at its own screen UV. Half screen size, rgba16float (Crytek's GDC 2008 talk
(docs/water.md#reflection): half res; the format is unconfirmed); `scale` sets the size (a
quarter at the low and medium presets, full size at very_high: under the waves' distortion a
quarter-size mirror looks the same at sea and costs about half on lavapipe, 106 -> 59 cpu-ms at
1280x720). Simplified shaders: terrain base colour lit by the unshadowed sun and the
sky ambient, then the sky along the reflected rays: the sky pass's own model (the atmosphere
LUT with the phase functions applied per pixel, shaders/atmosphere.wgsl sky_model, with the sky
pass's mie_g), so a mirrored direction matches the sky pass's pixel; the moon and its corona at
reduced cost (an untextured disc, sky_moon_simple) and the stars (dimmed: `stars`). The reflection runs before the
sky pass, so it keeps its own copy of the LUT (`sky_table`, re-uploaded when the sun or the moon
moved, from the same cached state). The high clouds too, at reduced cost: the same density, mip
chain and shading with the high_clouds pass's settings, but 3 trace taps of a longer stride for
its 8 (shaders/high_cloud.wgsl). The large objects are drawn by their drawable.

Choices where the reference is silent: geometry below the plane is clipped by a fragment discard
(Crysis's method is unconfirmed; an oblique near plane would also cull, but the discard is exact
and portable); the mirror swaps the winding, so front faces are culled; patches wholly under the
water are skipped and the rest drawn at a coarser LOD (`lod_distance`); the plants as impostors
whatever their distance, culled for this view on the GPU by the vegetation pass (which runs before
this one; `vegetation` 0 leaves them out); updated every frame (the
report's time-sliced "reflection update" is unconfirmed and not needed at this scene's cost).
"""

from __future__ import annotations

import numpy as np
import wgpu

from ...draw import View
from ...draw.terrain import VERTEX_LAYOUT, light_view_bind_group
from ...draw.terrain_subset import TerrainSubset
from ...graph import DEPTH_STENCIL, Buffer, Image, Input, Pass, Program, Sampler, Setting, Tex
from ...graph.context import unchanged
from ...scene import atmosphere
from ...scene.clouds import cirrus_density, mipped_texture
from ...scene.water import WATER_LEVEL, mirrored_eye, reflection_frustum_planes, reflection_view_proj


class ReflectionPass(Pass):
    name = "reflection"
    purpose = "scene mirrored about the water plane (sky, terrain) into a half-size HDR target"
    inputs = (Input("vegetation_batches", optional=True),)   # this frame's plants (passes/vegetation)
    outputs = (
        Tex("reflection", "rgba16float", scale="scale", display="hdr",
            about="mirrored scene for the water (half size, HDR)"),
    )
    transients = (
        Tex("reflection_depth", DEPTH_STENCIL, scale="scale", neutral=(1.0,), display="depth",
            about="depth of the mirrored scene"),
    )
    settings = {
        "lod_distance": Setting(48.0, "metres per terrain LOD step: coarser than the camera's 96", range=(1, 1e4)),
        "vegetation": Setting(1, "1: the plants as impostors in the reflection; 0: none", choices=(0, 1)),
        "scale": Setting(0.5, "size relative to the screen", range=(0.125, 1), presets={"low": 0.25, "medium": 0.25, "very_high": 1.0}),
        # the waves break each star's mirror image into glints that a half-size target draws as
        # bright dashes all over a night sea (at full strength, once the night was exposed to read)
        "stars": Setting(0.15, "the stars in the mirror, of the sky pass's brightness", range=(0, 1)),
    }
    buffers = (
        # the mirrored view-projection, the water level, 1 / size, the moon's corona, the high clouds
        Buffer("refl", "Reflection", size=144),
        Buffer("sky", "SkyState", size=atmosphere.SKY_STATE_BYTES),   # this frame's sun, moon, stars
        # The objects draw the mirrored view through their light-view pipeline: a LightView
        # (view_proj, position_radius.w = the water level) at dynamic offset 0 (not bound here).
        Buffer("object_view", "LightView", size=256),
    )
    # the sky LUT (the sky pass's, uploaded here too: this pass runs first)
    images = (Image("sky_table", texture=lambda p, ctx: _lut_texture(ctx)),
              Image("clouds", texture=lambda p, ctx: mipped_texture(ctx.device, cirrus_density())))
    samplers = (Sampler("lut_sampler", address=("repeat", "clamp-to-edge")),
                Sampler("wrap_sampler", address=("repeat", "repeat"), mipmap="linear"))
    programs = {"mirror": Program("reflection.wgsl", ("frame", "refl", "sky", "sky_table", "lut_sampler",
                                                      "clouds", "wrap_sampler"))}

    def setup(self, ctx) -> None:
        prog = ctx.program(self, "mirror")
        module = prog.module
        fmt = ctx.formats["reflection_depth"]

        def pipe(label, vs, fs, buffers, cull, compare):
            return ctx.device.create_render_pipeline(
                label=label, layout=prog.pipeline_layout,
                vertex={"module": module, "entry_point": vs, "buffers": buffers},
                primitive={"topology": "triangle-list", "cull_mode": cull, "front_face": "ccw"},
                depth_stencil={"format": fmt, "depth_write_enabled": True, "depth_compare": compare},
                fragment={"module": module, "entry_point": fs, "targets": [{"format": "rgba16float"}]})

        self.terrain = ctx.pipeline(("reflection-terrain", fmt), lambda: pipe(
            "reflection-terrain", "vs_main", "fs_main", [VERTEX_LAYOUT], "front", "less"))
        self.sky = ctx.pipeline(("reflection-sky", fmt), lambda: pipe(
            "reflection-sky", "vs_sky", "fs_sky", [], "none", "less-equal"))
        self.size = ctx.size_of("reflection")
        self.object_bind = light_view_bind_group(ctx, ctx.pass_buffer(self, "object_view"), 80)
        self._terrain = None   # the patches above the water: picked per terrain in encode
        self._lut_key = None

    def update(self, ctx) -> None:
        state = atmosphere.state_for(ctx.inputs.scene.sun)
        tex = ctx.texture_of(self, "sky_table")
        if not unchanged(self._lut_key, (tex, state)):
            atmosphere.write_lut(ctx.device.queue, tex, state)
            self._lut_key = (tex, state)
        # the sky pass's and the high_clouds pass's settings, where those passes are in the frame
        # (a frame without them, e.g. a pass test, mirrors the bare model)
        params, settings = ctx.inputs.params, ctx.inputs.settings
        sky = params.get("sky")
        sizes = (sky["moon_size"], sky["sun_size"]) if sky else ()
        ctx.write_buffer(self, "sky", atmosphere.pack_sky_state(state, *sizes))
        self._moon = [sky["moon_glow"], sky["glow_inner"], sky["glow_outer"], sky["mie_g"]] if sky else \
            [0.0, 1.0, 1.0, atmosphere.MIE_G]
        self._stars = self.values(ctx)["stars"] * (sky["stars"] if sky else 1.0)
        c = params.get("high_clouds")
        on = c is not None and (settings is None or "high_clouds" not in settings.disable)
        self._clouds = [0.0] * 12
        if on:
            t = settings.seconds if settings is not None else 0.0
            self._clouds = [c["height"], c["tile"], c["wind_x"] * t, c["wind_y"] * t,
                            c["step"], c["attenuation"], c["alpha_saturation"], c["horizon_fade"],
                            c["sun_mul"], c["sky_mul"], c["prefilter"], 1.0]

    def _above(self, terrain) -> set:
        """LOD ranges of patches that rise above the water (the rest is clipped away entirely),
        once per terrain (a Renderer switches terrains with the seed or the scene)."""
        if self._terrain is not terrain:
            self.above = {tuple(r) for p in terrain.patches if p.aabb_max[2] > WATER_LEVEL for r in p.lod_ranges}
            self._terrain, self._subset = terrain, None
        return self.above

    def _above_triangles(self, ctx, terrain) -> TerrainSubset:
        """Those patches' triangles not wholly under the water, once per terrain: the fragment
        shader discards every fragment of the rest (beach camera: ~36 % of the terrain's
        triangles drawn here), and lavapipe sets them up on one thread all the same."""
        self._above(terrain)
        if self._subset is None:
            self._subset = TerrainSubset(ctx.device, terrain, self.above,
                                         lambda z, nz: z.max(1) > WATER_LEVEL - 0.01, "reflection")
        return self._subset

    def _mirror(self, ctx, cam, terrain):
        """The mirrored camera's matrix bytes, drawn patches and View: made again only when the
        camera, the terrain, the LOD step or the light-view bind group changed (a still camera
        asks the same each frame)."""
        lod = self.value(ctx, "lod_distance")
        key = (cam._state(), lod)
        kept = getattr(self, "_mirrored", None)
        if kept is not None and kept[0] == key and kept[1] is terrain and kept[2] is self.object_bind:
            return kept[3]
        mirror = reflection_view_proj(cam, WATER_LEVEL)
        mirror_vp = mirror.T.ravel()
        draws = list(filter(self._above(terrain).__contains__, terrain.select_draws(
            mirrored_eye(cam, WATER_LEVEL), reflection_frustum_planes(cam), lod_distance=lod)))   # tuples
        # float32 per element either way: the matrix part packed once, the rest per frame
        made = (mirror_vp.astype(np.float32).tobytes(),
                np.concatenate([mirror_vp, [0.0, 0.0, 0.0, WATER_LEVEL]]).astype(np.float32).tobytes(),
                View.light(cam.eye, mirror, (self.object_bind, [0]), draws))
        self._mirrored = (key, terrain, self.object_bind, made)
        return made

    def encode(self, ctx, encoder) -> None:
        cam = ctx.inputs.camera
        w, h = self.size
        terrain = ctx.inputs.scene.terrain
        mirror_bytes, view_bytes, view = self._mirror(ctx, cam, terrain)
        tail = np.array([WATER_LEVEL, self._stars, 1.0 / w, 1.0 / h, *self._moon, *self._clouds], np.float32)
        ctx.write_buffer(self, "refl", mirror_bytes + tail.tobytes())
        ctx.write_buffer(self, "object_view", view_bytes)
        rp = ctx.render_pass(
            encoder,
            color_attachments=[{"view": ctx.view("reflection"), "clear_value": (0, 0, 0, 1),
                                "load_op": "clear", "store_op": "store"}],
            depth_stencil_attachment=_depth_attachment(ctx))
        bind = ctx.program(self, "mirror").bind_group(ctx)
        rp.set_pipeline(self.terrain)
        rp.set_bind_group(0, bind)
        drawable = ctx.inputs.drawables.terrain
        if drawable.patches and drawable.skirts is not None:   # the renderer's terrain (a test's own
            self._above_triangles(ctx, terrain).draw(ctx, rp, drawable, view.patches, "reflection")
        else:                                                   # meshes are drawn as they are)
            drawable.draw(ctx, rp, view, "reflection")
        if ctx.inputs.drawables.objects is not None:   # the large objects
            ctx.inputs.drawables.objects.draw(ctx, rp, view, "reflection")
        veg = ctx.get("vegetation_batches")
        if veg is not None and self.value(ctx, "vegetation"):   # the plants as impostors (draw/vegetation_reflection.wgsl)
            veg.draw(ctx, rp, view, "reflection")
        rp.set_pipeline(self.sky)
        rp.set_bind_group(0, bind)
        rp.draw(3)
        rp.end()
        ctx.count(draws=1, triangles=1)   # the sky


def _lut_texture(ctx):
    return ctx.device.create_texture(label="reflection:sky_table", format="rgba16float",
                                     size=(atmosphere.LUT_WIDTH, atmosphere.LUT_HEIGHT * atmosphere.LUT_BLOCKS, 1),
                                     usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)


def _depth_attachment(ctx) -> dict:
    att = {"view": ctx.view("reflection_depth"), "depth_clear_value": 1.0,
           "depth_load_op": "clear", "depth_store_op": "store"}
    if "stencil" in ctx.formats["reflection_depth"]:
        att.update(stencil_clear_value=0, stencil_load_op="clear", stencil_store_op="store")
    return att
