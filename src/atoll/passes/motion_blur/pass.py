"""Camera motion blur with depth weighting and the weapon mask (crysis-techniques.md section 22).

Per pixel: P = cam + V d (linear depth), projected with LAST frame's view-projection; the
velocity v = (uv_prev - uv) * size * shutter (pixels) is clamped to `max_pixels`. Parallax makes
near pixels move more under translation (|v| ~ 1 / depth), rotation moves all of them alike.
The colour is the average of the pixel and `taps` bilinear samples spread over v, centred on the pixel.

Weapon mask (colour-leak correction): first-person pixels (the materials pass's optional
`weapon_mask` resource, r8unorm, > 0.5) are copied unblurred, and a tap of any other pixel
whose bilinear footprint (2x2 texels) holds a weapon texel is rejected, so the weapon neither smears nor bleeds into the scenery. When the
graph has no weapon_mask, a 1x1 zero texture stands in.

The previous camera: Settings.camera_from (last frame's eye, looking at the same point: a pan
around it), else Settings.camera_velocity (m/s, same orientation: a pure translation) over the
frame time (Settings.dt, else `frame_time`), else the
camera this pass saw last frame when the frame is part of a sequence (Settings.dt set). A single
render without any of these is left unchanged (the pass draws nothing). Its previous
view-projection lives in this pass's own uniform buffer, not in the shared Frame.

Writes `motion_vectors` (rg16float, pixels, after the clamp) for captures and tests. Works as a
full-screen fragment pass on a copy of hdr_color (WebGPU cannot read and write one texture).

Choices (unconfirmed in the sources): 8 taps (CE5 uses 6/14/24), shutter 0.5 (half the frame
interval exposed), max 40 px at any size (scaled by width / 1280), pixels moving less than
0.25 px are left exactly as they were.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...graph import Pass, Tex
from ...graph.compute import linear_sampler
from ...scene.camera import Camera


def previous_camera(camera: Camera, settings, last: Camera | None, frame_time: float) -> Camera | None:
    """The camera of the previous frame, or None when there is none to blur against."""
    eye = np.asarray(camera.eye, np.float64)
    offset = np.asarray(camera.target, np.float64) - eye
    if getattr(settings, "camera_from", None) is not None:  # was there, looking at the same point
        return replace(camera, eye=tuple(float(x) for x in settings.camera_from))
    if getattr(settings, "camera_velocity", None) is not None:
        dt = settings.dt if settings.dt else frame_time
        prev_eye = eye - np.asarray(settings.camera_velocity, np.float64) * dt
        return replace(camera, eye=tuple(prev_eye), target=tuple(prev_eye + offset))
    if last is not None and getattr(settings, "dt", None):
        return last
    return None


class MotionBlurPass(Pass):
    name = "motion_blur"
    purpose = "camera motion blur: depth-weighted velocity from last frame's view-proj, weapon masked"
    reads = ("linear_depth",)
    modifies = ("hdr_color",)
    creates = (
        Tex("motion_source", "rgba16float", display="hdr", about="hdr_color before the motion blur (its input)"),
        Tex("motion_vectors", "rg16float", about="screen motion of each pixel since last frame, pixels"),
    )
    params = {"shutter": 0.5, "max_pixels": 40.0, "taps": 8, "frame_time": 1.0 / 30.0, "min_pixels": 0.25}
    limits = {"taps": (2, 64)}  # a per-pixel loop count

    def __init__(self):
        self.last: Camera | None = None
        self.info: dict = {}

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "motion_blur.wgsl")
        self.pipeline = ctx.pipeline(self.name, lambda: ctx.device.create_render_pipeline(
            label=self.name, layout="auto",
            vertex={"module": module, "entry_point": "vs_fullscreen"},
            primitive={"topology": "triangle-list"},
            fragment={"module": module, "entry_point": "fs_main",
                      "targets": [{"format": "rgba16float"}, {"format": "rg16float"}]}))
        if "weapon_mask" in ctx.textures:
            weapon = ctx.view("weapon_mask")
        else:  # the weapon is optional: a neutral 1x1 "no weapon here"
            tex = ctx.pipeline(("motion_blur", "no-weapon"), lambda: _zero_texture(ctx))
            weapon = tex.create_view()
        import wgpu

        # storage, not uniform: see motion_blur.wgsl (lavapipe kept a shader variant per frame)
        self.uniform = ctx.pipeline(("motion-blur-prev", "storage"), lambda: ctx.device.create_buffer(
            label="motion-blur-prev", size=80, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST))
        self.bind = ctx.device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0), entries=[
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 1, "resource": {"buffer": self.uniform}},
            {"binding": 2, "resource": ctx.view("motion_source")},
            {"binding": 3, "resource": ctx.view("linear_depth")},
            {"binding": 4, "resource": weapon},
            {"binding": 5, "resource": linear_sampler(ctx)},
            {"binding": 6, "resource": {"buffer": ctx.params_buffer()}},
        ])
        self.has_weapon = "weapon_mask" in ctx.textures

    def encode(self, ctx, encoder) -> None:
        p = ctx.inputs.params[self.name]
        prev = previous_camera(ctx.inputs.camera, ctx.inputs.settings, self.last, p["frame_time"])
        self.last = ctx.inputs.camera
        self.info = {"previous_eye": None if prev is None else [round(float(x), 3) for x in prev.eye],
                     "weapon_mask": self.has_weapon}
        if prev is None:  # nothing moved: the image stays as it is, vectors are 0
            ctx.render_pass(encoder, color_attachments=[{"view": ctx.view("motion_vectors"), "clear_value": (0, 0, 0, 0),
                                                         "load_op": "clear", "store_op": "store"}]).end()
            return
        vp = prev.view_proj()
        scale = ctx.width / 1280.0
        extra = np.array([p["max_pixels"] * scale, float(self.has_weapon), 0, 0], np.float64)
        ctx.device.queue.write_buffer(self.uniform, 0, np.concatenate([vp.T.ravel(), extra]).astype(np.float32).tobytes())
        ctx.params_buffer()
        size = ctx.textures["hdr_color"].size
        encoder.copy_texture_to_texture({"texture": ctx.textures["hdr_color"]}, {"texture": ctx.textures["motion_source"]},
                                        (size[0], size[1], 1))
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"},
            {"view": ctx.view("motion_vectors"), "clear_value": (0, 0, 0, 0), "load_op": "clear", "store_op": "store"}])
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self.bind)
        rp.draw(3)
        rp.end()
        ctx.count(1, 1)

    def report(self, ctx) -> dict:
        return dict(self.info)


def _zero_texture(ctx):
    import wgpu

    tex = ctx.device.create_texture(label="no-weapon", size=(1, 1, 1), format="r8unorm",
                                    usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
    ctx.device.queue.write_texture({"texture": tex, "mip_level": 0, "origin": (0, 0, 0)}, b"\x00",
                                   {"offset": 0, "bytes_per_row": 1, "rows_per_image": 1}, (1, 1, 1))
    return tex
