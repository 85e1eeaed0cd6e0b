"""Procedural material textures, their mipmaps, and BC (DXT) compression as the report found it.

Every object material has three layers (one array layer per material, MATERIALS order):
- albedo   (sRGB colour)                       -> BC1 (8 bytes per 4x4 block)
- specular (rgb: F0 / specular colour, a: gloss) -> BC3 (16 bytes: BC1 colour + alpha block)
- normal   (tangent-space x, y in 0..1)          -> BC5 (two alpha-style blocks, z rebuilt in the shader)
The particle sprite (soft puff, alpha) is BC3 too. Mipmaps are box-filtered in numpy down to 4x4
(one BC block; smaller levels are left out: the sampler clamps to the last level), normals
renormalised per level. Encoding uses ispc-texcomp (the fastest and best-PSNR encoder we measured;
see docs/geometry.md#main). On real GPUs the BC blocks are uploaded as they are; on the software adapter the
blocks are decoded here in numpy (`decode_*`) and uploaded as rgba8 / rg8 (lavapipe samples BC
3.6-4.5x slower than rgba8), so both paths show the same compression artefacts.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

SIZE = 256            # texels per side of each material layer
SPRITE_SIZE = 64
MATERIALS = ("roof_metal", "wood", "barrel_paint", "container_paint", "rock", "gun_metal")
METAL = {"roof_metal", "barrel_paint", "container_paint", "gun_metal"}   # Cook-Torrance materials

BLOCK_BYTES = {"bc1": 8, "bc1l": 8, "bc3": 16, "bc5": 16}   # bc1l: BC1 of linear data
BC_FORMAT = {"bc1": "bc1-rgba-unorm-srgb", "bc1l": "bc1-rgba-unorm", "bc3": "bc3-rgba-unorm", "bc5": "bc5-rg-unorm"}
RAW_FORMAT = {"bc1": "rgba8unorm-srgb", "bc1l": "rgba8unorm", "bc3": "rgba8unorm", "bc5": "rg8unorm"}
RAW_CHANNELS = {"bc1": 4, "bc1l": 4, "bc3": 4, "bc5": 2}


# ---------------------------------------------------------------- procedural content (numpy only)

def tile_noise(rng: np.random.Generator, n: int, cells_x: int, cells_y: int | None = None) -> np.ndarray:
    """(n, n) smooth value noise in [0, 1] that tiles: the lattice wraps around."""
    cells_y = cells_y or cells_x
    lattice = rng.random((cells_y, cells_x))
    u = np.arange(n) / n * cells_x
    v = np.arange(n) / n * cells_y
    i, j = u.astype(np.int64), v.astype(np.int64)
    tx, ty = u - i, v - j
    tx, ty = tx * tx * (3 - 2 * tx), ty * ty * (3 - 2 * ty)
    i1, j1 = (i + 1) % cells_x, (j + 1) % cells_y
    a, b = lattice[np.ix_(j, i)], lattice[np.ix_(j, i1)]
    c, d = lattice[np.ix_(j1, i)], lattice[np.ix_(j1, i1)]
    tx, ty = tx[None, :], ty[:, None]
    return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty


def tile_fbm(rng, n: int, cells: int, octaves: int = 4, stretch: int = 1) -> np.ndarray:
    total, norm, amp = np.zeros((n, n)), 0.0, 1.0
    for k in range(octaves):
        c = cells << k
        total += amp * tile_noise(rng, n, min(c * stretch, n), min(c, n))
        norm += amp
        amp *= 0.5
    return total / norm


def normals_from_height(h: np.ndarray, strength: float) -> np.ndarray:
    """Tangent-space unit normals (n, n, 3) of a tiling height field (texel units x strength)."""
    dx = (np.roll(h, -1, 1) - np.roll(h, 1, 1)) * 0.5 * strength
    dy = (np.roll(h, -1, 0) - np.roll(h, 1, 0)) * 0.5 * strength
    n = np.stack([-dx, -dy, np.ones_like(h)], -1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def _material(name: str, rng, n: int):
    """(albedo rgb linear-ish 0..1 as displayed sRGB, specular rgb, gloss, height) for a material."""
    u = np.arange(n) / n
    uu, vv = np.meshgrid(u, u)
    grain = tile_fbm(rng, n, 4, 5)
    fine = tile_noise(rng, n, 64)
    if name == "roof_metal":
        # Galvanised corrugated sheet: 8 ridges across u, rust streaks running down v.
        streak = tile_fbm(rng, n, 4, 4, stretch=1)
        streak = np.clip((tile_noise(rng, n, 16, 2) * 0.7 + streak * 0.6 - 0.55) * 3.0, 0, 1)
        steel = np.array([0.62, 0.63, 0.64]) * (0.85 + 0.3 * grain[..., None])
        rust = np.array([0.45, 0.22, 0.10]) * (0.7 + 0.5 * fine[..., None])
        # Grunge modulates the steel rather than masking it: rust streaks at most 60 % deep, gloss
        # kept above 0.45 (the Cook-Torrance lobe stays visible across the sheet).
        streak = 0.6 * streak
        albedo = steel * (1 - streak[..., None]) + rust * streak[..., None]
        spec = np.array([0.56, 0.57, 0.58]) * (1 - streak[..., None]) + 0.04 * streak[..., None]
        gloss = 0.82 - 0.3 * streak - 0.06 * fine
        height = 0.5 + 0.5 * np.sin(2 * np.pi * 8 * uu)
        return albedo, spec, gloss, height * 6.0
    if name == "wood":
        planks = (vv * 6) % 1.0
        groove = np.clip(1 - np.abs(planks - 0.5) * 2, 0, 1) ** 0.15
        rings = 0.5 + 0.5 * np.sin(2 * np.pi * (uu * 3 + tile_noise(rng, n, 4) * 3 + np.floor(vv * 6) * 0.37))
        albedo = np.array([0.42, 0.28, 0.16]) * (0.7 + 0.25 * rings[..., None] + 0.2 * grain[..., None])
        albedo = albedo * groove[..., None]
        return albedo, np.full((n, n, 3), 0.04), 0.25 + 0.1 * fine, groove * 2.0 + rings * 0.3
    if name in ("barrel_paint", "container_paint"):
        paint = np.array([0.55, 0.10, 0.07]) if name == "barrel_paint" else np.array([0.12, 0.32, 0.22])
        # Ribs: around the barrel (v bands) / along the container's sides (u bands).
        ribs = np.sin(2 * np.pi * (3 * vv if name == "barrel_paint" else 12 * uu)) ** 8
        # Chipped paint shows steel: a soft wear ramp (grunge modulates, it does not mask), the
        # paint a glossy enamel (its Cook-Torrance highlight and sky reflection stay visible),
        # dulled a little by the grain, the bare steel glossier still.
        wear = np.clip((grain + 0.3 * fine - 0.74) * 2.5, 0, 1) ** 1.5
        steel = np.array([0.55, 0.55, 0.56])
        albedo = paint * (0.85 + 0.2 * grain[..., None]) * (1 - wear[..., None]) + steel * wear[..., None]
        spec = 0.05 * (1 - wear[..., None]) + np.array([0.56, 0.57, 0.58]) * wear[..., None]
        gloss = 0.68 + 0.15 * wear - 0.12 * grain - 0.05 * fine
        return albedo, spec, gloss, ribs * 3.0 + fine * 0.3
    if name == "rock":
        albedo = np.array([0.40, 0.38, 0.35]) * (0.6 + 0.6 * grain[..., None]) * (0.9 + 0.2 * fine[..., None])
        return albedo, np.full((n, n, 3), 0.035), 0.15 + 0.1 * fine, grain * 10.0 + fine * 1.5
    if name == "gun_metal":
        brushed = tile_noise(rng, n, 128, 4)
        albedo = np.array([0.08, 0.085, 0.09]) * (0.8 + 0.4 * brushed[..., None])
        spec = np.array([0.45, 0.46, 0.48]) * (0.9 + 0.1 * brushed[..., None])
        return albedo, spec, 0.8 - 0.15 * brushed, brushed * 0.4
    raise KeyError(name)


def material_images(n: int = SIZE, seed: int = 7) -> dict[str, np.ndarray]:
    """uint8 base levels: albedo (L, n, n, 4), specular (L, n, n, 4), normal (L, n, n, 3) as 0..1 floats."""
    rng = np.random.default_rng(seed)
    alb, spc, nrm = [], [], []
    for name in MATERIALS:
        albedo, spec, gloss, height = _material(name, rng, n)
        alb.append(np.concatenate([np.clip(albedo, 0, 1), np.ones((n, n, 1))], -1))
        spc.append(np.concatenate([np.clip(spec, 0, 1), np.clip(gloss, 0, 1)[..., None]], -1))
        nrm.append(normals_from_height(height, 1.0))
    return {"albedo": np.stack(alb), "specular": np.stack(spc), "normal": np.stack(nrm)}


TERRAIN_DETAIL = ("sand", "grass", "rock")   # the terrain's detail normal layers, by its material weights
# The detail albedo layers (main.wgsl picks them by material weight, waterline and forest density).
TERRAIN_ALBEDO = ("sand", "wet_sand", "grass", "forest_floor", "rock")


def _terrain_detail_heights(n: int, seed: int) -> dict[str, np.ndarray]:
    """The detail height fields (texel units) the normals and the albedo both come from, so
    ripple troughs, grass clumps and rock cracks shade and colour in the same places."""
    rng = np.random.default_rng(seed)
    u = np.arange(n) / n
    uu, vv = np.meshgrid(u, u)
    warp = tile_fbm(rng, n, 4, 3)
    ripples = np.sin(2 * np.pi * (9 * vv + 2 * uu + 1.5 * warp)) * 0.5 + 0.5
    grain = tile_noise(rng, n, 128)
    sand = ripples ** 2 * 2.5 + grain * 1.2
    clumps = tile_fbm(rng, n, 32, 3)
    grass = clumps * 4.0 + tile_noise(rng, n, 128) * 2.0
    cracks = 1.0 - np.abs(tile_fbm(rng, n, 8, 4) * 2 - 1) ** 0.5
    rock = tile_fbm(rng, n, 4, 5) * 14.0 - cracks * 5.0
    return {"sand": sand, "grass": grass, "rock": rock, "ripples": ripples, "grain": grain,
            "clumps": clumps, "cracks": cracks}


def terrain_detail_normals(n: int = 256, seed: int = 5) -> np.ndarray:
    """(3, n, n, 3) tiling tangent-space unit normals for the terrain's detail (main.wgsl): sand
    wind ripples over grain, grass tufts, rock cracks and lumps. Heights in texel units."""
    h = _terrain_detail_heights(n, seed)
    return np.stack([normals_from_height(h[k], 1.0) for k in TERRAIN_DETAIL])


def terrain_detail_albedo(n: int = 256, seed: int = 5) -> np.ndarray:
    """(5, n, n, 3) tiling albedo modulation in 0..1 (0.5 = x1, the shader doubles it), one layer
    per TERRAIN_ALBEDO, each scaled to a mean of exactly 0.5 per channel so fading the detail out
    with distance leaves the base colour as it was (no shift in hue or brightness)."""
    h = _terrain_detail_heights(n, seed)
    rng = np.random.default_rng(seed + 101)
    one = np.ones((n, n, 1))

    def tint(mask, rgb):        # a factor that is `rgb` where mask is 1, 1 where it is 0
        return 1.0 + mask[..., None] * (np.asarray(rgb) - 1.0)

    fine = tile_noise(rng, n, 128)
    speck = tile_noise(rng, n, 256)
    # Sand: ripple troughs a shade darker, dark mineral grains and pale shell grit.
    dark = np.clip((speck - 0.72) * 6, 0, 1)
    shell = np.clip((tile_noise(rng, n, 192) - 0.8) * 8, 0, 1)
    sand = (one * (0.9 + 0.2 * h["ripples"][..., None]) * (0.9 + 0.2 * h["grain"][..., None])
            * tint(dark, (0.55, 0.5, 0.45)) * tint(shell, (1.25, 1.22, 1.15)))
    # Wet sand: smoothed by the swash, darker blotches where water stands, a little grit.
    pools = tile_fbm(rng, n, 6, 3)
    wet = one * (0.85 + 0.3 * pools[..., None]) * (0.95 + 0.1 * fine[..., None]) * tint(dark, (0.7, 0.68, 0.65))
    # Grass: blades stretched both ways, dry straw patches, dark soil between the clumps.
    blades = 0.5 * (tile_noise(rng, n, 128, 32) + tile_noise(rng, n, 32, 128))
    dry = np.clip((tile_fbm(rng, n, 6, 3) - 0.55) * 5, 0, 1)
    soil = np.clip((0.42 - h["clumps"]) * 6, 0, 1)
    grass = (one * (0.75 + 0.5 * blades[..., None]) * tint(dry, (1.35, 1.2, 0.65))
             * tint(soil, (0.6, 0.5, 0.42)))
    # Forest floor: leaf litter (patches of browns and ochres), dark gaps, moss.
    leaf = tile_noise(rng, n, 40)
    palette = np.array([(1.25, 1.1, 0.85), (0.8, 0.7, 0.6), (1.15, 0.9, 0.55), (0.95, 0.85, 0.75), (1.3, 1.25, 1.0)])
    litter = palette[np.minimum((leaf * 5).astype(int), 4)]
    gaps = np.clip((0.3 - tile_noise(rng, n, 64)) * 5, 0, 1)
    moss = np.clip((tile_fbm(rng, n, 5, 3) - 0.6) * 5, 0, 1)
    forest = litter * tint(gaps, (0.45, 0.42, 0.4)) * tint(moss, (0.75, 1.35, 0.6)) * (0.9 + 0.2 * fine[..., None])
    # Rock: pale lichen crusts, dark cracks, mineral speckle.
    lichen = np.clip((tile_noise(rng, n, 24) - 0.7) * 5, 0, 1) * np.clip((fine - 0.3) * 3, 0, 1)
    rock = (one * (0.85 + 0.3 * speck[..., None]) * tint(np.clip(h["cracks"] * 1.6 - 0.6, 0, 1), (0.55, 0.55, 0.55))
            * tint(lichen, (1.45, 1.42, 1.15)))
    layers = np.stack([sand, wet, grass, forest, rock])
    layers = layers / layers.mean(axis=(1, 2), keepdims=True)      # mean factor exactly 1
    return np.clip(layers * 0.5, 0.0, 1.0)


@lru_cache(maxsize=1)
def build_terrain_detail() -> "EncodedTexture":
    """The terrain's detail normals, mipped and BC5-encoded once per process (rg8 where decoded)."""
    chain = [encode_normal(lvl) for lvl in mip_chain(terrain_detail_normals(), normal=True)]
    return _encode_levels(chain, "bc5")


@lru_cache(maxsize=1)
def build_terrain_detail_albedo() -> "EncodedTexture":
    """The terrain's detail albedo, mipped and BC1-encoded (linear, not sRGB: it is a factor)."""
    a = terrain_detail_albedo()
    return _encode_levels(mip_chain(np.concatenate([a, np.ones(a.shape[:-1] + (1,))], -1)), "bc1l")


def sprite_image(n: int = SPRITE_SIZE, seed: int = 11) -> np.ndarray:
    """A soft smoke puff: rgb a little darker toward the bottom, alpha a noisy round falloff."""
    rng = np.random.default_rng(seed)
    u = (np.arange(n) + 0.5) / n * 2 - 1
    x, y = np.meshgrid(u, u)
    r = np.sqrt(x * x + y * y)
    lumpy = tile_fbm(rng, n, 4, 3)
    a = np.clip(1 - r * (0.85 + 0.4 * lumpy), 0, 1) ** 1.5
    shade = 0.75 + 0.25 * (-y) * 0.5 + 0.2 * lumpy
    return np.stack([shade, shade, shade, a], -1)[None]


# ---------------------------------------------------------------- mipmaps

def mip_chain(img: np.ndarray, normal: bool = False, min_size: int = 4) -> list[np.ndarray]:
    """Box-filtered levels (L, n, n, C) down to min_size; normals renormalised per level."""
    levels = [img]
    while levels[-1].shape[1] > min_size:
        a = levels[-1]
        b = 0.25 * (a[:, 0::2, 0::2] + a[:, 1::2, 0::2] + a[:, 0::2, 1::2] + a[:, 1::2, 1::2])
        if normal:
            b = b / np.maximum(np.linalg.norm(b, axis=-1, keepdims=True), 1e-8)
        levels.append(b)
    return levels


def to_unorm8(a: np.ndarray) -> np.ndarray:
    return np.clip(np.rint(a * 255.0), 0, 255).astype(np.uint8)


def encode_normal(n: np.ndarray) -> np.ndarray:
    """Unit normals -> rgba8 with x, y in R, G (0..1 = -1..1); B, A unused (BC5 keeps R, G)."""
    xy = to_unorm8(n[..., :2] * 0.5 + 0.5)
    return np.concatenate([xy, np.zeros(xy.shape[:-1] + (1,), np.uint8),
                           np.full(xy.shape[:-1] + (1,), 255, np.uint8)], -1)


def reconstruct_normal(xy: np.ndarray) -> np.ndarray:
    """BC5's two channels (0..1) back to a unit normal: z = sqrt(saturate(1 - x^2 - y^2))."""
    x, y = xy[..., 0] * 2 - 1, xy[..., 1] * 2 - 1
    z = np.sqrt(np.clip(1 - x * x - y * y, 0, 1))
    n = np.stack([x, y, z], -1)
    return n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-8)


# ---------------------------------------------------------------- BC encode (ispc-texcomp) / decode (numpy)

def encode(rgba: np.ndarray, kind: str) -> bytes:
    """One (h, w, 4) uint8 image (h, w multiples of 4) -> BC blocks, row-major by block."""
    import ispc_texcomp

    h, w = rgba.shape[:2]
    texels = rgba[..., :2] if kind == "bc5" else rgba     # ISPC's BC5 reads an rg8 surface
    c = texels.shape[2]
    surface = ispc_texcomp.RGBASurface(np.ascontiguousarray(texels).tobytes(), w, h, w * c)
    fn = {"bc1": ispc_texcomp.compress_blocks_bc1, "bc1l": ispc_texcomp.compress_blocks_bc1, "bc3": ispc_texcomp.compress_blocks_bc3,
          "bc5": ispc_texcomp.compress_blocks_bc5}[kind]
    # The binding's output buffer is sized for 1 byte per texel: keep the blocks that were written.
    return bytes(fn(surface))[: (h // 4) * (w // 4) * BLOCK_BYTES[kind]]


def _expand565(c: np.ndarray) -> np.ndarray:
    r, g, b = (c >> 11) & 31, (c >> 5) & 63, c & 31
    return np.stack([r * 255.0 / 31, g * 255.0 / 63, b * 255.0 / 31], -1)


def _color_blocks(blocks: np.ndarray, four_colour_only: bool) -> np.ndarray:
    """(N, 8) uint8 BC1 colour blocks -> (N, 16, 4) float 0..255 texels."""
    c0 = blocks[:, 0].astype(np.uint32) | (blocks[:, 1].astype(np.uint32) << 8)
    c1 = blocks[:, 2].astype(np.uint32) | (blocks[:, 3].astype(np.uint32) << 8)
    bits = blocks[:, 4:8].copy().view("<u4")[:, 0]
    e0, e1 = _expand565(c0), _expand565(c1)
    four = (c0 > c1) | four_colour_only
    pal = np.empty((len(blocks), 4, 4))
    pal[:, 0, :3], pal[:, 1, :3] = e0, e1
    pal[:, :, 3] = 255.0
    pal[:, 2, :3] = np.where(four[:, None], (2 * e0 + e1) / 3, (e0 + e1) / 2)
    pal[:, 3, :3] = np.where(four[:, None], (e0 + 2 * e1) / 3, 0.0)
    pal[:, 3, 3] = np.where(four, 255.0, 0.0)        # 3-colour mode: index 3 is transparent black
    idx = (bits[:, None] >> (2 * np.arange(16, dtype=np.uint32))) & 3
    return np.take_along_axis(pal, idx[..., None].astype(np.int64).repeat(4, -1), 1)


def _alpha_blocks(blocks: np.ndarray) -> np.ndarray:
    """(N, 8) uint8 BC3/BC4-style alpha blocks -> (N, 16) float 0..255."""
    a0, a1 = blocks[:, 0].astype(np.float64), blocks[:, 1].astype(np.float64)
    bits = np.zeros(len(blocks), np.uint64)
    for k in range(6):                                # 48 index bits, little endian
        bits |= blocks[:, 2 + k].astype(np.uint64) << np.uint64(8 * k)
    six = a0 > a1
    pal = np.empty((len(blocks), 8))
    pal[:, 0], pal[:, 1] = a0, a1
    for i in range(1, 7):
        pal[:, 1 + i] = np.where(six, ((7 - i) * a0 + i * a1) / 7, 0)
    for i in range(1, 5):
        pal[:, 1 + i] = np.where(six, pal[:, 1 + i], ((5 - i) * a0 + i * a1) / 5)
    pal[:, 6] = np.where(six, pal[:, 6], 0.0)
    pal[:, 7] = np.where(six, pal[:, 7], 255.0)
    idx = (bits[:, None] >> (np.uint64(3) * np.arange(16, dtype=np.uint64))) & np.uint64(7)
    return np.take_along_axis(pal, idx.astype(np.int64), 1)


def _unblock(texels: np.ndarray, h: int, w: int) -> np.ndarray:
    c = texels.shape[-1]
    return texels.reshape(h // 4, w // 4, 4, 4, c).transpose(0, 2, 1, 3, 4).reshape(h, w, c)


def decode(data: bytes, kind: str, h: int, w: int) -> np.ndarray:
    """BC blocks -> (h, w, C) uint8: bc1/bc3 rgba, bc5 rg."""
    b = np.frombuffer(data, np.uint8).reshape(-1, BLOCK_BYTES[kind])
    if kind in ("bc1", "bc1l"):
        out = _color_blocks(b, False)
    elif kind == "bc3":
        out = _color_blocks(b[:, 8:], True)
        out[..., 3] = _alpha_blocks(b[:, :8])
    else:
        out = np.stack([_alpha_blocks(b[:, :8]), _alpha_blocks(b[:, 8:])], -1)
    return np.clip(np.rint(_unblock(out, h, w)), 0, 255).astype(np.uint8)


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return float("inf") if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)


# ---------------------------------------------------------------- the encoded set

@dataclass
class EncodedTexture:
    kind: str                       # bc1 / bc3 / bc5
    size: int
    layers: int
    levels: list                    # per mip level: list over layers of BC bytes
    sources: list                   # per mip level: (L, s, s, 4) uint8 that was encoded

    @property
    def bc_bytes(self) -> int:
        return sum(len(b) for lvl in self.levels for b in lvl)

    @property
    def raw_bytes(self) -> int:
        """What the decoded upload takes (rgba8, rg8 for normals)."""
        return sum(s.shape[0] * s.shape[1] * s.shape[2] * RAW_CHANNELS[self.kind] for s in self.sources)

    def decoded(self, level: int) -> np.ndarray:
        s = self.sources[level].shape[1]
        return np.stack([decode(b, self.kind, s, s) for b in self.levels[level]])


@dataclass
class TextureSet:
    textures: dict = field(default_factory=dict)   # albedo, specular, normal, sprite -> EncodedTexture
    encode_ms: float = 0.0
    generate_ms: float = 0.0

    def memory(self) -> dict:
        bc = sum(t.bc_bytes for t in self.textures.values())
        raw = sum(t.raw_bytes for t in self.textures.values())
        return {"bc_bytes": bc, "rgba8_bytes": raw, "saved_bytes": raw - bc, "ratio": raw / max(bc, 1)}


def _encode_levels(chain: list, kind: str) -> EncodedTexture:
    levels, sources = [], []
    for lvl in chain:
        u8 = lvl if lvl.dtype == np.uint8 else to_unorm8(lvl)
        sources.append(u8)
        levels.append([encode(layer, kind) for layer in u8])
    return EncodedTexture(kind, chain[0].shape[1], chain[0].shape[0], levels, sources)


@lru_cache(maxsize=2)
def build_textures(size: int = SIZE, seed: int = 7) -> TextureSet:
    """Generate, mip and encode every object texture once per process (start-up cost, timed)."""
    t0 = time.perf_counter()
    imgs = material_images(size, seed)
    chains = {"albedo": mip_chain(imgs["albedo"]), "specular": mip_chain(imgs["specular"]),
              "normal": [encode_normal(n) for n in mip_chain(imgs["normal"], normal=True)],
              "sprite": mip_chain(sprite_image())}
    t1 = time.perf_counter()
    kinds = {"albedo": "bc1", "specular": "bc3", "normal": "bc5", "sprite": "bc3"}
    out = TextureSet({k: _encode_levels(chains[k], kinds[k]) for k in chains})
    out.generate_ms, out.encode_ms = (t1 - t0) * 1e3, (time.perf_counter() - t1) * 1e3
    return out


def add_albedo_layers(tex: EncodedTexture, images: list[np.ndarray]) -> EncodedTexture:
    """The albedo array with more layers after the materials' own: (h, w, 3 or 4) uint8 sRGB
    images (glTF base-colour textures), resized to the array's size, mipped and BC1-encoded like
    the procedural layers. The objects shader picks them by the vertex material's albedo slot."""
    from PIL import Image

    if not images:
        return tex
    base = np.stack([np.asarray(Image.fromarray(np.ascontiguousarray(im[..., :3])).convert("RGB")
                                .resize((tex.size, tex.size), Image.Resampling.LANCZOS), np.float64) / 255.0
                     for im in images])
    base = np.concatenate([base, np.ones(base.shape[:-1] + (1,))], -1)
    extra = _encode_levels(mip_chain(base), tex.kind)
    return EncodedTexture(tex.kind, tex.size, tex.layers + extra.layers,
                          [a + b for a, b in zip(tex.levels, extra.levels)],
                          [np.concatenate([a, b]) for a, b in zip(tex.sources, extra.sources)])


def upload(device, tex: EncodedTexture, use_bc: bool, label: str):
    """A 2D-array texture with all mip levels: BC blocks as they are, or decoded rgba8 / rg8."""
    import wgpu

    fmt = BC_FORMAT[tex.kind] if use_bc else RAW_FORMAT[tex.kind]
    t = device.create_texture(label=label, size=(tex.size, tex.size, tex.layers), format=fmt,
                              mip_level_count=len(tex.levels), dimension="2d",
                              usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
    for level, blocks in enumerate(tex.levels):
        s = tex.sources[level].shape[1]
        for layer, data in enumerate(blocks):
            if use_bc:
                payload, bpr, rows = data, (s // 4) * BLOCK_BYTES[tex.kind], s // 4
            else:
                img = decode(data, tex.kind, s, s)
                payload, bpr, rows = img.tobytes(), s * img.shape[2], s
            device.queue.write_texture({"texture": t, "mip_level": level, "origin": (0, 0, layer)}, payload,
                                       {"offset": 0, "bytes_per_row": bpr, "rows_per_image": rows}, (s, s, 1))
    return t
