"""Low cloud clusters rendered into impostors that are reused across frames (docs/sky.md#low_clouds).

Each cluster (clusters.py: 72 Gaussian puffs in a cumulus heap with a flat base, their
self-shadowing summed in numpy from the key light of the atmosphere model at the clouds' height,
each puff shaded in low_clouds_sprites.wgsl as a soft lit sphere) is drawn, back to front and premultiplied,
into its own 256 x 256 slot of the `cloud_impostors` atlas, orthographically on a plane through
its centre that faces the eye. The slot is kept and only re-rendered when
- the direction from the eye to the cluster has turned by more than `reuse_deg` (CryEngine's
  0.25 degrees), or
- the key light has moved (dot of old and new directions below `sun_cos`, CryEngine's 0.995), or
- the atlas was re-created (a new frame size), or
- its size on screen changed by more than 2^0.3 (each is rendered at about that size, 16-256 px).
Turning the camera in place does not change the eye-to-cluster direction, so it re-renders
nothing: the impostor is a billboard fixed in the world. Every frame the impostors of the
clusters in the view frustum are drawn as world-space quads over the scene, faded where they
meet geometry: alpha x saturate((scene depth - quad depth) / fade).

Choices (unconfirmed): 12 cumulus 0.5-1.5 km wide, 2.2-5.8 km from the island, base about 1.2 km; fixed 256 slots
(CryEngine sized impostors to their projected bounds); lighting by an analytic sum in place of
CryEngine's render-and-read-back; the pass runs after the main pass (the clouds need the scene's
depth to fade into it) and before the fog.

Lighting toward a low sun (#21): the side of a heap that faces the eye is lit by the half of the
sky behind the viewer (facing_sky: the atmosphere model's radiance, blue away from the sun),
the top by the sky overhead; the key light's wrap fades out over the puffs' far half; the thin
rims scatter it forward (`silver`). Each quad is hazed by the air in front of it as the sky is:
colour x T_air + sky(dir) x (1 - T_air) / (1 - T_space) (aerial_haze, the model's Rayleigh and
Mie extinction along eye -> cloud), so far cumulus low over the horizon fade into the horizon's
haze. Before, a backlit heap was lit by a wrap of 0.2-0.4 of the orange sun and the sky
overhead, and read as a small brown smudge against the bright sky near the sun.

The atlas is an output, not a transient: what it holds must survive from frame to frame (a pooled
texture would be overwritten by other passes' scratch). The CPU work (which clusters show, which
slots are stale, their sprites and the quads) runs in update() into two declared buffers.
"""

from __future__ import annotations

import math

import numpy as np

from ...graph import Buffer, Input, Pass, Program, Sampler, Setting, Tex, Use
from ...scene import atmosphere
from .clusters import CLUSTERS, PARTICLES, clusters, light_particles, phase_hg

SLOT = 256
ATLAS = (4 * SLOT, 3 * SLOT)
SPRITE_BYTES, QUAD_BYTES = 96, 96      # WGSL Sprite, Quad
PREMULTIPLIED = {"color": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
                 "alpha": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"}}
KEEP_ALPHA = {"color": PREMULTIPLIED["color"], "alpha": {"src_factor": "zero", "dst_factor": "one", "operation": "add"}}


def facing_sky(state, fwd, n: int = 5) -> np.ndarray:
    """(3,) the mean sky radiance over the half of the sky that faces the eye (the side of a cloud
    the viewer sees looks back toward them): from the horizon up to 60 degrees, 120 degrees of
    azimuth either side of the direction back to the eye. Backlit toward a low sun, that is the
    blue sky away from the sun, so the body reads grey-blue and not the sun's orange."""
    back = -np.asarray(fwd[:2], np.float64)
    az0 = math.atan2(back[1], back[0]) if np.linalg.norm(back) > 1e-9 else 0.0
    az, el = np.meshgrid(az0 + np.radians(np.linspace(-60, 60, n)), np.radians([4.0, 20.0, 45.0]))
    dirs = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], -1).reshape(-1, 3)
    return atmosphere.sky_radiance(state, dirs).mean(0)


def aerial_haze(eye, centre, samples: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """(3,) transmittance of the air from the eye to a cloud, and (3,) the fraction of the sky's
    radiance in that direction that is scattered in before the cloud: (1 - T_cloud) / (1 -
    T_to_space), so a far cumulus low over the horizon fades into the same haze as the sky."""
    v = np.asarray(centre, np.float64) - np.asarray(eye, np.float64)
    dist = float(np.linalg.norm(v))
    z = np.asarray(eye, np.float64)[2] + v[2] * (np.arange(samples) + 0.5) / samples
    z = np.maximum(z, 0.0)
    tau = dist * (np.exp(-z / atmosphere.H_RAYLEIGH).mean() * atmosphere.BETA_RAYLEIGH
                  + np.exp(-z / atmosphere.H_MIE).mean() * atmosphere.BETA_MIE_EXT)
    t_cloud = np.exp(-tau)
    t_space = atmosphere.transmittance(v / max(dist, 1e-9) * np.array([1.0, 1.0, 1.0]), 0.0)
    return t_cloud, np.minimum((1.0 - t_cloud) / np.maximum(1.0 - t_space, 1e-3), 1.0)


def aerial_hazes(eye, centres, samples: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """aerial_haze of several clouds at once, (n, 3) each (a moving eye asks it of every shown
    cluster each frame): the same formulas, equal to it within float64 rounding."""
    eye = np.asarray(eye, np.float64)
    v = np.asarray(centres, np.float64) - eye
    dist = np.linalg.norm(v, axis=1)
    z = np.maximum(eye[2] + v[:, 2:3] * ((np.arange(samples) + 0.5) / samples), 0.0)
    tau = dist[:, None] * (np.exp(-z / atmosphere.H_RAYLEIGH).mean(1)[:, None] * atmosphere.BETA_RAYLEIGH
                           + np.exp(-z / atmosphere.H_MIE).mean(1)[:, None] * atmosphere.BETA_MIE_EXT)
    t_cloud = np.exp(-tau)
    mu = v[:, 2] / np.maximum(dist, 1e-9)
    t_space = np.exp(-atmosphere.optical_depth_to_top(np.full(len(v), atmosphere.R_GROUND), mu, samples=64))
    return t_cloud, np.minimum((1.0 - t_cloud) / np.maximum(1.0 - t_space, 1e-3), 1.0)


def _bases(eye, centres):
    """(n, 3) forward (eye to centre), right (horizontal) and up of each cluster's impostor plane."""
    fwd = np.asarray(centres, np.float64) - eye
    fwd = fwd / np.linalg.norm(fwd, axis=1)[:, None]
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right = right / np.maximum(np.linalg.norm(right, axis=1), 1e-9)[:, None]
    return fwd, right, np.cross(right, fwd)


class LowCloudsPass(Pass):
    name = "low_clouds"
    purpose = "low cloud clusters: sprites into reused impostors, projected back with a soft depth fade"
    inputs = ("linear_depth", Input("sky_lut", optional=True, format="rgba16float"))   # the sky's, for the haze
    modifies = ("hdr_color",)
    outputs = (Tex("cloud_impostors", "rgba16float", fixed=ATLAS, display="hdr",
                   about="low cloud impostors, one 256x256 slot per cluster (premultiplied)"),)
    settings = {
        "reuse_deg": Setting(0.25, "re-render a slot once the eye-to-cluster direction turned this far (degrees)",
                             range=(0, 180)),
        "sun_cos": Setting(0.995, "... or the key light moved: dot of old and new directions below this",
                           range=(-1, 1)),
        "fade": Setting(150.0, "metres over which an impostor fades into the geometry in front of it",
                        range=(1e-3, 1e5)),
        "opacity": Setting(1.0, "the clouds' opacity (scene files: weather.clouds)", range=(0, 1)),
        "texels": Setting(1.0, "impostor texels per screen pixel of the cloud (slots of 16-256 texels)",
                          range=(0.125, 4)),
        "silver": Setting(0.35, "key light scattered forward through the clouds' thin rims (x 4 pi HG phase, g 0.6)",
                          range=(0, 10)),
    }
    buffers = (Buffer("sprites", "array<Sprite>", kind="storage", size=CLUSTERS * PARTICLES * SPRITE_BYTES),
               Buffer("quads", "array<Quad>", kind="storage", size=CLUSTERS * QUAD_BYTES),
               Buffer("sky", "SkyState", size=atmosphere.SKY_STATE_BYTES))   # this frame's sun and moon
    samplers = (Sampler("atlas_sampler"), Sampler("lut_sampler", address=("repeat", "clamp-to-edge")))
    programs = {
        # the slots' sprites: a bind group of its own, without the atlas it draws into
        "sprites": Program("low_clouds_sprites.wgsl", ("sprites",)),
        "quads": Program("low_clouds.wgsl", ("frame", "quads", Use("cloud_impostors", "atlas"), "atlas_sampler",
                                             "linear_depth", "settings", "sky_lut", "lut_sampler", "sky")),
    }

    def __init__(self):
        self.renders = 0            # impostor renders so far, all clusters together
        self.renders_by_cluster: dict[int, int] = {}
        self.last_rendered: list[int] = []
        self._state: dict[int, dict] = {}
        self._atlas = None
        self._ranges: list[tuple[int, int, int]] = []   # this frame's stale slots: (cluster, first sprite, count)
        self._shown = 0                                  # this frame's quads
        self._still = None                               # (atlas, what update() depended on) of the last frame
        self._light = None                               # (sky state, key_dir, key, sky) of the last sun

    def setup(self, ctx) -> None:
        def pipe(program: str, vs: str, fs: str, target: dict):
            prog = ctx.program(self, program)
            return ctx.pipeline((vs, target["format"]) + prog.key, lambda: ctx.device.create_render_pipeline(
                label=f"{self.name}:{vs}", layout=prog.pipeline_layout,
                vertex={"module": prog.module, "entry_point": vs}, primitive={"topology": "triangle-list"},
                fragment={"module": prog.module, "entry_point": fs, "targets": [target]}))

        self.sprite_pipe = pipe("sprites", "vs_sprite", "fs_sprite", {"format": "rgba16float", "blend": PREMULTIPLIED})
        self.clear_pipe = pipe("sprites", "vs_clear", "fs_clear", {"format": "rgba16float"})
        self.quad_pipe = pipe("quads", "vs_quad", "fs_quad", {"format": "rgba16float", "blend": KEEP_ALPHA})

    def _stale(self, k, fwd, key_dir, size, p) -> bool:
        st = self._state.get(k)
        if st is None:
            return True
        turned = math.degrees(math.acos(min(max(float(np.dot(st["fwd"], fwd)), -1.0), 1.0)))
        resized = abs(math.log2(size / st["size"])) > 0.3
        return turned > p["reuse_deg"] or float(np.dot(st["key"], key_dir)) < p["sun_cos"] or resized

    def update(self, ctx) -> None:
        p = self.values(ctx)
        atlas = ctx.textures["cloud_impostors"]
        if atlas is not self._atlas:
            self._state, self._atlas = {}, atlas
        cam = ctx.inputs.camera
        seed = ctx.inputs.settings.seed if ctx.inputs.settings else 1
        still = (tuple(map(float, cam.eye)), tuple(map(float, cam.target)), float(cam.fov_y_deg), float(cam.aspect),
                 ctx.height, tuple(map(float, ctx.inputs.scene.sun.direction())), tuple(sorted(p.items())), seed)
        if self._still is not None and self._still[0] is atlas and self._still[1] == still and not self.last_rendered:
            # nothing moved since a frame that rendered no slot: the same quads, nothing stale
            self._ranges = []
            return
        self._still = (atlas, still)
        eye = np.asarray(cam.eye, np.float64)
        planes = cam.frustum_planes()
        sky_state = atmosphere.state_for(ctx.inputs.scene.sun)
        if self._light is None or self._light[0] is not sky_state:   # the same sun: the same light
            self._light = (sky_state, *sky_state.key_light(atmosphere.LOW_CLOUD_HEIGHT),
                           sky_state.sky_light(atmosphere.LOW_CLOUD_HEIGHT))
        _, key_dir, key, sky = self._light
        all_clusters = clusters(seed)
        visible = [k for k, c in enumerate(all_clusters)
                   if (planes[:, :3] @ c.centre + planes[:, 3] > -c.radius).all()]
        stale = []
        # Each impostor is rendered at about its size on screen (CryEngine sized them to their
        # projected bounds): `texels` per pixel, 1 by default. Not minified, bilinear needs no
        # mip chain (a 256 slot minified 8x shimmered); 0.5 hid the shimmer of a sub-pixel turn
        # too, but magnified 2x the heaps read as blurred grey squares at 320x180.
        px_per_rad = ctx.height / (2 * math.tan(math.radians(cam.fov_y_deg) / 2))
        fwds, rights, ups = _bases(eye, [all_clusters[k].centre for k in visible]) if visible else ((), (), ())
        for k, fwd, right, up in zip(visible, fwds, rights, ups):
            c = all_clusters[k]
            dist = max(float(np.linalg.norm(c.centre - eye)), c.radius * 1.01)
            size = min(max(math.ceil(p["texels"] * 2 * c.radius / dist * px_per_rad / 8) * 8, 16), SLOT)
            if self._stale(k, fwd, key_dir, size, p):
                stale.append((k, fwd, right, up, size))
        self.last_rendered = [k for k, *_ in stale]
        self._ranges = self._sprites(ctx, all_clusters, stale, key_dir, key, sky, p["silver"], sky_state, eye) \
            if stale else []
        ctx.write_buffer(self, "sky", atmosphere.pack_sky_state(sky_state))
        sky_params = ctx.inputs.params.get("sky")
        mie_g = sky_params["mie_g"] if sky_params else atmosphere.MIE_G
        self._shown = self._quads(ctx, all_clusters, [k for k in visible if k in self._state], eye, mie_g)

    def _sprites(self, ctx, all_clusters, stale, key_dir, key, sky, silver, sky_state, eye) -> list:
        """The stale slots' sprites into the sprites buffer; their new state."""
        data, ranges = [], []
        light = np.asarray(key_dir, np.float64)
        for k, fwd, right, up, size in stale:
            c = all_clusters[k]
            sun, skylight = light_particles(c, light, key, sky)
            side = facing_sky(sky_state, fwd) * (skylight / np.maximum(np.asarray(sky), 1e-9)).mean(1, keepdims=True)
            depth = c.offsets @ fwd
            order = np.argsort(-depth)                  # back to front
            x, y = (c.offsets @ right) / c.radius, (c.offsets @ up) / c.radius
            rows = np.zeros((len(order), 24), np.float32)
            rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3] = x[order], y[order], c.radii[order] / c.radius, 0.7
            rows[:, 4:7] = sun[order]
            rows[:, 7] = silver * 4 * np.pi * phase_hg(float(fwd @ light), 0.6)
            rows[:, 8:11] = skylight[order]
            rows[:, 11] = (c.offsets[order, 2] - c.base) / c.radius
            rows[:, 12:15] = [light @ right, light @ up, -(light @ fwd)]
            rows[:, 15] = up[2]
            rows[:, 16] = fwd[2]
            rows[:, 17] = (np.arange(len(order)) * 7.31 + k * 1.7) % 13.0
            rows[:, 20:23] = side[order]
            ranges.append((k, len(data) and sum(len(d) for d in data), len(order), size))
            data.append(rows)
            self._state[k] = {"fwd": fwd, "right": right * c.radius, "up": up * c.radius, "key": np.asarray(key_dir),
                              "size": size}
            self.renders += 1
            self.renders_by_cluster[k] = self.renders_by_cluster.get(k, 0) + 1
        ctx.write_buffer(self, "sprites", np.concatenate(data).tobytes())
        return ranges

    def _quads(self, ctx, all_clusters, shown, eye, mie_g) -> int:
        """The shown impostors' world quads, far first, into the quads buffer."""
        if not shown:
            return 0
        shown = sorted(shown, key=lambda k: -np.linalg.norm(all_clusters[k].centre - eye))   # far first
        t_clouds, hazes = aerial_hazes(eye, [all_clusters[k].centre for k in shown])
        # One (n, 24) array filled by columns: per row centre, right, up (each padded with 0),
        # the slot's atlas rectangle, (transmittance, mie_g) and (haze, 0).
        rows = np.zeros((len(shown), 24), np.float64)
        rows[:, 0:3] = [all_clusters[k].centre for k in shown]
        rows[:, 4:7] = [self._state[k]["right"] for k in shown]
        rows[:, 8:11] = [self._state[k]["up"] for k in shown]
        for i, k in enumerate(shown):
            x0, y0, n = (k % 4) * SLOT, (k // 4) * SLOT, self._state[k]["size"]
            rows[i, 12:16] = ((x0 + 0.5) / ATLAS[0], (y0 + 0.5) / ATLAS[1], (x0 + n - 0.5) / ATLAS[0],
                              (y0 + n - 0.5) / ATLAS[1])
        rows[:, 16:19], rows[:, 19] = t_clouds, mie_g
        rows[:, 20:23] = hazes
        ctx.write_buffer(self, "quads", rows.astype(np.float32).tobytes())
        return len(shown)

    def encode(self, ctx, encoder) -> None:
        if self._ranges:
            rp = ctx.render_pass(encoder, color_attachments=[
                {"view": ctx.view("cloud_impostors"), "load_op": "load", "store_op": "store"}])
            rp.set_bind_group(0, ctx.program(self, "sprites").bind_group(ctx))   # the clear's layout too
            for k, first, count, size in self._ranges:
                x0, y0 = (k % 4) * SLOT, (k // 4) * SLOT
                rp.set_viewport(x0, y0, SLOT, SLOT, 0.0, 1.0)
                rp.set_scissor_rect(x0, y0, SLOT, SLOT)
                rp.set_pipeline(self.clear_pipe)
                rp.draw(6)
                rp.set_viewport(x0, y0, size, size, 0.0, 1.0)   # the cloud's size on screen
                rp.set_pipeline(self.sprite_pipe)
                rp.draw(6, count, 0, first)
            rp.end()
            ctx.count(draws=2 * len(self._ranges))
        rp = ctx.render_pass(encoder, color_attachments=[
            {"view": ctx.view("hdr_color"), "load_op": "load", "store_op": "store"}])
        if self._shown:   # else an empty pass: it keeps the frame's timing of this pass
            rp.set_pipeline(self.quad_pipe)
            rp.set_bind_group(0, ctx.program(self, "quads").bind_group(ctx))
            rp.draw(6, self._shown)
            ctx.count(draws=1, triangles=2 * self._shown)
        rp.end()
