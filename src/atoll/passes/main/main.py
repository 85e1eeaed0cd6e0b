"""The HDR main pass: geometry shaded once per pixel into rgba16float, depth EQUAL, no depth writes.

For now: sun diffuse and a hemispheric sky ambient over materials by height and slope, and a plain
sea. AO (`ao`: min of SSAO in R and terrain AO in G) darkens the ambient term only. The deferred
shadow mask (`shadow_mask`) scales the sun's diffuse (R) and each point light's diffuse
(G, B, A; shaders/point_lights.wgsl, the lights from scene/lights.py, uploaded every frame).
Metals, vegetation, the ocean and fog arrive with their own issues.

Terrain detail (docs/geometry.md#main): tiling normal maps (sand ripples, grass tufts, rock
cracks; BC5, decoded to rg8 on lavapipe like the objects' maps) and albedo factor maps (dry and
wet sand, grass, forest floor, rock; BC1 / rgba8), made at start-up in numpy
(scene/textures.py), read at two scales (`detail_scale` and 4.7x it, so neither tile repeats
visibly) on the biplanar planes the base colour uses (shaders/terrain_albedo.wgsl: no streaks
down cliffs), faded to the base normal and colour between half and all of `detail_distance`. Only the fine
normal tap filters between mip levels; the coarse normal and both albedo factors read the nearest
level (`detail_mip_sampler`): low-contrast layers where a level step does not show, and lavapipe's
trilinear taps were about a tenth of the pass at 1280x720 (images differ by < 0.3/255 on average).
They sit in this first pass, where the terrain is lit, rather than the second (caustics) pass:
a second pass can only add light, not bend the normal the sun light was computed with, and
redrawing all the terrain on lavapipe costs its vertex shading again.
"""

from __future__ import annotations

from ...draw import draw_scene
from ...draw.terrain import geometry_pipeline
from ...graph import Buffer, Image, Input, Pass, Program, Sampler, Setting
from ...scene.lights import pack_lights
from ...scene.textures import build_terrain_detail, build_terrain_detail_albedo, upload


def _detail_texture(p, ctx):
    """The terrain's detail normals: BC5 on GPUs, decoded rg8 where BC is slow or absent."""
    use_bc = ctx.gpu.has("texture-compression-bc") and not ctx.gpu.is_software
    return upload(ctx.device, build_terrain_detail(), use_bc, "terrain-detail-normals")


def _detail_albedo_texture(p, ctx):
    """The terrain's detail albedo factors: BC1 on GPUs, decoded rgba8 on the software adapter."""
    use_bc = ctx.gpu.has("texture-compression-bc") and not ctx.gpu.is_software
    return upload(ctx.device, build_terrain_detail_albedo(), use_bc, "terrain-detail-albedo")


class MainPass(Pass):
    name = "main"
    purpose = "HDR lighting of all geometry, depth test EQUAL against the prepass, no depth writes"
    inputs = ("depth", "linear_depth", "ao", "shadow_mask", Input("vegetation_batches", optional=True))
    modifies = ("hdr_color",)
    buffers = (Buffer("point_lights", "PointLights", size=len(pack_lights([]))),)
    settings = {
        "detail_strength": Setting(0.9, "terrain detail normals: how far they bend the normal (0: off)",
                                   range=(0, 4)),
        "detail_scale": Setting(4.0, "metres per tile of the finer detail scale (the coarser: 4.7x)",
                                range=(0.01, 1000)),
        "detail_albedo": Setting(1.0, "terrain detail albedo: how much of its factor applies (0: off)",
                                 range=(0, 1)),
        "detail_distance": Setting(40.0, "metres where the detail has faded (from half of it)", range=(0.1, 1e4)),
    }
    images = (Image("detail_normals", wgsl="texture_2d_array<f32>", texture=_detail_texture),
              Image("detail_albedo", wgsl="texture_2d_array<f32>", texture=_detail_albedo_texture))
    samplers = (Sampler("detail_sampler", address=("repeat", "repeat"), mipmap="linear"),
                Sampler("detail_mip_sampler", address=("repeat", "repeat"), mipmap="nearest"))
    programs = {"terrain": Program("main.wgsl", ("frame", "ao", "shadow_mask", "point_lights", "detail_normals",
                                                 "detail_albedo", "detail_sampler", "detail_mip_sampler", "settings"))}

    def setup(self, ctx) -> None:
        self.pipeline = geometry_pipeline(ctx, ctx.program(self, "terrain"), self.name, "rgba16float",
                                          depth_write=False, depth_compare="equal")

    def update(self, ctx) -> None:
        ctx.write_buffer(self, "point_lights", pack_lights(ctx.inputs.scene.lights))

    def encode(self, ctx, encoder) -> None:
        rp = ctx.render_pass(
            encoder,
            color_attachments=[{"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"}],
            depth_stencil_attachment={"view": ctx.view("depth"), "depth_read_only": True,
                                      "stencil_read_only": True})
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, ctx.program(self, "terrain").bind_group(ctx))
        draw_scene(ctx, rp, ctx.inputs.drawables.camera, "main", ctx.get("vegetation_batches"))
        rp.end()
