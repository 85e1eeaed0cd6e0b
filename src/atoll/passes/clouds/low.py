"""Low cloud clusters rendered into impostors that are reused across frames (section 6).

Each cluster (clusters.py: ~56 Gaussian puffs in a flat-bottomed heap, lit in numpy from the key
light of the atmosphere model at the clusters' height) is drawn, back to front and premultiplied,
into its own 256 x 256 slot of the `cloud_impostors` atlas, orthographically on a plane through
its centre that faces the eye. The slot is kept and only re-rendered when
- the direction from the eye to the cluster has turned by more than `reuse_deg` (CryEngine's
  0.25 degrees), or
- the key light has moved (dot of old and new directions below `sun_cos`, CryEngine's 0.995), or
- the atlas was re-created (a new frame size).
Turning the camera in place does not change the eye-to-cluster direction, so it re-renders
nothing: the impostor is a billboard fixed in the world. Every frame the impostors of the
clusters in the view frustum are drawn as world-space quads over the scene, faded where they
meet geometry: alpha x saturate((scene depth - quad depth) / fade).

Choices (unconfirmed): 8 clusters 2.6-5.6 km from the island at about 900 m; fixed 256 slots
(CryEngine sized impostors to their projected bounds); lighting by an analytic sum in place of
CryEngine's render-and-read-back; the pass runs after the main pass (the clouds need the scene's
depth to fade into it) and before the fog, which hazes them with the sky.
"""

from __future__ import annotations

import math

import numpy as np
import wgpu

from ...graph import Pass, Tex
from ...scene import atmosphere
from .clusters import clusters, light_particles

SLOT = 256
ATLAS = (4 * SLOT, 2 * SLOT)
PREMULTIPLIED = {"color": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
                 "alpha": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"}}
KEEP_ALPHA = {"color": PREMULTIPLIED["color"], "alpha": {"src_factor": "zero", "dst_factor": "one", "operation": "add"}}


def _basis(eye, centre):
    fwd = centre - eye
    fwd = fwd / np.linalg.norm(fwd)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right = right / max(np.linalg.norm(right), 1e-9)
    return fwd, right, np.cross(right, fwd)


class LowCloudsPass(Pass):
    name = "low_clouds"
    purpose = "low cloud clusters: sprites into reused impostors, projected back with a soft depth fade"
    reads = ("linear_depth",)
    modifies = ("hdr_color",)
    creates = (Tex("cloud_impostors", "rgba16float", fixed=ATLAS, display="hdr",
                   about="low cloud impostors, one 256x256 slot per cluster (premultiplied)"),)
    params = {"reuse_deg": 0.25, "sun_cos": 0.995, "fade": 150.0, "opacity": 1.0}

    def __init__(self):
        self.renders = 0            # impostor renders so far, all clusters together
        self.renders_by_cluster: dict[int, int] = {}
        self.last_rendered: list[int] = []
        self._state: dict[int, dict] = {}
        self._atlas = None

    def setup(self, ctx) -> None:
        module = ctx.shader(__file__, "low.wgsl")
        mk = ctx.device.create_render_pipeline
        self.sprite_pipe = ctx.pipeline(("low_clouds", "sprite"), lambda: mk(
            label="low_clouds-sprites", layout="auto", vertex={"module": module, "entry_point": "vs_sprite"},
            primitive={"topology": "triangle-list"},
            fragment={"module": module, "entry_point": "fs_sprite", "targets": [{"format": "rgba16float", "blend": PREMULTIPLIED}]}))
        self.clear_pipe = ctx.pipeline(("low_clouds", "clear"), lambda: mk(
            label="low_clouds-clear", layout="auto", vertex={"module": module, "entry_point": "vs_clear"},
            primitive={"topology": "triangle-list"},
            fragment={"module": module, "entry_point": "fs_clear", "targets": [{"format": "rgba16float"}]}))
        self.quad_pipe = ctx.pipeline(("low_clouds", "quad"), lambda: mk(
            label="low_clouds-quads", layout="auto", vertex={"module": module, "entry_point": "vs_quad"},
            primitive={"topology": "triangle-list"},
            fragment={"module": module, "entry_point": "fs_quad", "targets": [{"format": "rgba16float", "blend": KEEP_ALPHA}]}))
        self.sampler = ctx.pipeline(("sampler", "linear-clamp-clouds"), lambda: ctx.device.create_sampler(
            mag_filter="linear", min_filter="linear"))

    def _stale(self, k, fwd, key_dir, p) -> bool:
        st = self._state.get(k)
        if st is None:
            return True
        turned = math.degrees(math.acos(float(np.clip(np.dot(st["fwd"], fwd), -1, 1))))
        return turned > p["reuse_deg"] or float(np.dot(st["key"], key_dir)) < p["sun_cos"]

    def encode(self, ctx, encoder) -> None:
        p = ctx.inputs.params[self.name]
        atlas = ctx.textures["cloud_impostors"]
        if atlas is not self._atlas:
            self._state, self._atlas = {}, atlas
        cam = ctx.inputs.camera
        eye = np.asarray(cam.eye, np.float64)
        planes = cam.frustum_planes()
        sky_state = atmosphere.state_for(ctx.inputs.scene.sun)
        key_dir, key = sky_state.key_light(atmosphere.LOW_CLOUD_HEIGHT)
        sky = sky_state.sky_light(atmosphere.LOW_CLOUD_HEIGHT)
        all_clusters = clusters(ctx.inputs.settings.seed if ctx.inputs.settings else 1)
        visible = [k for k, c in enumerate(all_clusters)
                   if (planes[:, :3] @ c.centre + planes[:, 3] > -c.radius).all()]
        stale = []
        for k in visible:
            fwd, right, up = _basis(eye, all_clusters[k].centre)
            if self._stale(k, fwd, key_dir, p):
                stale.append((k, fwd, right, up))
        self.last_rendered = [k for k, *_ in stale]
        if stale:
            self._render_impostors(ctx, encoder, all_clusters, stale, key_dir, key, sky)
        self._composite(ctx, encoder, all_clusters, [k for k in visible if k in self._state], p)

    def _render_impostors(self, ctx, encoder, all_clusters, stale, key_dir, key, sky) -> None:
        data, ranges = [], []
        for k, fwd, right, up in stale:
            c = all_clusters[k]
            colour = light_particles(c, key_dir, key, sky, fwd)
            depth = c.offsets @ fwd
            order = np.argsort(-depth)                  # back to front
            x, y = (c.offsets @ right) / c.radius, (c.offsets @ up) / c.radius
            rows = np.zeros((len(order), 8), np.float32)
            rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3] = x[order], y[order], c.radii[order] / c.radius, 0.55
            rows[:, 4:7] = colour[order]
            ranges.append((k, len(data) and sum(len(d) for d in data), len(order)))
            data.append(rows)
            self._state[k] = {"fwd": fwd, "right": right * c.radius, "up": up * c.radius, "key": np.asarray(key_dir)}
            self.renders += 1
            self.renders_by_cluster[k] = self.renders_by_cluster.get(k, 0) + 1
        buf = ctx.device.create_buffer_with_data(label="low_clouds-sprites", data=np.concatenate(data).tobytes(),
                                                 usage=wgpu.BufferUsage.STORAGE)
        bind = ctx.device.create_bind_group(layout=self.sprite_pipe.get_bind_group_layout(0),
                                            entries=[{"binding": 1, "resource": {"buffer": buf}}])
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("cloud_impostors"), "load_op": "load", "store_op": "store"}])
        for k, first, count in ranges:
            x0, y0 = (k % 4) * SLOT, (k // 4) * SLOT
            rp.set_viewport(x0, y0, SLOT, SLOT, 0.0, 1.0)
            rp.set_scissor_rect(x0, y0, SLOT, SLOT)
            rp.set_pipeline(self.clear_pipe)
            rp.draw(6)
            rp.set_pipeline(self.sprite_pipe)
            rp.set_bind_group(0, bind)
            rp.draw(6, count, 0, first)
        rp.end()
        ctx.count(draws=2 * len(ranges))

    def _composite(self, ctx, encoder, all_clusters, shown, p) -> None:
        if not shown:   # an empty pass keeps the frame's timing of this pass
            ctx.render_pass(encoder, color_attachments=[
                {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"}]).end()
            return
        eye = np.asarray(ctx.inputs.camera.eye, np.float64)
        shown = sorted(shown, key=lambda k: -np.linalg.norm(all_clusters[k].centre - eye))   # far first
        rows = []
        for k in shown:
            st = self._state[k]
            x0, y0 = (k % 4) * SLOT, (k // 4) * SLOT
            rect = [(x0 + 0.5) / ATLAS[0], (y0 + 0.5) / ATLAS[1], (x0 + SLOT - 0.5) / ATLAS[0], (y0 + SLOT - 0.5) / ATLAS[1]]
            rows.append(np.concatenate([np.append(all_clusters[k].centre, 0), np.append(st["right"], 0),
                                        np.append(st["up"], 0), rect]))
        quads = ctx.device.create_buffer_with_data(label="low_clouds-quads", data=np.asarray(rows, np.float32).tobytes(),
                                                   usage=wgpu.BufferUsage.STORAGE)
        bind = ctx.device.create_bind_group(layout=self.quad_pipe.get_bind_group_layout(0), entries=[
            {"binding": 0, "resource": {"buffer": ctx.frame_buffer}},
            {"binding": 2, "resource": {"buffer": quads}},
            {"binding": 3, "resource": ctx.view("cloud_impostors")},
            {"binding": 4, "resource": self.sampler},
            {"binding": 5, "resource": ctx.view("linear_depth")},
            {"binding": 6, "resource": {"buffer": ctx.params_buffer()}},
        ])
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"}])
        rp.set_pipeline(self.quad_pipe)
        rp.set_bind_group(0, bind)
        rp.draw(6, len(shown))
        rp.end()
        ctx.count(draws=1, triangles=2 * len(shown))
