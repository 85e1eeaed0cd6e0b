"""The measurements of #22 (the island up close), shared by tests/test_look_land.py and
benchmarks/look_land.py: each takes a Renderer that has just rendered the view it measures."""

from __future__ import annotations

import numpy as np


def unit(img: np.ndarray) -> np.ndarray:
    """A captured rgba8unorm channel as 0..1 floats."""
    a = img.astype(np.float32)
    return a / 255.0 if img.dtype == np.uint8 else a


def world_positions(renderer) -> np.ndarray:
    """(H, W, 3) world position of every pixel from linear depth (shaders/depth.wgsl's formula)."""
    cam = renderer.ctx.inputs.camera
    d = renderer.capture("linear_depth")[..., 0].astype(np.float64)
    h, w = d.shape
    c = cam.far_corners()
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    top = c[0][None, :] * (1 - u)[:, None] + c[1][None, :] * u[:, None]
    bottom = c[2][None, :] * (1 - u)[:, None] + c[3][None, :] * u[:, None]
    vv = top[None] * (1 - v)[:, None, None] + bottom[None] * v[:, None, None]
    return np.asarray(cam.eye)[None, None] + vv * d[..., None], d


def depth_normals(p: np.ndarray) -> np.ndarray:
    """Geometric normals from neighbouring positions (central differences), facing up."""
    dx = np.gradient(p, axis=1)
    dy = np.gradient(p, axis=0)
    n = np.cross(dx, dy)
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)
    return np.where(n[..., 2:3] < 0, -n, n)


def isolated_flips(mask: np.ndarray, valid: np.ndarray, step: float = 0.3) -> float:
    """Fraction of the valid pixels whose value differs by more than `step` from all 8 neighbours."""
    h, w = mask.shape
    c = mask[1:-1, 1:-1]
    iso = np.ones_like(c, bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dy or dx:
                iso &= np.abs(c - mask[1 + dy:h - 1 + dy, 1 + dx:w - 1 + dx]) > step
    v = valid[1:-1, 1:-1]
    return float((iso & v).sum() / max(v.sum(), 1))


def sunlit_slope_flips(renderer, ground=None) -> tuple[float, int]:
    """Isolated flips of the sun mask over the sunlit slopes of the last frame: ground pixels
    (not sky, not the sea) facing the sun (geometric N.L > 0.15) within 300 m, whose normal is
    smooth (no depth edge: a silhouette's neighbours are another surface). `ground`: the linear
    depth of the same view without vegetation, to leave the plants' own pixels out (a tree's
    big leaf cards read as smooth sunlit surfaces, their dappled self-shadow as flips).
    Returns (fraction, pixels)."""
    p, d = world_positions(renderer)
    n = depth_normals(p)
    sun = renderer.ctx.inputs.scene.sun.direction()
    ndl = n @ np.asarray(sun, np.float64)
    rel = np.abs(np.gradient(d, axis=0)) + np.abs(np.gradient(d, axis=1))
    dist = np.linalg.norm(p - np.asarray(renderer.ctx.inputs.camera.eye)[None, None], axis=-1)
    valid = (d < 0.999) & (p[..., 2] > 0.3) & (ndl > 0.15) & (rel < 0.01 * d) & (dist < 300.0)
    if ground is not None:
        valid &= np.abs(d - ground) < 1e-3 * np.maximum(ground, 1e-6)
    mask = unit(renderer.capture("shadow_mask"))[..., 0]
    return isolated_flips(mask, valid), int(valid.sum())


def caustics_ratio(renderer, camera="beach", time="12:00", size=(320, 180)) -> tuple[float, float, int]:
    """The sea floor with caustics over the same floor without them (the `refraction` copy the
    ocean reads: the opaque scene before the water), brightest channel, over the lit floor
    pixels the caustics reach. Returns (max ratio, 99th percentile, pixels)."""
    from atoll.api import Settings
    w, h = size
    renderer.render(Settings(width=w, height=h, camera=camera, time=time))
    light = renderer.capture("caustics")[..., :3].astype(np.float32).max(-1)
    with_c = renderer.capture("refraction")[..., :3].astype(np.float32).max(-1)
    renderer.render(Settings(width=w, height=h, camera=camera, time=time, disable=["caustics"]))
    without = renderer.capture("refraction")[..., :3].astype(np.float32).max(-1)
    m = (light > 0) & (without > 0.05)
    ratio = with_c[m] / without[m]
    return float(ratio.max()), float(np.percentile(ratio, 99)), int(m.sum())


def particles_in_shadow(renderer, camera="beach", time="17:30", size=(320, 180)) -> tuple[float, int]:
    """How much brighter the particles make shadowed ground (mask R < 0.3): the HDR image with
    them over the same view without them, mean over the sprites' shadowed pixels (spray lit by
    the full sun glows on a shaded beach; lit like the sand it stays near 1). Returns (ratio, pixels)."""
    from atoll.api import Settings
    w, h = size
    renderer.render(Settings(width=w, height=h, camera=camera, time=time))
    with_p = renderer.capture("hdr_color")[..., :3].astype(np.float32).sum(-1)
    mask = unit(renderer.capture("shadow_mask"))[..., 0]
    renderer.render(Settings(width=w, height=h, camera=camera, time=time, disable=["particles"]))
    without = renderer.capture("hdr_color")[..., :3].astype(np.float32).sum(-1)
    dark = (np.abs(with_p - without) > 1e-3) & (mask < 0.3)
    return float(with_p[dark].mean() / max(without[dark].mean(), 1e-6)) if dark.any() else 1.0, int(dark.sum())


SHADED_EYE = ((326.74, -142.38, 5.24), (336.74, -139.38, 4.24))   # 1.7 m above the shore in the hill's shadow at 17:30


def weapon_shadow_ratio(renderer, eye=None, look_at=None, camera="beach", time="17:30", size=(320, 180)) -> float:
    """The weapon's mean HDR brightness over its pixels with the sun's shadows over the same
    without them (sun_shadows off: no cascade, lit). 1 where the eye stands in sun."""
    from atoll.api import Settings
    w, h = size
    view = dict(eye=eye, look_at=look_at) if eye is not None else dict(camera=camera)
    vals = []
    for off in ([], ["sun_shadows"]):
        renderer.render(Settings(width=w, height=h, time=time, weapon=True, disable=off, **view))
        on = renderer.capture("weapon_mask")[..., 0] > 0
        vals.append(float(renderer.capture("hdr_color")[..., :3].astype(np.float32).mean(-1)[on].mean()))
    return vals[0] / vals[1]


GRASS_VIEW = ((335.79, -129.79, 4.44), (312.45, -120.84, 12.2))   # inland from the hut, over the grass


def detail_variance(renderer, eye=GRASS_VIEW[0], look_at=GRASS_VIEW[1], size=(320, 180), time="16:00",
                    param="detail_strength") -> dict:
    """What the detail normals (or, param="detail_albedo", the detail albedo) do to the terrain's
    shading by distance: the HDR luminance with the main pass's detail over the same without it
    (the param at 0), less 1, its variance on smooth ground per band of distance
    {(lo, hi): (variance, pixels)}: for the normals the variance of N.L and the ambient's N.z
    the bent normals add, the detail's share of the normal variance."""
    from atoll.api import Settings
    w, h = size
    lum = []
    for extra in ({}, {"set": {"main": {param: 0.0}}}):
        renderer.render(Settings(width=w, height=h, eye=eye, look_at=look_at, time=time, **extra))
        lum.append(renderer.capture("hdr_color")[..., :3].astype(np.float64) @ np.array([0.2126, 0.7152, 0.0722]))
    p, d = world_positions(renderer)
    effect = lum[0] / np.maximum(lum[1], 1e-5) - 1.0
    dist = np.linalg.norm(p - np.asarray(eye)[None, None], axis=-1)
    ground = (d < 0.999) & (p[..., 2] > 0.3)
    out = {}
    for lo, hi in ((0, 10), (10, 20), (20, 30), (45, 200)):
        m = ground & (dist >= lo) & (dist < hi)
        out[(lo, hi)] = (float(effect[m].var()) if m.sum() > 50 else float("nan"), int(m.sum()))
    return out


GRAZING_VIEW = ((335.79, -129.79, 3.3), (312.45, -120.84, 5.0))   # eye low over the grass, looking along it


def grass_to_ground(renderer, time="10:00", size=(320, 180)) -> tuple[float, int]:
    """At a grazing angle over the grass: the plants' pixels (those the vegetation changes) over
    the ground behind them (the same pixels with the vegetation pass off), mean HDR luminance:
    edge-on cards shaded with their own horizontal normal read as dark streaks (< 0.6).
    Returns (ratio, pixels)."""
    from atoll.api import Settings
    w, h = size
    lum = []
    for off in ([], ["vegetation"]):
        renderer.render(Settings(width=w, height=h, eye=GRAZING_VIEW[0], look_at=GRAZING_VIEW[1], time=time, disable=off))
        lum.append(renderer.capture("hdr_color")[..., :3].astype(np.float64) @ np.array([0.2126, 0.7152, 0.0722]))
    d = renderer.capture("linear_depth")[..., 0]
    plants = (np.abs(lum[0] - lum[1]) > 1e-3 * np.maximum(lum[1], 1e-3)) & (d < 0.999)
    return float(lum[0][plants].mean() / max(lum[1][plants].mean(), 1e-6)), int(plants.sum())


CLIFF_VIEW = ((-236.24, -310.31, 16.0), (-193.84, -254.61, 15.0))   # 70 m off the cliff, facing it


def cliff_isotropy(renderer, size=(320, 180), time="12:00") -> tuple[float, int]:
    """Streaks down a cliff: over the steep face's pixels (geometric n.z < 0.6, 2-24 m above the
    sea, no depth edge within 2 pixels) the mean squared vertical step of log HDR luminance over
    the horizontal one. Near 1 where the colour varies alike both ways; colour noise projected
    from above stretches down the face (vertical streaks: well below 1). Without the vegetation:
    the trees on the cliff's edge throw real vertical shadows down it at noon, which are not the
    colour's mapping. Returns (ratio, pixels)."""
    from atoll.api import Settings
    w, h = size
    renderer.render(Settings(width=w, height=h, eye=CLIFF_VIEW[0], look_at=CLIFF_VIEW[1], time=time,
                             disable=("vegetation",)))
    p, d = world_positions(renderer)
    n = depth_normals(p)
    rel = np.abs(np.gradient(d, axis=0)) + np.abs(np.gradient(d, axis=1))
    face = (d < 0.999) & (n[..., 2] < 0.6) & (p[..., 2] > 2.0) & (p[..., 2] < 24.0) & (rel < 0.01 * d)
    for _ in range(2):
        face[1:-1, 1:-1] &= face[:-2, 1:-1] & face[2:, 1:-1] & face[1:-1, :-2] & face[1:-1, 2:]
    lum = renderer.capture("hdr_color")[..., :3].astype(np.float64) @ np.array([0.2126, 0.7152, 0.0722])
    lum = np.log(np.maximum(lum, 1e-4))
    gx, gy = np.diff(lum, axis=1), np.diff(lum, axis=0)
    ex = np.mean(gx[face[:, 1:] & face[:, :-1]] ** 2)
    ey = np.mean(gy[face[1:] & face[:-1]] ** 2)
    return float(ey / ex), int(face.sum())


# Up-facing metal faces in the objects' own frames: (kind, x half-size, y half-size, z of the
# face at x = 0, dz/dx). The container's lid; the hut's corrugated roof, tilted 6 degrees seaward.
METAL_FACES = {"container": ("container", 2.8, 1.0, 2.6, 0.0),
               "roof": ("hut", 1.7, 2.2, 2.625, -0.105)}


def metal_highlight(renderer, face="container", time="16:00", size=(320, 180), dist=14.0) -> tuple[float, int]:
    """The Cook-Torrance lobe on an up-facing metal face in sun: its mean HDR luminance seen from
    the sun's mirror direction over the same face seen from the opposite azimuth at the same
    elevation. The diffuse term does not depend on the view (same N.L, shadow, albedo), so a
    ratio near 1 means no visible specular. Returns (ratio, face pixels in the dimmer view)."""
    from atoll.api import Settings
    from atoll.scene.objects import place_objects

    from atoll.scene.scene import island

    kind, hx, hy, z0, slope = METAL_FACES[face]
    sun = np.asarray(Settings(time=time).sun().direction(), np.float64)
    m = np.asarray(place_objects(island(1)).instances[kind][0], np.float64).reshape(4, 4)
    inv = np.linalg.inv(m)
    centre = (m @ np.array([0.0, 0.0, z0, 1.0]))[:3]
    means, counts = [], []
    for side in (1.0, -1.0):
        v = np.array([-sun[0] * side, -sun[1] * side, sun[2]])     # the mirror direction, or turned 180 degrees
        renderer.render(Settings(width=size[0], height=size[1], eye=tuple(centre + dist * v),
                                 look_at=tuple(centre), time=time))
        p, _ = world_positions(renderer)
        loc = np.einsum("ij,hwj->hwi", inv[:3, :3], p) + inv[:3, 3]
        on = ((np.abs(loc[..., 0]) < hx) & (np.abs(loc[..., 1]) < hy)
              & (np.abs(loc[..., 2] - (z0 + slope * loc[..., 0])) < 0.08))
        lum = renderer.capture("hdr_color")[..., :3].astype(np.float64) @ np.array([0.2126, 0.7152, 0.0722])
        means.append(float(lum[on].mean()) if on.any() else float("nan"))
        counts.append(int(on.sum()))
    return means[0] / means[1], min(counts)


IMPOSTOR_PLANTS = ("palm", "tree", "bush", "fern")
HALF_FOV = 32.2   # degrees: at half the size the view as sharp as the default 60 degrees at full size


def only(species=IMPOSTOR_PLANTS):
    """The built-in island with these species' plants only (by default those with impostors: no
    grass) and no objects (scene/spec.py)."""
    from atoll.scene.spec import SPECIES, SceneSpec

    return SceneSpec(vegetation=tuple((s, float(s in species)) for s in SPECIES), island_objects=False)


def impostor_view(species: str, distance: float, seed: int = 1, views: str = "any"):
    """(eye, look_at, plant centre, plant height) for seeing one plant of `species` from
    `distance` with nothing in the way, on the island holding that species only (`only`): the
    most isolated of its instances (no other within 8 m), from the first azimuth whose sight line
    passes no other plant within 3 m and clears the terrain; the eye level with the plant's
    middle. `views`: "any" (24 azimuths), "baked" (the directions an atlas view was baked from,
    in the plant's frame) or "between" (half-way between two of them)."""
    from atoll.draw.vegetation import VIEWS
    from atoll.scene import vegetation as V
    from atoll.scene.scene import island

    t = island(seed)
    inst = V.place(t, 1.0, only((species,)).vegetation_scale())
    p = inst["pos_scale"][:, :3].astype(np.float64)
    mine = np.flatnonzero(inst["yaw_phase"][:, 2].astype(int) == V.SPECIES.index(species))
    rng = np.random.default_rng(3)
    mine = rng.choice(mine, min(len(mine), 400), replace=False)
    d = np.sqrt(((p[mine, None, :2] - p[None, :, :2]) ** 2).sum(-1))
    crowd = (d < 8.0).sum(1)                      # itself included
    base_height = V.species_meshes(seed)[V.SPECIES.index(species)].height
    for i in mine[np.argsort(crowd, kind="stable")]:
        c = p[i]
        height = base_height * float(inst["pos_scale"][i, 3])
        mid = c + np.array([0.0, 0.0, 0.5 * height])
        lift = np.array([0.0, 0.0, max(2.0 - 0.5 * height, 0.0)])   # an eye 2 m over low plants
        yaw = float(inst["yaw_phase"][i, 0])
        if views == "any":
            azimuths = np.linspace(0, 2 * np.pi, 24, endpoint=False)
        else:
            azimuths = yaw + 2 * np.pi * (np.arange(VIEWS) + (0.5 if views == "between" else 0.0)) / VIEWS
        for a in azimuths:
            eye = mid + lift + distance * np.array([np.cos(a), np.sin(a), 0.0])
            s = np.linspace(0.0, 0.9, 64)[:, None]
            line = eye[None] * (1 - s) + mid[None] * s
            ground = np.nan_to_num(t.height_at(line[:, 0], line[:, 1]), nan=-1e9)
            if (ground > line[:, 2] - 0.5 * (1.0 - s[:, 0] / 0.9) - 0.2).any():
                continue
            # other plants near the sight line (2D distance to the segment, beyond 3 m of the target)
            q = p[:, :2] - eye[:2]
            seg = mid[:2] - eye[:2]
            u = np.clip(q @ seg / (seg @ seg), 0, 1)
            off = np.linalg.norm(q - u[:, None] * seg[None], axis=1)
            near_target = np.linalg.norm(p[:, :2] - c[:2], axis=1) < 0.5
            if ((off < 3.0 + 6.0 * u) & ~near_target & (u < 0.995)).any():
                continue
            return tuple(eye), tuple(mid), c, height
    raise RuntimeError(f"no clear view of a {species}")


def impostor_compare(renderer, species: str = "palm", size=(320, 180), time="12:00", views: str = "any",
                     vegetation: dict | None = None, keep: bool = False, disable: tuple = (), fov: float = HALF_FOV) -> dict:
    """One plant at its switch distance (medium quality; alone on the island with its species, `only`) drawn as its mesh (switch_scale 1.5) and as its impostor (switch_scale 0.6). A plant
    pixel is one where that drawing is nearer than the view without vegetation and within the
    plant's depth range (so plants behind it, and shadows on the ground, do not count). Returns
    mad: the mean absolute difference of the final 8-bit image over the union of both drawings'
    plant pixels (leaf against gap counts), mean: the difference of the two means there (largest
    channel: the brightness or tint the switch pops by), coverage: impostor pixels over mesh
    pixels, pixels: the union; and the parts: shading (the mean absolute difference where both
    cover the pixel: the lighting), silhouette (the pixels only one of them covers, over the
    union: the geometry), both (pixels). `vegetation`: more of the pass's parameters for both
    drawings; `disable`: passes left out of both (to part the terms); `fov`: degrees (by default the plant
    as large in pixels as in a 640x360 frame); `keep`: the images and masks too."""
    from atoll.api import Settings
    from atoll.draw.vegetation import QUALITY, SWITCH_RATIO

    switch = QUALITY[1][1] * SWITCH_RATIO.get(species, 1.0)
    eye, at, c, height = impostor_view(species, switch, views=views)
    img, pos = {}, {}
    # every cascade drawn each frame: the far ones otherwise keep the last frame's casters
    fresh = {"sun_shadows": {"far_refresh": 5}}
    off = {"disable": list(disable)} if disable else {}
    for tag, extra in (("mesh", {"set": {"vegetation": {**(vegetation or {}), "switch_scale": 1.5}, **fresh}, **off}),
                       ("impostor", {"set": {"vegetation": {**(vegetation or {}), "switch_scale": 0.6}, **fresh}, **off})):
        f = renderer.render(Settings(width=size[0], height=size[1], eye=eye, look_at=at, time=time,
                                     fov=fov, scene=only((species,)), **extra))
        img[tag] = f.image[..., :3].astype(np.float64)
        pos[tag], _ = world_positions(renderer)
        if keep:
            for name in ("shadow_mask", "ao"):
                img[f"{tag}_{name}"] = renderer.capture(name).astype(np.float64)
    # the plant's pixels: inside its cylinder (the crown's half-width at most, scene/vegetation.py
    # radii) and above the ground there (its species alone on the island, nothing else is)
    terrain = renderer.ctx.inputs.scene.terrain
    reach = max(height * 0.6, 2.0)
    mine = {}
    for k, p in pos.items():
        ground = np.nan_to_num(terrain.height_at(p[..., 0].ravel(), p[..., 1].ravel()), nan=1e9).reshape(p.shape[:2])
        mine[k] = ((np.linalg.norm(p[..., :2] - c[:2], axis=-1) < reach) & (p[..., 2] > ground + 0.25)
                   & (p[..., 2] < c[2] + 1.1 * height))
    plant = mine["mesh"] | mine["impostor"]
    both = mine["mesh"] & mine["impostor"]
    diff = img["mesh"] - img["impostor"]
    out = {"mad": float(np.abs(diff[plant]).mean()), "mean": float(np.abs(diff[plant].mean(0)).max()),
           "coverage": float(mine["impostor"].sum() / max(mine["mesh"].sum(), 1)), "pixels": int(plant.sum()),
           "shading": float(np.abs(diff[both]).mean()) if both.any() else 0.0,
           "silhouette": float((plant & ~both).sum() / max(plant.sum(), 1)), "both": int(both.sum())}
    if keep:
        out.update(images=img, masks=mine)
    return out


def fade_stipple(renderer, size=(320, 180), time="12:00", vegetation: dict | None = None) -> tuple[float, int]:
    """A still camera on trees about 70 m off (the switch at medium quality; the island with
    trees only): each plant pixel whose plant lies in the cross-fade band (+-fade_band_m around
    the switch) is labelled by which drawing it shows, the all-mesh or the all-impostor frame's
    (where those differ by more than 8/255); returns the fraction of the pairs of such
    neighbouring pixels (side by side or one above the other) whose labels differ (the stipple
    of a per-pixel dithered cross-fade: about half; a plant that switches whole: its outline
    only), and the labelled pixels' count."""
    from atoll.api import Settings
    from atoll.draw.vegetation import QUALITY

    switch = QUALITY[1][1]
    eye, at, _, _ = impostor_view("tree", switch)
    img, dist = {}, {}
    fresh = {"sun_shadows": {"far_refresh": 5}}
    veg = dict(vegetation or {})
    for tag, extra in (("fade", {"set": {"vegetation": veg, **fresh}}),
                       ("mesh", {"set": {"vegetation": {**veg, "switch_scale": 3.0}, **fresh}}),
                       ("impostor", {"set": {"vegetation": {**veg, "switch_scale": 0.3}, **fresh}}),
                       ("bare", {"disable": ["vegetation"]})):
        f = renderer.render(Settings(width=size[0], height=size[1], eye=eye, look_at=at, time=time,
                                     fov=HALF_FOV, scene=only(("tree",)), **extra))
        img[tag] = f.image[..., :3].astype(np.float64)
        p, _ = world_positions(renderer)
        dist[tag] = np.linalg.norm(p - np.asarray(eye)[None, None], axis=-1)
    band = veg.get("fade_band_m", 6.0)
    plant = (dist["fade"] < dist["bare"] - 0.5) & (np.abs(dist["fade"] - switch) < band + 3.0)
    to_mesh = np.abs(img["fade"] - img["mesh"]).sum(-1)
    to_imp = np.abs(img["fade"] - img["impostor"]).sum(-1)
    apart = plant & (np.abs(img["mesh"] - img["impostor"]).max(-1) > 8)
    label = to_mesh < to_imp
    pairs = flips = 0
    for a, b, la, lb in ((apart[:, 1:], apart[:, :-1], label[:, 1:], label[:, :-1]),
                         (apart[1:], apart[:-1], label[1:], label[:-1])):
        both = a & b
        pairs += int(both.sum())
        flips += int((both & (la != lb)).sum())
    return flips / max(pairs, 1), int(apart.sum())


def canopy_coverage(renderer, size=(320, 180), time="12:00", vegetation: dict | None = None,
                    scene=None, fov: float | None = None) -> tuple[float, int]:
    """The overview at noon: the fraction of the forest's land pixels (the ground where the
    trees' and palms' placement density, scene/vegetation_density.py, is above half) that a
    plant covers (nearer than the ground by 0.3 m). Returns (fraction, forest pixels). `fov`:
    degrees (HALF_FOV: the view's middle at a frame twice the size's pixels)."""
    from atoll.api import Settings
    from atoll.scene.vegetation import SPECIES_KIND
    from atoll.scene.vegetation_density import clumping, placement_density

    dist = {}
    for tag, extra in (("plants", {"set": {"vegetation": dict(vegetation or {})}}), ("bare", {"disable": ["vegetation"]})):
        view = {"fov": fov} if fov is not None else {}
        renderer.render(Settings(width=size[0], height=size[1], camera="overview", time=time, scene=scene, **view, **extra))
        p, _ = world_positions(renderer)
        dist[tag] = np.linalg.norm(p - np.asarray(renderer.ctx.inputs.camera.eye)[None, None], axis=-1)
        if tag == "bare":
            ground = p
    t = renderer.ctx.inputs.scene.terrain
    n = t.heights.shape[0]
    dens = placement_density(t.heights.astype(np.float64), 1.0 - t.normals[..., 2].astype(np.float64),
                             clumping(t.seed, n))[..., SPECIES_KIND["tree"]]
    i = np.clip(np.round((ground[..., 0] - t.origin[0]) / t.spacing).astype(int), 0, n - 1)
    j = np.clip(np.round((ground[..., 1] - t.origin[1]) / t.spacing).astype(int), 0, n - 1)
    land = np.isfinite(t.height_at(ground[..., 0].ravel(), ground[..., 1].ravel())).reshape(i.shape)
    forest = land & (dens[j, i] > 0.5) & (ground[..., 2] > 0.2)
    covered = dist["plants"] < dist["bare"] - 0.3
    return float(covered[forest].mean()), int(forest.sum())
