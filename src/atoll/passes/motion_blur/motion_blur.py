"""Camera motion blur with depth weighting and the weapon mask (docs/post.md#motion_blur).

Per pixel: P = cam + V d (linear depth), projected with LAST frame's view-projection; the
velocity v = (uv_prev - uv) * size * shutter (pixels) is clamped to `max_pixels`. Parallax makes
near pixels move more under translation (|v| ~ 1 / depth), rotation moves all of them alike.
The colour is the average of the pixel and `taps` bilinear samples spread over v, centred on the pixel.

Weapon mask (colour-leak correction): first-person pixels (the materials pass's optional
`weapon_mask` resource, r8unorm, > 0.5) are copied unblurred, and a tap of any other pixel
whose bilinear footprint (2x2 texels) holds a weapon texel is rejected, so the weapon neither smears nor bleeds into the scenery. When the
graph has no weapon_mask, the graph binds a 1x1 zero ("no weapon") in its place and the shader
does not read it (`has_weapon` 0).

The previous camera: Settings.camera_from (last frame's eye, looking at the same point: a pan
around it), else Settings.camera_velocity (m/s, same orientation: a pure translation) over the
frame time (Settings.dt, else `frame_time`), else the
camera this pass saw last frame when the frame is part of a sequence (Settings.dt set). A single
render without any of these is left unchanged (the pass draws nothing). Its previous
view-projection lives in this pass's own buffer (`prev`, written in update()), not in the shared
Frame.

Writes `motion_vectors` (rg16float, pixels, after the clamp) for captures and tests. Works as a
full-screen fragment pass on the graph's copy of hdr_color (`hdr_color_before`: WebGPU cannot
read and write one texture).

Choices (unconfirmed in the sources): 8 taps (CE5 uses 6/14/24), shutter 0.5 (half the frame
interval exposed), max 40 px at any size (scaled by width / 1280), pixels moving less than
0.25 px are left exactly as they were.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...graph import Buffer, Fullscreen, Input, Modify, Pass, Sampler, Setting, Tex, Use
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
    inputs = ("linear_depth", Input("weapon_mask", optional=True, neutral=(0.0, 0.0, 0.0, 0.0), format="r8unorm"))
    modifies = (Modify("hdr_color", copy=True),)
    outputs = (Tex("motion_vectors", "rg16float", about="screen motion of each pixel since last frame, pixels"),)
    settings = {
        "shutter": Setting(0.5, "fraction of the frame interval exposed", range=(0, 10)),
        "max_pixels": Setting(40.0, "velocity clamp in pixels at 1280 wide (scaled with the width)", range=(0, 1e5)),
        "taps": Setting(8, "samples along the motion (a per-pixel loop count)", range=(2, 64)),
        "frame_time": Setting(1.0 / 30.0, "seconds per frame when Settings.dt is not set (camera_velocity)",
                              range=(0, 10)),
        "min_pixels": Setting(0.25, "pixels moving less than this are left exactly as they were", range=(0, 1e5)),
    }
    # storage, not uniform: see motion_blur.wgsl (lavapipe kept a shader variant per frame)
    buffers = (Buffer("prev", "Prev", kind="storage", size=80),)
    samplers = (Sampler("lin"),)
    programs = {"blur": Fullscreen("motion_blur.wgsl", (
        "frame", "prev", Use("hdr_color_before", "source"), "linear_depth", Use("weapon_mask", "weapon"), "lin",
        "settings"), targets=("hdr_color", "motion_vectors"))}

    def __init__(self):
        self.last: Camera | None = None
        self.info: dict = {}
        self.prev: Camera | None = None

    def update(self, ctx) -> None:
        p = self.values(ctx)
        self.prev = previous_camera(ctx.inputs.camera, ctx.inputs.settings, self.last, p["frame_time"])
        self.last = ctx.inputs.camera
        has_weapon = "weapon_mask" in ctx.textures
        self.info = {"previous_eye": None if self.prev is None else [round(float(x), 3) for x in self.prev.eye],
                     "weapon_mask": has_weapon}
        if self.prev is None:
            return
        vp = self.prev.view_proj()
        extra = np.array([p["max_pixels"] * ctx.width / 1280.0, float(has_weapon), 0, 0], np.float64)
        ctx.write_buffer(self, "prev", np.concatenate([vp.T.ravel(), extra]).astype(np.float32).tobytes())

    def active(self, ctx) -> bool:
        """Nothing to blur against: the image stays as it is, the vectors are 0 (their neutral)."""
        return self.prev is not None

    def encode(self, ctx, encoder) -> None:
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"},
            {"view": ctx.view("motion_vectors"), "clear_value": (0, 0, 0, 0), "load_op": "clear", "store_op": "store"}])
        ctx.program(self, "blur").draw(ctx, rp)
        rp.end()
        ctx.count(1, 1)

    def report(self, ctx) -> dict:
        return dict(self.info)
