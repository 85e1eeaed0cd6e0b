"""Materials and objects: Cook-Torrance in WGSL against numpy, its lookup textures, BC textures,
soft particles and the first-person weapon (issue 8)."""

from __future__ import annotations


import numpy as np
import pytest
import wgpu

from atoll.api import Settings, run_passes
from atoll.gpu.wgsl import compile_wgsl
from atoll.passes.particles.emitters import PARTICLE_FLOATS
from atoll.scene import brdf
from atoll.scene import textures as tx
from atoll.scene.camera import Camera

from atoll.passes.particles.particles import SoftParticlesPass

# ---------------------------------------------------------------- BRDF: a compute shader read back

BRDF_PROBE = """
#include "brdf.wgsl"
@group(0) @binding(0) var<storage, read> inputs: array<vec4f>;     // (nl, nv, nh, vh), (m, f0, 0, 0)
@group(0) @binding(1) var<storage, read_write> outputs: array<vec4f>;
@group(0) @binding(2) var d_lut: texture_2d<f32>;
@group(0) @binding(3) var f_lut: texture_2d<f32>;
@group(0) @binding(4) var samp: sampler;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x;
    if (i >= arrayLength(&inputs) / 2u) { return; }
    let a = inputs[2u * i];
    let b = inputs[2u * i + 1u];
    let f0 = vec3f(b.y);
    let analytic = cook_torrance(a.x, a.y, a.z, a.w, b.x, f0).x;
    let lut = cook_torrance_lut(d_lut, f_lut, samp, a.x, a.y, a.z, a.w, b.x, f0).x;
    outputs[3u * i] = vec4f(analytic, lut, beckmann_d(a.z, b.x), beckmann_d_lut(d_lut, samp, a.z, b.x));
    outputs[3u * i + 1u] = vec4f(ct_geometry(a.z, a.y, a.x, a.w), schlick_f(f0, a.w).x,
                                 schlick_f_lut(f_lut, samp, f0, a.w).x, 0.0);
}
"""


@pytest.fixture(scope="module")
def brdf_gpu(renderer, tmp_path_factory):
    """evaluate(nl, nv, nh, vh, m, f0) -> dict of WGSL results, for arrays of samples."""
    device = renderer.gpu.device
    path = tmp_path_factory.mktemp("wgsl") / "brdf_probe.wgsl"
    path.write_text(BRDF_PROBE)
    module = compile_wgsl(device, path, label="brdf-probe")
    pipe = device.create_compute_pipeline(layout="auto", compute={"module": module, "entry_point": "main"})
    d_lut, f_lut = brdf.upload_luts(device)
    samp = device.create_sampler(mag_filter="linear", min_filter="linear")

    def evaluate(nl, nv, nh, vh, m, f0):
        n = len(nl)
        inp = np.zeros((n, 2, 4), np.float32)
        inp[:, 0] = np.stack([nl, nv, nh, vh], -1)
        inp[:, 1, 0], inp[:, 1, 1] = m, f0
        ib = device.create_buffer_with_data(data=inp.tobytes(), usage=wgpu.BufferUsage.STORAGE)
        ob = device.create_buffer(size=n * 48, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
        bind = device.create_bind_group(layout=pipe.get_bind_group_layout(0), entries=[
            {"binding": 0, "resource": {"buffer": ib}}, {"binding": 1, "resource": {"buffer": ob}},
            {"binding": 2, "resource": d_lut.create_view()}, {"binding": 3, "resource": f_lut.create_view()},
            {"binding": 4, "resource": samp}])
        enc = device.create_command_encoder()
        cp = enc.begin_compute_pass()
        cp.set_pipeline(pipe)
        cp.set_bind_group(0, bind)
        cp.dispatch_workgroups((n + 63) // 64)
        cp.end()
        device.queue.submit([enc.finish()])
        out = np.frombuffer(device.queue.read_buffer(ob), np.float32).reshape(n, 3, 4)
        return {"f": out[:, 0, 0], "f_lut": out[:, 0, 1], "d": out[:, 0, 2], "d_lut": out[:, 0, 3],
                "g": out[:, 1, 0], "F": out[:, 1, 1], "F_lut": out[:, 1, 2]}

    return evaluate


def _random_configs(n: int, seed: int = 0):
    """Random unit V and L over the upper hemisphere of N = +z: (nl, nv, nh, vh)."""
    rng = np.random.default_rng(seed)

    def hemi(k):
        v = rng.normal(size=(k, 3))
        v[:, 2] = np.abs(v[:, 2]) + 0.05
        return v / np.linalg.norm(v, axis=1, keepdims=True)

    v, l = hemi(n), hemi(n)
    h = v + l
    h /= np.linalg.norm(h, axis=1, keepdims=True)
    return l[:, 2], v[:, 2], h[:, 2], np.sum(v * h, 1)


def test_cook_torrance_wgsl_matches_numpy(brdf_gpu):
    nl, nv, nh, vh = _random_configs(4096)
    rng = np.random.default_rng(1)
    m = rng.uniform(0.12, 1.0, len(nl))
    f0 = rng.uniform(0.02, 1.0, len(nl))
    g = brdf_gpu(nl, nv, nh, vh, m, f0)
    ref = brdf.cook_torrance(nl, nv, nh, vh, m, f0)
    assert np.allclose(g["f"], ref, rtol=2e-3, atol=1e-5), np.abs(g["f"] - ref).max()
    assert np.allclose(g["d"], brdf.beckmann_d(nh, m), rtol=2e-3, atol=1e-5)
    assert np.allclose(g["g"], brdf.ct_geometry(nh, nv, nl, vh), atol=1e-5)
    assert np.allclose(g["F"], brdf.schlick(f0, vh), atol=1e-5)
    # Through the LUTs the whole BRDF stays within a few per cent where it matters (f > 0.05).
    big = ref > 0.05
    assert np.abs(g["f_lut"][big] / ref[big] - 1).max() < 0.05


def test_luts_match_the_analytic_functions_within_1_255(brdf_gpu):
    """The stored quantities (E = exp(-tan^2/m^2) and (1 - V.H)^5), sampled bilinearly on the GPU
    across the whole domain, against the analytic functions: max error < 1/255."""
    rng = np.random.default_rng(2)
    n = 20000
    nh = 1 - rng.random(n) ** 2            # dense near N.H = 1, where the lobe is
    m = rng.uniform(brdf.M_MIN, 1.0, n)
    vh = rng.random(n)
    g = brdf_gpu(np.full(n, 0.5), np.full(n, 0.5), nh, vh, m, np.zeros(n))
    e_gpu = g["d_lut"] * np.pi * m * m * nh ** 4
    err_d = np.abs(e_gpu - brdf.beckmann_e(nh, m)).max()
    err_f = np.abs(g["F_lut"] - (1 - vh) ** 5).max()
    assert err_d < 1 / 255, err_d
    assert err_f < 1 / 255, err_f


def test_schlick_gives_f0_at_normal_incidence_and_one_at_grazing(brdf_gpu):
    f0 = np.array([0.04, 0.56, 0.9, 0.04, 0.56, 0.9])
    vh = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    ones = np.ones(6)
    g = brdf_gpu(ones, ones, ones, vh, ones * 0.3, f0)
    assert np.allclose(g["F"][:3], f0[:3], atol=1e-6) and np.allclose(g["F"][3:], 1.0, atol=1e-6)
    assert np.allclose(g["F_lut"][:3], f0[:3], atol=2e-3) and np.allclose(g["F_lut"][3:], 1.0, atol=2e-3)


def test_beckmann_normalised_and_white_furnace_loses_no_energy(brdf_gpu):
    """D cos(theta_h) integrates to 1 (numpy); the WGSL BRDF (analytic and LUT) with F0 = 1,
    integrated over the light hemisphere with N.L, stays <= 1 for m >= 0.2 (and is not tiny)."""
    th = (np.arange(512) + 0.5) / 512 * np.pi / 2
    for m in (0.2, 0.5, 1.0):
        integral = np.sum(brdf.beckmann_d(np.cos(th), m) * np.cos(th) * np.sin(th)) * (np.pi / 2 / 512) * 2 * np.pi
        assert abs(integral - 1) < 1e-3, (m, integral)
    nt, nphi = 192, 96
    t = (np.arange(nt) + 0.5) / nt * np.pi / 2
    p = (np.arange(nphi) + 0.5) / nphi * 2 * np.pi
    T, P = np.meshgrid(t, p, indexing="ij")
    L = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1).reshape(-1, 3)
    dw = (np.sin(T) * (np.pi / 2 / nt) * (2 * np.pi / nphi)).ravel()
    for m in (0.2, 0.35, 0.6, 1.0):
        for view_deg in (0.0, 45.0, 70.0):
            a = np.radians(view_deg)
            V = np.array([np.sin(a), 0.0, np.cos(a)])
            H = L + V
            H /= np.linalg.norm(H, axis=1, keepdims=True)
            nl, nh, vh = L[:, 2], H[:, 2], H @ V
            g = brdf_gpu(nl, np.full(len(nl), V[2]), nh, vh, np.full(len(nl), m), np.ones(len(nl)))
            for key in ("f", "f_lut"):
                albedo = float(np.sum(g[key] * nl * dw))
                assert 0.3 < albedo <= 1.0 + 2e-3, (m, view_deg, key, albedo)


# ---------------------------------------------------------------- BC textures

def _block_bc1(c0: int, c1: int, indices) -> bytes:
    bits = sum(int(i) << (2 * k) for k, i in enumerate(indices))
    return bytes([c0 & 255, c0 >> 8, c1 & 255, c1 >> 8]) + bits.to_bytes(4, "little")


def test_bc1_known_blocks_both_modes():
    red, blue = 0xF800, 0x001F
    idx = [0, 1, 2, 3] * 4
    four = tx.decode(_block_bc1(red, blue, idx), "bc1", 4, 4).reshape(16, 4).astype(float)
    assert np.allclose(four[0], [255, 0, 0, 255]) and np.allclose(four[1], [0, 0, 255, 255])
    assert np.allclose(four[2], [170, 0, 85, 255], atol=1) and np.allclose(four[3], [85, 0, 170, 255], atol=1)
    three = tx.decode(_block_bc1(blue, red, idx), "bc1", 4, 4).reshape(16, 4).astype(float)  # c0 <= c1
    assert np.allclose(three[2], [128, 0, 128, 255], atol=1) and np.allclose(three[3], [0, 0, 0, 0])
    # BC3's alpha block: a0 > a1 (8 values) vs a0 <= a1 (6 values + 0 and 255)
    alpha_idx = sum(i << (3 * k) for k, i in enumerate(list(range(8)) * 2)).to_bytes(6, "little")
    six = tx._alpha_blocks(np.frombuffer(bytes([210, 70]) + alpha_idx, np.uint8)[None])[0]
    assert np.allclose(six[:8], [210, 70, 190, 170, 150, 130, 110, 90])
    four_a = tx._alpha_blocks(np.frombuffer(bytes([70, 210]) + alpha_idx, np.uint8)[None])[0]
    assert np.allclose(four_a[:8], [70, 210, 98, 126, 154, 182, 0, 255])


def test_bc_round_trip_psnr_and_bc5_normals():
    ts = tx.build_textures()
    limits = {"albedo": (3, 36.0), "specular": (4, 36.0), "normal": (2, 40.0), "sprite": (4, 36.0)}
    for name, (channels, db) in limits.items():
        t = ts.textures[name]
        for level in (0, 2):
            got = tx.psnr(t.decoded(level)[..., :channels], t.sources[level][..., :channels])
            assert got > db, (name, level, got)
    t = ts.textures["normal"]
    n = tx.reconstruct_normal(t.decoded(0) / 255.0)
    assert np.abs(np.linalg.norm(n, axis=-1) - 1).max() < 1e-6
    original = tx.mip_chain(tx.material_images()["normal"], normal=True)[0]
    angle = np.degrees(np.arccos(np.clip(np.sum(n * original, -1), -1, 1)))
    assert angle.mean() < 2.0, angle.mean()
    mem = ts.memory()
    assert mem["ratio"] >= 3.9   # BC1 8:1 vs rgba8, BC3 4:1, BC5 2:1 vs rg8
    assert ts.encode_ms > 0


def test_bc_upload_decodes_like_the_numpy_decoder(renderer):
    """The same blocks uploaded as BC3 (BC1 colour + alpha block; non-sRGB, so the texels are
    the stored values) and read by the GPU (textureLoad) match decode() within 1/255."""
    gpu = renderer.gpu
    if not gpu.has("texture-compression-bc"):
        pytest.skip("adapter without BC")
    t = tx.build_textures().textures["specular"]
    tex = tx.upload(gpu.device, t, True, "bc-probe")
    src = """
@group(0) @binding(0) var t: texture_2d_array<f32>;
@group(0) @binding(1) var<storage, read_write> out: array<vec4f>;
@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    out[id.y * 256u + id.x] = textureLoad(t, vec2u(id.xy), 2, 0);
}"""
    device = gpu.device
    module = device.create_shader_module(code=src)
    pipe = device.create_compute_pipeline(layout="auto", compute={"module": module, "entry_point": "main"})
    ob = device.create_buffer(size=256 * 256 * 16, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    bind = device.create_bind_group(layout=pipe.get_bind_group_layout(0), entries=[
        {"binding": 0, "resource": tex.create_view(dimension="2d-array")},
        {"binding": 1, "resource": {"buffer": ob}}])
    enc = device.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, bind)
    cp.dispatch_workgroups(32, 32)
    cp.end()
    device.queue.submit([enc.finish()])
    got = np.frombuffer(device.queue.read_buffer(ob), np.float32).reshape(256, 256, 4) * 255
    ref = t.decoded(0)[2].astype(float)
    assert np.abs(got - ref).max() <= 1.0 + 1e-3


# ---------------------------------------------------------------- soft particles

def _particle_frame(renderer, scene_depth_m: float, particle_m: float, k: float = 1.5):
    cam = Camera((0.0, 0.0, 10.0), (100.0, 0.0, 10.0), aspect=160 / 90)
    w, h = 160, 90
    depth = np.full((h, w, 1), scene_depth_m / cam.far, np.float32)
    hdr = np.zeros((h, w, 4), np.float16)
    hdr[..., 3] = 1

    def one(ctx):
        row = np.zeros(PARTICLE_FLOATS, np.float32)
        row[:3] = (particle_m, 0.0, 10.0)
        row[3] = 0.3 * particle_m      # always about a third of the screen height
        row[4:8] = (1.0, 1.0, 1.0, 1.0)
        return row[None]

    s = Settings(params={"particles": {"softness": k, "glow": 0.0}})
    graph = run_passes(renderer, [SoftParticlesPass(particles=one)],
                       {"linear_depth": (depth, "r32float"), "hdr_color": (hdr, "rgba16float")}, s, camera=cam)
    return float(graph.capture("hdr_color")[h // 2, w // 2, :3].astype(float).mean())


def test_soft_particles_fade_where_they_touch_geometry(renderer):
    """Centre pixel of one sprite in front of a wall: 0 where it touches, rising as
    1 - exp(-delta^2 k) with the distance (ratio to a sprite far from the wall)."""
    k, d = 1.5, 20.0
    far_value = _particle_frame(renderer, d + 200.0, d, k)
    assert far_value > 0.05
    deltas = [0.0, 0.25, 0.5, 1.0, 2.0]
    values = [_particle_frame(renderer, d + dd, d, k) / far_value for dd in deltas]
    assert values[0] < 1e-3
    assert all(b > a for a, b in zip(values, values[1:]))
    expected = 1 - np.exp(-np.square(deltas) * k)
    assert np.abs(np.array(values) - expected).max() < 0.02, (values, expected)
    # Behind the wall: nothing. At the camera (0.3 m away): faded by the second term of the min.
    assert _particle_frame(renderer, d - 1.0, d, k) < 1e-3
    near = _particle_frame(renderer, 500.0, 0.3, k) / _particle_frame(renderer, 500.0, 5.0, k)
    assert abs(near - (1 - np.exp(-0.09 * k))) < 0.03, near


def test_particles_sorted_back_to_front():
    from atoll.passes.particles.emitters import back_to_front, smoke

    rows = back_to_front(smoke((0.0, 0.0, 0.0), 3.0, 40), (-50.0, 0.0, 2.0), (1.0, 0.0, 0.0))
    depth = rows[:, 0] + 50.0
    assert np.all(np.diff(depth) <= 0)


# ---------------------------------------------------------------- the weapon and the objects

def test_weapon_never_clipped_by_terrain_and_casts_no_shadow(render):
    frame, cap = render(camera="beach", weapon=True)
    mask_open = cap("weapon_mask")[..., 0] > 127
    depth_open = cap("linear_depth")[..., 0]
    shadow_on, hdr_on = cap("shadow_mask").copy(), cap("hdr_color").astype(np.float32)
    assert 200 < mask_open.sum() < mask_open.size // 3
    far = frame.camera.far
    assert (depth_open[mask_open] * far).max() < 3.0       # its own near depth in linear_depth
    # Off: the mask is empty; shadows are the same everywhere, the colour wherever the weapon isn't.
    _, cap = render(camera="beach", weapon=False)
    assert cap("weapon_mask").max() == 0
    assert np.array_equal(cap("shadow_mask"), shadow_on)
    keep = ~mask_open
    for _ in range(2):   # a 2-pixel margin: the rasteriser's coverage of the edge
        keep = keep & np.roll(keep, 1, 0) & np.roll(keep, -1, 0) & np.roll(keep, 1, 1) & np.roll(keep, -1, 1)
    hdr_off = cap("hdr_color").astype(np.float32)
    assert np.array_equal(hdr_off[keep], hdr_on[keep])
    # Looking down at the sand from 0.3 m: the ground is in front of much of the weapon (an ordinary
    # depth test would cut it), and the mask is still the same.
    from atoll.scene.scene import build_scene
    terrain = build_scene(1).terrain
    x, y = 326.0, -112.0                               # dry sand beside the hut
    z = float(terrain.height_at(x, y))
    low = dict(eye=(x, y, z + 0.3), look_at=(x + 0.05, y, z - 3.0))   # looking down at the sand from 0.3 m
    _, cap = render(**low, weapon=False)
    scene_depth = cap("linear_depth")[..., 0] * far
    _, cap = render(**low, weapon=True)
    assert np.array_equal(cap("weapon_mask")[..., 0] > 127, mask_open)
    weapon_depth = cap("linear_depth")[..., 0] * far
    assert (scene_depth[mask_open] < weapon_depth[mask_open]).mean() > 0.3, "the terrain must really be in front of the weapon"


def test_objects_are_instanced_and_drawn(render, renderer):
    """Objects in view are drawn, repeated meshes as instanced runs (fewer draws than objects),
    and the hut stands where the lamp hangs."""
    from atoll.scene.objects import place_objects

    frame, cap = render(eye=(351.1, -120.7, 3.8), look_at=(338.6, -122.3, 2.8), time="12:00")
    objects = renderer.ctx.inputs.drawables.objects
    placed = place_objects(frame.scene.terrain)
    draws, drawn, _ = objects.drawn["zprepass"]
    assert placed.count() > 50 and 0 < draws < drawn
    assert objects.drawn["main"] == objects.drawn["zprepass"]
    # The hut's centre projects onto a pixel whose depth is the hut's front wall.
    x, y, z, facing = placed.hut
    cam = frame.camera
    centre = np.array([x, y, z + 1.2])
    clip = cam.view_proj() @ np.append(centre, 1.0)
    ndc = clip[:3] / clip[3]
    px = int((ndc[0] * 0.5 + 0.5) * 320), int((0.5 - ndc[1] * 0.5) * 180)
    d = cap("linear_depth")[px[1], px[0], 0] * cam.far            # view z of the wall in front of the centre
    z_centre = float((centre - np.asarray(cam.eye)) @ cam.basis()[2])
    assert z_centre - 3.0 < d < z_centre, (d, z_centre)
    lamp = frame.scene.lights[0].position
    assert np.hypot(lamp[0] - x, lamp[1] - y) < 3.0
