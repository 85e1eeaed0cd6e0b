"""Vegetation: wind maths (WGSL against numpy), foliage lighting, placement rules, batching bounds,
and prepass / main agreement with the wind on, all on the real adapter."""

from __future__ import annotations

import numpy as np
import pytest
import wgpu

from atoll.api import Settings
from atoll.gpu.wgsl import compile_wgsl
from atoll.scene import vegetation as V
from atoll.scene.scene import island
from atoll.scene.vegetation_density import KINDS, clumping, placement_density


def run_kernel(renderer, tmp_path, include: str, inputs: np.ndarray, body: str, rows: int) -> np.ndarray:
    """Evaluate `body` (WGSL reading a[0..rows-1], writing r0, r1) once per item of (n, rows, 4)."""
    (tmp_path / "k.wgsl").write_text(
        f'#include "{include}"\n'
        "@group(0) @binding(0) var<storage, read> inp: array<vec4f>;\n"
        "@group(0) @binding(1) var<storage, read_write> out: array<vec4f>;\n"
        "@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3u) {\n"
        f"    if (id.x >= arrayLength(&inp) / {rows}u) {{ return; }}\n"
        f"    var a: array<vec4f, {rows}>;\n"
        f"    for (var k = 0u; k < {rows}u; k++) {{ a[k] = inp[id.x * {rows}u + k]; }}\n"
        f"    var r0 = vec4f(0.0);\n    var r1 = vec4f(0.0);\n    {body}\n"
        "    out[id.x * 2u] = r0;\n    out[id.x * 2u + 1u] = r1;\n}\n")
    dev = renderer.gpu.device
    pipe = dev.create_compute_pipeline(layout="auto", compute={
        "module": compile_wgsl(dev, tmp_path / "k.wgsl", label="test"), "entry_point": "main"})
    data = np.ascontiguousarray(inputs, np.float32)
    n = data.shape[0]
    src = dev.create_buffer_with_data(data=data.tobytes(), usage=wgpu.BufferUsage.STORAGE)
    dst = dev.create_buffer(size=n * 32, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    bg = dev.create_bind_group(layout=pipe.get_bind_group_layout(0), entries=[
        {"binding": 0, "resource": {"buffer": src}}, {"binding": 1, "resource": {"buffer": dst}}])
    enc = dev.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, bg)
    cp.dispatch_workgroups((n + 63) // 64)
    cp.end()
    dev.queue.submit([enc.finish()])
    return np.frombuffer(dev.queue.read_buffer(dst), np.float32).reshape(n, 2, 4).astype(np.float64)


WIND_BODY = """
    let d = wind_detail(a[0].xyz, a[1].xyz, a[2].xyz, a[0].w, a[1].w, a[2].w, 1.0, 0.08, -0.15);
    let g = wind_gust(a[3].xy, a[2].w, a[1].w, a[3].w);
    r0 = vec4f(d, 0.0);
    r1 = vec4f(wind_main(d, g, a[3].z, 1.0), 0.0);
"""


def wind_inputs(p, n, stiff, phase, t, strength, wind_dir=(1.0, 0.35), bend=0.012):
    m = len(p)
    a = np.zeros((m, 4, 4))
    a[:, 0, :3], a[:, 0, 3] = p, phase
    a[:, 1, :3], a[:, 1, 3] = n, t
    a[:, 2, :3], a[:, 2, 3] = stiff, strength
    d = np.array(wind_dir) / np.linalg.norm(wind_dir)
    a[:, 3, :2], a[:, 3, 2], a[:, 3, 3] = d, bend, phase
    return a


def main_bend_numpy(p, wind, bend):
    b = np.maximum(p[:, 2], 0) * bend + 1
    b = b * b
    b = b * b - b
    q = p.copy()
    q[:, :2] += wind * b[:, None]
    return q / np.linalg.norm(q, axis=1, keepdims=True) * np.linalg.norm(p, axis=1, keepdims=True)


def test_wind_base_fixed_length_kept_rest_pose_and_phases(renderer, tmp_path):
    rng = np.random.default_rng(2)
    palm = V.palm_mesh(1).vertices
    p = palm["position"].astype(np.float64)
    n, stiff = palm["normal"], palm["color"][:, :3] / 255.0
    out = run_kernel(renderer, tmp_path, "wind.wgsl", wind_inputs(p, n, stiff, 0.3, 2.7, 1.0), WIND_BODY, 4)
    moved = np.linalg.norm(out[:, 1, :3] - p, axis=1)
    base = p[:, 2] <= 1e-6
    assert base.sum() >= 7 and moved[base].max() < 1e-6          # the trunk's foot stays put
    assert moved[p[:, 2] > 8].max() > 0.1                         # the crown does move
    # main bending alone keeps the distance from the base; GPU = numpy of the same formula
    d = out[:, 0, :3]
    assert np.allclose(np.linalg.norm(out[:, 1, :3], axis=1), np.linalg.norm(d, axis=1), rtol=1e-5, atol=1e-5)
    g = np.array([1.0, 0.35]) / np.linalg.norm([1.0, 0.35])
    gust = g * (0.72 + 0.22 * np.sin(2.7 * 1.1 + 0.3 * 6.2832) + 0.06 * np.sin(2.7 * 2.9 + 0.3 * 17.0))
    assert np.abs(out[:, 1, :3] - main_bend_numpy(d, gust, 0.012)).max() < 2e-4
    # arbitrary points at height 0 with arbitrary stiffness paint do not move either
    q = np.column_stack([rng.normal(0, 2, (256, 2)), np.zeros(256)])
    o = run_kernel(renderer, tmp_path, "wind.wgsl", wind_inputs(q, rng.normal(size=(256, 3)), rng.random((256, 3)),
                                                                0.8, 5.0, 2.0), WIND_BODY, 4)
    assert np.abs(o[:, 1, :3] - q).max() < 1e-6
    # zero wind: the rest pose, at any time
    rest = run_kernel(renderer, tmp_path, "wind.wgsl", wind_inputs(p, n, stiff, 0.3, 9.1, 0.0), WIND_BODY, 4)
    assert np.abs(rest[:, 1, :3] - p).max() < 1e-6
    # two instances (different phase) bend differently at the same time; time animates each
    other = run_kernel(renderer, tmp_path, "wind.wgsl", wind_inputs(p, n, stiff, 0.71, 2.7, 1.0), WIND_BODY, 4)
    later = run_kernel(renderer, tmp_path, "wind.wgsl", wind_inputs(p, n, stiff, 0.3, 3.9, 1.0), WIND_BODY, 4)
    top = p[:, 2] > 8
    assert np.abs(other[top, 1, :3] - out[top, 1, :3]).max() > 0.02
    assert np.abs(later[top, 1, :3] - out[top, 1, :3]).max() > 0.02


LIGHT_BODY = """
    let c = foliage_light(vec3f(0.3, 0.5, 0.1), normalize(a[0].xyz), normalize(a[1].xyz), normalize(a[2].xyz),
                          vec3f(3.0), vec3f(0.4), 1.0, 1.0, a[0].w);
    r0 = vec4f(c, 0.0);
"""


def foliage_numpy(n, l, v, translucency, albedo=np.array([0.3, 0.5, 0.1]), sun=3.0, amb=0.4):
    ndl = n @ l
    h = (l + v + [0, 0, 1e-4]) / np.linalg.norm(l + v + [0, 0, 1e-4])
    front = max(ndl, 0)
    spec = max(n @ h, 0) ** 24 * 0.08 * front
    e = np.clip(v @ -l, 0, 1)
    back = np.clip(e ** 4 * 0.6 + 0.4 * np.clip(0.6 * -ndl + 0.4, 0, 1), 0, 1) * (ndl <= 0) * np.exp(-3.0 * max(-ndl, 0))
    return sun * (albedo * front + albedo * np.array([1, 1, 0.6]) * back * translucency + spec) \
        + albedo * amb * (0.75 + 0.25 * n[2])


def test_leaf_lit_from_behind_brighter_looking_toward_the_sun(renderer, tmp_path):
    """A leaf seen from its shadowed side with the sun behind it, near its crown's rim (the light
    crosses a short chord of the crown): looking into the sun (through the leaf) it glows; looking
    across it (sun off to the side behind) it is darker; a leaf with no translucency (bark) gets
    ambient only."""
    n = np.array([0.0, -1.0, 0.0])                     # the side facing the camera, which is at -y
    l = np.array([0.0, 0.35, 0.94])                    # the sun behind the leaf (+y), high
    toward = -l                                        # eye exactly opposite the sun
    across = np.array([0.8, -0.6, 0.0])                # eye on the same side, looking away from the sun
    cases = [(toward, 1.0), (across, 1.0), (toward, 0.0)]
    a = np.zeros((3, 3, 4))
    for k, (v, tr) in enumerate(cases):
        a[k, 0, :3], a[k, 0, 3], a[k, 1, :3], a[k, 2, :3] = n, tr, l, v
    out = run_kernel(renderer, tmp_path, "foliage_light.wgsl", a, LIGHT_BODY, 3)[:, 0, :3]
    ref = np.array([foliage_numpy(n, l / np.linalg.norm(l), v / np.linalg.norm(v), tr) for v, tr in cases])
    assert np.abs(out - ref).max() < 1e-4
    assert out[0].sum() > 1.5 * out[1].sum()          # toward the sun reads brighter
    assert out[1].sum() > out[2].sum()                # translucency adds light even off-axis
    assert out[0, 1] > out[0, 2] * 1.5                # the transmitted light is green-yellow


def test_placement_follows_the_density_rule():
    t = island(1)
    inst = V.place(t, 1.0)
    s = inst["yaw_phase"][:, 2].astype(int)
    x, y, z = inst["pos_scale"][:, 0], inst["pos_scale"][:, 1], inst["pos_scale"][:, 2]
    i = np.round((x - t.origin[0]) / t.spacing).astype(int)
    j = np.round((y - t.origin[1]) / t.spacing).astype(int)
    h = t.heights[j, i]
    slope = 1.0 - t.normals[j, i, 2]
    for name, kind in (("palm", KINDS[0]), ("bush", KINDS[1]), ("fern", KINDS[1]), ("grass", KINDS[2]),
                       ("tree", KINDS[0])):
        m = s == V.SPECIES.index(name)
        assert m.sum() > 100, name
        assert (h[m] > kind.band_m[0]).all() and (z[m] > 0).all(), name   # nothing under the sea / on bare sand
        assert (slope[m] < kind.max_slope).all(), name                     # nothing on cliffs
    assert (h[s == 0] < KINDS[0].band_m[3]).all()
    # count matches the density: Poisson total within 5 sigma of the rule's expectation
    dens = placement_density(t.heights, 1.0 - t.normals[..., 2], clumping(t.seed, t.heights.shape[0]))
    for name in ("palm", "tree"):   # the palm kind's ground, shared by height
        share = V.tree_share(t.heights)
        expect = (dens[..., 0] * (share if name == "tree" else 1 - share)).sum() * V.RATE[name] * t.spacing ** 2
        got = (s == V.SPECIES.index(name)).sum()
        assert abs(got - expect) < 5 * np.sqrt(expect), (name, got, expect)
    assert 10_000 <= len(inst) < 100_000                    # tens of thousands by default


def palm_grove_view(width=320, height=180):
    """Eye 25 m in front of the densest palm grove, looking through it toward the sun."""
    t = island(1)
    inst = V.place(t, 1.0)
    palms = inst[inst["yaw_phase"][:, 2] == 0]["pos_scale"][:, :2]
    near = ((palms[:, None] - palms[None]) ** 2).sum(-1) < 30 ** 2
    c = palms[np.argmax(near.sum(1))]
    sun = Settings().sun().direction()
    d = sun[:2] / np.linalg.norm(sun[:2])
    e = c - d * 25
    eye = (float(e[0]), float(e[1]), float(t.height_at(e[0], e[1])) + 1.8)
    return dict(width=width, height=height, eye=eye, look_at=(float(c[0] + d[0] * 30), float(c[1] + d[1] * 30),
                                                                eye[2] + 6.0))


@pytest.fixture(scope="module")
def grove(renderer):
    return palm_grove_view()


def test_prepass_and_main_agree_with_wind_no_holes(renderer, grove):
    """Every pixel the prepass covered with a plant is shaded by the main pass (EQUAL test held)
    while the plants bend; the plants cover a good part of the view and they moved with time."""
    base = renderer.render(Settings(**grove, disable=("vegetation",), seconds=3.0))
    depth_bare = renderer.capture("linear_depth")[..., 0].copy()
    s = Settings(**grove, seconds=3.0, params={"vegetation": {"wind_strength": 2.0}})
    graph = renderer.prepare(s)
    names = [p.name for p in graph.passes]
    before_main = names[names.index("main") - 1]
    graph.snapshot_after = {before_main: ("hdr_color",), "main": ("hdr_color",)}
    try:
        renderer.render(s)
        depth = renderer.capture("linear_depth")[..., 0].copy()
        hdr = graph.capture("hdr_color", after="main").astype(np.float32)
        pre = graph.capture("hdr_color", after=before_main).astype(np.float32)
    finally:
        graph.snapshot_after = {}
    plant = depth < depth_bare - 1e-5
    assert plant.mean() > 0.15
    shaded = np.abs(hdr - pre).max(axis=-1) > 0   # main wrote the pixel (else the sky shows through)
    assert shaded[plant].mean() == 1.0
    later = renderer.render(Settings(**grove, seconds=4.5, params={"vegetation": {"wind_strength": 2.0}}))
    assert later is not None
    moved = np.abs(renderer.capture("linear_depth")[..., 0] - depth) > 1e-4
    assert moved[plant].mean() > 0.02
    still = Settings(**grove, seconds=3.0, params={"vegetation": {"wind_strength": 0.0}})
    renderer.render(still)
    d0 = renderer.capture("linear_depth")[..., 0].copy()
    renderer.render(Settings(**{**grove}, seconds=8.0, params={"vegetation": {"wind_strength": 0.0}}))
    # no wind: the rest pose (on the plants; the ocean's waves move with time on their own)
    rest = d0 < depth_bare - 1e-5
    assert rest.mean() > 0.15
    assert np.array_equal(renderer.capture("linear_depth")[..., 0][rest], d0[rest])
    assert base is not None


def test_draw_calls_bounded_when_instances_grow_tenfold(renderer, grove):
    small = dict(grove, width=160, height=90)
    veg_passes = ("sun_shadows", "zprepass", "main")   # the passes that draw vegetation

    def draws(f):
        return sum(s.draws for s in f.stats if s.name in veg_passes)

    bare = draws(renderer.render(Settings(**small, disable=("vegetation",))))
    counts = []
    for scale in (1.0, 10.0):
        f = renderer.render(Settings(**small, params={"vegetation": {"density_scale": scale}}))
        info = next(p for p in renderer.graph.passes if p.name == "vegetation").report(renderer.ctx)
        counts.append((info["instances"], draws(f) - bare))
    (n1, d1), (n10, d10) = counts
    assert n10 > 8 * n1
    from atoll.scene.vegetation import SPECIES
    bound = (len(SPECIES) + 1) * (2 + 5)       # per camera pass and cascade: each species' meshes, the impostors
    assert 0 < d1 <= bound and 0 < d10 <= bound


def test_impostor_atlas_covers_every_view(renderer, grove):
    renderer.render(Settings(**dict(grove, width=160, height=90)))
    veg = renderer.ctx.get("vegetation_batches")
    albedo, normal = veg.atlas_images
    from atoll.draw.vegetation import ATLAS_ROWS, COLUMNS, TILE, VIEWS
    cover = albedo[..., 3].reshape(len(ATLAS_ROWS), TILE, COLUMNS, TILE).mean(axis=(1, 3)) / 255
    raised = np.array([r for _, r in ATLAS_ROWS])
    assert (cover[~raised] > 0.05).all() and (cover < 0.9).all()
    assert (cover[raised, :VIEWS] > 0.05).all() and (cover[raised, VIEWS:] == 0).all()   # raised rows: no top view
    # the normal atlas: unit normals where covered, leaves translucent, the palm trunk not
    n = normal[albedo[..., 3] > 0][:, :3] / 127.5 - 1
    assert np.abs(np.linalg.norm(n, axis=1) - 1).mean() < 0.05
    assert 0 < (normal[:TILE][albedo[:TILE, :, 3] > 0][:, 3] < 128).mean() < 0.5


def test_geometry_pass_before_the_vegetation_is_refused():
    """The batches are a declared output: a geometry pass placed before the vegetation pass would
    silently draw no plants, so the graph refuses the order."""
    from atoll.graph import FrameGraph, GraphError
    from atoll.passes.vegetation.vegetation import VegetationPass
    from atoll.passes.zprepass.zprepass import ZPrepass

    FrameGraph([VegetationPass(), ZPrepass()])
    with pytest.raises(GraphError, match="vegetation_batches"):
        FrameGraph([ZPrepass(), VegetationPass()])


def test_gpu_cull_lists_match_the_numpy_reference(renderer, grove):
    """For random cameras, their casters, reflections and sun cascades, the compute pass's lists
    (vegetation_cull.wgsl) hold exactly the plants the numpy reference keeps, per category."""
    from atoll.draw.vegetation import receiver_planes
    from atoll.draw.vegetation_cull import CAMERA, CASTERS, LIGHTS, OPEN, REFLECTION, view_record
    from atoll.scene.vegetation import SPECIES
    from atoll.scene.camera import Camera
    from atoll.scene.light_space import fit_cascades, frustum_planes, scene_bounds
    from atoll.scene.water import reflection_frustum_planes

    renderer.render(Settings(**dict(grove, width=64, height=36), params={"vegetation": {"gpu_cull": 1}}))
    veg = renderer.ctx.get("vegetation_batches")
    assert veg.gpu_path
    scene, dev = renderer.ctx.inputs.scene, renderer.gpu.device
    sun = np.asarray(scene.sun.direction(), np.float64)
    rk, rng = veg.ranges_by_kind, np.random.default_rng(7)
    busy = set()
    # eyes near a plant of each species, looking about at it (so that every category is busy)
    picks = [rng.choice(np.flatnonzero(veg.species == s)) for s in range(len(SPECIES)) if (veg.species == s).any()]
    for k, p in enumerate(veg.pos[picks]):
        eye = p + (*rng.uniform(-10, 10, 2), rng.uniform(2, 12))
        cam = Camera(tuple(eye), tuple(p + (*rng.uniform(-3, 3, 2), 0.0)), fov_y_deg=float(rng.uniform(40, 90)))
        planes = cam.frustum_planes()
        views = {CAMERA: (rk["camera"], planes, None), CASTERS: (rk["shadow"], OPEN, planes),
                 REFLECTION: (rk["reflection"], reflection_frustum_planes(cam), None)}
        cascades = fit_cascades(cam, sun, scene_bounds(scene), 1024, 6.0, 3.0, 5)
        for j, c in enumerate(cascades):   # each cascade's receivers end at the next slice (sun_shadows)
            reach = cascades[j + 1].far if j + 1 < len(cascades) else None
            views[LIGHTS + j] = (rk["shadow"], frustum_planes(np.asarray(c.view_proj, np.float64)),
                                 receiver_planes(planes, eye, reach))
        enc = dev.create_command_encoder()
        veg.cull.begin(enc)
        recs = [view_record(s, pl, eye, r, casts, sun if casts is not None else None)
                for s, (r, pl, casts) in sorted(views.items())]
        veg.cull.cull(None, enc, CAMERA, recs[:LIGHTS])
        veg.cull.cull(None, enc, LIGHTS, recs[LIGHTS:])
        dev.queue.submit([enc.finish()])
        for slot, (r, pl, casts) in views.items():
            ref = veg.reference(r, eye, pl, casts, sun)
            got = veg.cull.lists_of(slot)
            for key, idx in ref.items():
                assert np.array_equal(np.sort(got[key]), idx), (k, slot, key, len(got[key]), len(idx))
                if len(idx):
                    busy.add(key)
        assert len(busy) == len(SPECIES) + 1   # every category (each species' meshes, the impostors) was exercised


def test_a_still_view_keeps_its_culled_lists_and_a_moved_one_culls_again(renderer, grove):
    """The GPU cull skips a slot whose view record is unchanged: after the grove, another view,
    then the grove again, every slot's lists hold what a fresh cull of the grove gives, and a
    second still frame changes none of them."""
    from atoll.draw.vegetation_cull import LIGHTS

    small = dict(grove, width=160, height=90)
    fresh = {"sun_shadows": {"far_refresh": 5}}

    def lists():
        cull = renderer.ctx.get("vegetation_batches").cull
        return {slot: {k: np.sort(v) for k, v in cull.lists_of(slot).items()} for slot in range(LIGHTS + 3)}

    renderer.render(Settings(**small, params=fresh))
    first = lists()
    other = {k: v for k, v in small.items() if k not in ("eye", "look_at")}
    renderer.render(Settings(**other, camera="overview", params=fresh))
    moved = lists()
    renderer.render(Settings(**small, params=fresh))
    again = lists()
    renderer.render(Settings(**small, params=fresh))
    still = lists()
    assert any(not np.array_equal(first[s][k], moved[s][k]) for s in first for k in first[s])
    for s in first:
        for k in first[s]:
            assert np.array_equal(first[s][k], again[s][k]), (s, k)
            assert np.array_equal(again[s][k], still[s][k]), (s, k)


def test_gpu_and_numpy_paths_draw_the_same_image(renderer, grove):
    small = dict(grove, width=160, height=90, seconds=2.0)
    # every cascade redrawn: the far ones are otherwise redrawn in turn and may still hold an
    # earlier frame's swaying plants (a 1/255 difference after another test's frame)
    fresh = {"sun_shadows": {"far_refresh": 5}}
    gpu = renderer.render(Settings(**small, params={"vegetation": {"gpu_cull": 1}, **fresh})).image.astype(np.int16)
    assert renderer.ctx.get("vegetation_batches").gpu_path
    ref = renderer.render(Settings(**small, params={"vegetation": {"gpu_cull": 0}, **fresh})).image.astype(np.int16)
    assert not renderer.ctx.get("vegetation_batches").gpu_path
    assert np.abs(gpu - ref).max() == 0


def test_shore_plants_appear_in_the_reflection(renderer):
    """The reflection draws the plants as impostors: with the vegetation on, the reflection
    changes around the mirrored image of the plants near the shore, and not elsewhere much."""
    from atoll.scene.water import WATER_LEVEL, reflection_frustum_planes, reflection_view_proj

    s = dict(width=320, height=180, camera="beach", seconds=0.0)
    renderer.render(Settings(**s, disable=("vegetation",)))
    bare = renderer.capture("reflection")[..., :3].astype(np.float32)
    renderer.render(Settings(**s))
    refl = renderer.capture("reflection")[..., :3].astype(np.float32)
    veg, cam = renderer.ctx.get("vegetation_batches"), renderer.ctx.inputs.camera
    changed = np.abs(refl - bare).max(axis=-1) > 1e-3
    h, w = changed.shape
    # the reflection's 12 plants nearest the water (their mirror images least hidden by the
    # shore): around their crowns' mirror images
    idx = veg.reference(veg.ranges_by_kind["reflection"], cam.eye, reflection_frustum_planes(cam))[("impostor", -1)]
    idx = idx[np.argsort(veg.pos[idx, 2])[:12]]
    top = veg.pos[idx] + np.c_[np.zeros((len(idx), 2)), veg.heights[idx] * 0.7]
    clip = np.c_[top, np.ones(len(idx))] @ reflection_view_proj(cam, WATER_LEVEL).T
    ndc = clip[:, :2] / clip[:, 3:4]
    x = ((ndc[:, 0] * 0.5 + 0.5) * w).astype(int)
    y = ((0.5 - ndc[:, 1] * 0.5) * h).astype(int)
    inside = (clip[:, 3] > 0) & (x >= 2) & (x < w - 2) & (y >= 2) & (y < h - 2)
    assert inside.sum() > 3
    near = [changed[b - 2:b + 3, a - 2:a + 3].any() for a, b in zip(x[inside], y[inside])]
    assert np.mean(near) > 0.5
    assert changed.mean() < 0.5   # the sky and the far sea stay as they were


# measured at rest (wind 0), 320x180 at 32.2 degrees (a 640x360 frame's pixels): coverage ratio,
# difference of the means in 1/255; the bounds leave room for the adapter's rounding
SWITCH_MATCH = {"palm": (0.95, 3.6, 6.0), "tree": (1.02, 2.6, 4.0), "bush": (1.01, 3.1, 4.0),
                "fern": (0.80, 5.4, 7.0)}


@pytest.mark.parametrize("species", sorted(SWITCH_MATCH))
def test_impostor_matches_its_mesh_at_the_switch(renderer, species):
    """Each species' plant alone at its switch distance (medium quality), drawn as its mesh and
    as its impostor, in the rest pose (tests/land_metrics.py impostor_compare): the impostor
    covers its mesh's pixels within 15 % (the fern, 20 pixels at this size, within 25 %), and the
    two means over the plant differ by little. The per-pixel difference is left to
    benchmarks/look_land.py: it is 22-49/255, mostly leaf-against-gap pixels of the silhouette
    and single texels of the leaves."""
    from land_metrics import impostor_compare

    bound = SWITCH_MATCH[species][2]
    # impostor_depth 1 (high and very_high; medium keeps flat cards for the software adapter's time)
    m = impostor_compare(renderer, species, vegetation={"wind_strength": 0.0, "impostor_depth": 1})
    assert m["pixels"] > (15 if species == "fern" else 80), f"the {species} should be in view"
    tol = 0.25 if species == "fern" else 0.15
    assert abs(m["coverage"] - 1) < tol, f"the {species} impostor covers {m['coverage']:.2f}x its mesh's pixels"
    assert m["mean"] < bound, f"the {species}'s mesh and impostor means differ by {m['mean']:.1f}/255"


def test_switch_band_shows_no_stipple_at_a_still_camera(renderer):
    """Trees 70 m off, in the near/far band: each plant shows whole as its mesh or as its
    impostor (per plant switch distance), so neighbouring pixels agree on which one they show
    (tests/land_metrics.py fade_stipple; the per-pixel dithered cross-fade it replaced: 70 % of
    neighbouring pairs disagreed)."""
    from land_metrics import fade_stipple

    frac, pixels = fade_stipple(renderer)
    assert pixels > 150, "trees should stand in the band"
    assert frac < 0.05, f"{frac:.1%} of neighbouring pixel pairs in the band switch drawing"
