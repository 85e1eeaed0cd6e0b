"""The atmosphere: Nishita single scattering of Rayleigh + Mie light in a spherical shell (numpy).

One model gives everything the frame's lighting needs (docs/sky.md#sky):
- the sky's in-scattered radiance for any view direction, stored *without* the phase functions
  in a small LUT (Mie and Rayleigh separately, for the sun and for the moon) so the sky shader
  applies the phases per pixel and keeps the sun's halo sharp;
- the sunlight (and moonlight) reaching a given height: the light times the transmittance along
  its path, so the sun reddens and dies at the horizon, and the earth's shadow brings the night;
- the sky's ambient (its irradiance on an upward surface) integrated from the same radiance;
- the fog colour, which the fog pass reads from the same LUT at the horizon (aerial perspective);
- an approximate multiple scattering (isotropic, all orders, `_ms_table`) folded into the
  Rayleigh block, so every reader of the LUT or of `sky_radiance` gets it.

Choices (the reference leaves them open or gives CryEngine's editor units):
- Geometry and scale heights are CryEngine's: earth radius 6368 km, atmosphere 100 km, Rayleigh
  7.994 km, Mie 1.2 km. Scattering coefficients are the physical sea-level values of Bruneton &
  Neyret 2008 (Rayleigh 5.8, 13.5, 33.1 per 1e6 m at 680/550/440 nm: the same lambda^-4 law as
  CryEngine's 4 pi Kr / lambda^4; Mie 21e-6 per m, extinction = scattering / 0.9).
- Phase functions are normalised (integral over the sphere = 1): Rayleigh 3/(16 pi)(1 + c^2),
  Mie Cornette-Shanks with g = 0.76 (CryEngine's -0.99 with a negated cosine is the same form;
  0.76 gives the broad aureole of a hazy tropical sky, the disc is drawn separately).
- Units: light values are E/pi (what the main pass multiplies by albedo), so the sun above the
  atmosphere is SUN_INTENSITY and the in-scattered radiance is pi * SUN_INTENSITY * integral.
- Night: the tone map has a fixed exposure until eye adaptation exists, so moonlight (the sun's
  light times the lunar albedo times the lit fraction) is scaled by NIGHT_GAIN, a stand-in for
  the eye's adaptation, and shifted toward blue (the Purkinje shift of scotopic vision).
  The moon's disc itself keeps its physical radiance (albedo x sunlight), which is why it shows
  pale in the daytime sky as it does in reality.
- The moon's position: its ecliptic longitude runs ahead of the sun's by the lunar age
  (synodic month 29.53 days, a new moon on day NEW_MOON_DAY of an arbitrary year; the 5 degree
  tilt of its orbit is ignored); right ascension and declination from the ecliptic, hour angle
  from local sidereal time. The stars turn with the same sidereal time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

R_GROUND = 6368e3
R_TOP = R_GROUND + 100e3
H_RAYLEIGH = 7994.0
H_MIE = 1200.0
BETA_RAYLEIGH = np.array([5.8e-6, 13.5e-6, 33.1e-6])   # per metre at sea level (R, G, B)
BETA_MIE = 21e-6
BETA_MIE_EXT = BETA_MIE / 0.9
# The haze's forward peak (delta-M scaling): the part f of Mie scattering that turns light by a
# few degrees only goes on as if unscattered, so the scattered light's paths (the view ray, the
# light's path to each sample, the multiple scattering) see the Mie extinction less f sigma_s;
# the sun's own disc and the ground's sunlight keep the full extinction. Without it the low,
# hazy air darkened the sky's last 3 degrees into a grey band (0 degrees 22 % under 3 degrees at
# noon; now 12 %). f = 0.3, about half delta-M's g^2 = 0.58: the full value whitened the horizon
# until the open sea's reflection fell to blue/red 1.32 (#21 wants 1.4).
MIE_FORWARD = 0.3
BETA_MIE_DIFFUSE = BETA_MIE_EXT - MIE_FORWARD * BETA_MIE
# Ozone absorbs (no scattering) in the Chappuis band: without it the twilight zenith turns grey-
# yellow instead of blue (Hulburt 1953). Values and the tent profile (peak 25 km, half-width
# 15 km) after Hillaire 2020.
BETA_OZONE = np.array([0.650e-6, 1.881e-6, 0.085e-6])
MIE_G = 0.76
SUN_INTENSITY = 6.0            # sunlight above the atmosphere, E/pi in atoll's HDR units
SUN_RADIUS = math.radians(0.2665)
MOON_RADIUS = math.radians(0.259)
MOON_ALBEDO = 0.12
NIGHT_GAIN = 1.2e3             # moonlight's stand-in for eye adaptation (see the docstring)
SCOTOPIC_TINT = np.array([0.80, 0.92, 1.25])
SYNODIC_MONTH = 29.530589
NEW_MOON_DAY = 158.0
OBLIQUITY = math.radians(23.44)

# The sky LUT: azimuth (world, atan2(y, x)) across, elevation down with v = sqrt(el / 90 deg) so
# the horizon, where the sky changes fastest, gets the most rows. Four blocks stacked vertically:
# sun Rayleigh, sun Mie, moon Rayleigh, moon Mie (rgb; alpha unused).
LUT_WIDTH = 64
LUT_HEIGHT = 32
LUT_BLOCKS = 4

HIGH_CLOUD_HEIGHT = 6000.0
LOW_CLOUD_HEIGHT = 1200.0     # the cumulus base (condensation level over a tropical sea)


# -- phase functions (normalised: their integral over the sphere is 1) ---------------------------

def phase_rayleigh(c):
    c = np.asarray(c, dtype=np.float64)
    return 3.0 / (16.0 * math.pi) * (1.0 + c * c)


def phase_mie(c, g: float = MIE_G):
    c = np.asarray(c, dtype=np.float64)
    g2 = g * g
    return 3.0 / (8.0 * math.pi) * (1 - g2) * (1 + c * c) / ((2 + g2) * (1 + g2 - 2 * g * c) ** 1.5)


# -- geometry and optical depth ------------------------------------------------------------------

def _to_top(r, mu):
    """Distance from radius r along a ray of cosine mu (to the zenith) to the atmosphere's top."""
    return -r * mu + np.sqrt(np.maximum(r * r * (mu * mu - 1) + R_TOP * R_TOP, 0.0))


def _hits_ground(r, mu):
    return (mu < 0) & (r * r * (mu * mu - 1) + R_GROUND * R_GROUND >= 0)


def _densities(h):
    h = np.maximum(h, 0.0)
    return np.exp(-h / H_RAYLEIGH), np.exp(-h / H_MIE), np.maximum(1 - np.abs(h - 25e3) / 15e3, 0.0)


def optical_depth_to_top(r, mu, samples: int = 24, mie_ext: float = BETA_MIE_EXT) -> np.ndarray:
    """Optical depth (..., 3) from radius r toward cosine mu to space; inf where the earth blocks."""
    r = np.asarray(r, dtype=np.float64)
    mu = np.asarray(mu, dtype=np.float64)
    length = _to_top(r, mu)
    # Quadratic spacing: dense near the start, where the air is thickest.
    s = (np.linspace(0.0, 1.0, samples) ** 2)
    t = length[..., None] * s
    h = np.sqrt(r[..., None] ** 2 + t * t + 2 * r[..., None] * t * mu[..., None]) - R_GROUND
    rho_r, rho_m, rho_o = _densities(h)
    dr = np.trapezoid(rho_r, t, axis=-1)
    dm = np.trapezoid(rho_m, t, axis=-1)
    do = np.trapezoid(rho_o, t, axis=-1)
    tau = dr[..., None] * BETA_RAYLEIGH + dm[..., None] * mie_ext + do[..., None] * BETA_OZONE
    return np.where(_hits_ground(r, mu)[..., None], np.inf, tau)


def transmittance(light_dir, height: float = 0.0) -> np.ndarray:
    """Fraction (3,) of the light from direction `light_dir` that reaches `height` metres."""
    d = np.asarray(light_dir, dtype=np.float64)
    d = d / np.linalg.norm(d)
    tau = optical_depth_to_top(np.array(R_GROUND + height), np.array(d[2]), samples=64)
    return np.exp(-tau)


def inscatter(dirs, light_dir, height: float = 2.0, samples: int = 40, light_samples: int = 12):
    """Single-scattered radiance per unit light along view directions, without the phases.

    Returns (rayleigh, mie), each (..., 3): multiply by the light's E/pi * pi, and by the phase
    function of the angle between view and light, to get radiance. Directions below the horizon
    are taken at the horizon (the LUT's sky meets the sea there)."""
    d = np.asarray(dirs, dtype=np.float64)
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    mu = np.maximum(d[..., 2], 0.0)
    sd = np.asarray(light_dir, dtype=np.float64)
    sd = sd / np.linalg.norm(sd)
    r0 = R_GROUND + height
    length = _to_top(np.full(mu.shape, r0), mu)
    s = (np.linspace(0.0, 1.0, samples) ** 2)
    t = length[..., None] * s                                     # (..., N)
    # Sample point p = (0, 0, r0) + t * d' with d' = d lifted to the horizon where below.
    dz = mu[..., None]
    dxy = np.sqrt(np.maximum(1 - mu * mu, 0.0))[..., None]
    h_xy = np.linalg.norm(d[..., :2], axis=-1, keepdims=True)
    ux = np.where(h_xy > 1e-9, d[..., :1] / np.maximum(h_xy, 1e-12), 1.0)
    uy = np.where(h_xy > 1e-9, d[..., 1:2] / np.maximum(h_xy, 1e-12), 0.0)
    px, py, pz = t * dxy * ux, t * dxy * uy, r0 + t * dz
    r = np.sqrt(px * px + py * py + pz * pz)
    rho_r, rho_m, rho_o = _densities(r - R_GROUND)
    # Optical depth eye -> sample (cumulative trapezoid along the view ray).
    seg = np.diff(t, axis=-1)

    def cum(rho):
        return np.concatenate([np.zeros_like(t[..., :1]), np.cumsum(0.5 * (rho[..., 1:] + rho[..., :-1]) * seg, -1)], -1)

    tau_view = cum(rho_r)[..., None] * BETA_RAYLEIGH + cum(rho_m)[..., None] * BETA_MIE_DIFFUSE + cum(rho_o)[..., None] * BETA_OZONE
    mu_light = (px * sd[0] + py * sd[1] + pz * sd[2]) / r
    tau_light = optical_depth_to_top(r, mu_light, light_samples, BETA_MIE_DIFFUSE)
    trans = np.exp(-(tau_view + tau_light))                      # (..., N, 3)
    ray = np.trapezoid(rho_r[..., None] * trans, t[..., None], axis=-2) * BETA_RAYLEIGH
    mie = np.trapezoid(rho_m[..., None] * trans, t[..., None], axis=-2) * BETA_MIE
    # Multiple scattering (isotropic, docs/sky.md#multiple-scattering): each sample also scatters
    # the light that the air around it has already scattered once, sigma_s T_light F(h) / (4 pi).
    # It joins the Rayleigh term divided by its phase, so every reader that applies phase_R (the
    # sky pass, the reflection, the fog, sky_radiance) gets it back isotropic.
    sigma_s = rho_r[..., None] * BETA_RAYLEIGH + rho_m[..., None] * (BETA_MIE * (1 - MIE_FORWARD))
    ms = np.trapezoid(sigma_s * trans * _ms_factor(r - R_GROUND), t[..., None], axis=-2) / (4 * math.pi)
    return ray + ms / phase_rayleigh(d @ sd)[..., None], mie


MS_HEIGHTS = np.linspace(0.0, 30e3, 31)   # above ~30 km the air scatters too little to matter


@lru_cache(maxsize=1)
def _ms_table() -> np.ndarray:
    """F(h) (len(MS_HEIGHTS), 3): how much once-scattered light a point at height h bathes in, per
    unit of the light reaching it, with every higher order summed (Hillaire 2020's f_ms idea):
    a = the mean over the sphere of directions of the fraction of light sent that way that the air
    scatters before it leaves (integral of sigma_s T along the ray; to the ground, which adds
    nothing, or to space), which for light scattered isotropically at the point is what returns
    to it once scattered; orders 2, 3, ... form the series a + a^2 + ... = a / (1 - a). Local
    sunlight stands in for the sunlight along those rays (the approximation)."""
    mu = (np.arange(64) + 0.5) / 32 - 1.0                         # uniform in cos: equal solid angles
    r = (R_GROUND + MS_HEIGHTS)[:, None] * np.ones_like(mu)[None]
    m = np.broadcast_to(mu, r.shape)
    disc = r * r * (m * m - 1) + R_GROUND * R_GROUND
    ground = (m < 0) & (disc >= 0)
    length = np.where(ground, -r * m - np.sqrt(np.maximum(disc, 0.0)), _to_top(r, m))
    t = length[..., None] * (np.linspace(0.0, 1.0, 48) ** 2)
    h = np.sqrt(r[..., None] ** 2 + t * t + 2 * r[..., None] * t * m[..., None]) - R_GROUND
    rho_r, rho_m, rho_o = _densities(h)
    sig_t = rho_r[..., None] * BETA_RAYLEIGH + rho_m[..., None] * BETA_MIE_DIFFUSE + rho_o[..., None] * BETA_OZONE
    sig_s = rho_r[..., None] * BETA_RAYLEIGH + rho_m[..., None] * (BETA_MIE * (1 - MIE_FORWARD))
    seg = np.diff(t, axis=-1)[..., None]
    tau = np.concatenate([np.zeros_like(sig_t[..., :1, :]), np.cumsum(0.5 * (sig_t[..., 1:, :] + sig_t[..., :-1, :]) * seg, -2)], -2)
    a = np.trapezoid(sig_s * np.exp(-tau), t[..., None], axis=-2).mean(1)   # (heights, 3)
    return a / (1.0 - a)


def _ms_factor(h) -> np.ndarray:
    """F at heights h (...) -> (..., 3), interpolated in the table, held beyond its top."""
    f = _ms_table()
    h = np.asarray(h, dtype=np.float64)
    return np.stack([np.interp(h, MS_HEIGHTS, f[:, k]) for k in range(3)], -1)


# -- the sun, the moon and the stars -----------------------------------------------------------

def _horizontal(decl: float, hour_angle: float, lat: float) -> np.ndarray:
    """(east, north, up) unit vector of a body at declination / hour angle seen from latitude."""
    east = -math.cos(decl) * math.sin(hour_angle)
    north = math.sin(decl) * math.cos(lat) - math.cos(decl) * math.cos(hour_angle) * math.sin(lat)
    up = math.sin(decl) * math.sin(lat) + math.cos(decl) * math.cos(hour_angle) * math.cos(lat)
    v = np.array([east, north, up])
    return v / np.linalg.norm(v)


def _sun_longitude(day: float) -> float:
    # Matches the sun's declination formula in scene/sun.py: -23.44 cos(2 pi (d + 10) / 365).
    return 2 * math.pi * (day + 10) / 365 - math.pi / 2


def _right_ascension(lon: float) -> float:
    return math.atan2(math.cos(OBLIQUITY) * math.sin(lon), math.cos(lon))


def lunar_age_days(hours: float, day: int) -> float:
    return (day + hours / 24.0 - NEW_MOON_DAY) % SYNODIC_MONTH


def _sidereal(hours: float, day: int) -> float:
    """Local sidereal time (radians): the sun's hour angle plus its right ascension."""
    return math.radians(15.0 * (hours - 12.0)) + _right_ascension(_sun_longitude(day + hours / 24.0))


def moon_position(hours: float, latitude_deg: float, day: int) -> tuple[np.ndarray, float]:
    """(unit vector toward the moon, lit fraction of its disc 0..1)."""
    elong = 2 * math.pi * lunar_age_days(hours, day) / SYNODIC_MONTH
    lon = _sun_longitude(day + hours / 24.0) + elong
    decl = math.asin(math.sin(OBLIQUITY) * math.sin(lon))
    ha = _sidereal(hours, day) - _right_ascension(lon)
    return _horizontal(decl, ha, math.radians(latitude_deg)), 0.5 * (1 - math.cos(elong))


def star_rotation(hours: float, latitude_deg: float, day: int) -> np.ndarray:
    """3x3 matrix taking a celestial unit vector (RA/declination frame) to world (E, N, up)."""
    lst, lat = _sidereal(hours, day), math.radians(latitude_deg)
    cols = [_horizontal(0.0, lst, lat), _horizontal(0.0, lst - math.pi / 2, lat), _horizontal(math.pi / 2, 0.0, lat)]
    return np.stack(cols, axis=1)


# -- the state of the sky for one time of day ---------------------------------------------------

def lut_directions(width: int = LUT_WIDTH, height: int = LUT_HEIGHT) -> np.ndarray:
    """World directions (height, width, 3) at the LUT's texel centres."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    az = 2 * math.pi * u
    el = 0.5 * math.pi * v * v
    ce = np.cos(el)[:, None]
    return np.stack([ce * np.cos(az)[None], ce * np.sin(az)[None], np.broadcast_to(np.sin(el)[:, None], (height, width))], -1)


@dataclass
class SkyState:
    sun_dir: np.ndarray
    moon_dir: np.ndarray
    moon_fraction: float
    sun_light: np.ndarray          # E/pi of the sun at sea level (rgb)
    moon_light: np.ndarray         # E/pi of the moon at sea level, with NIGHT_GAIN
    moon_disc: np.ndarray          # radiance of the full moon's surface at sea level (physical)
    lut: np.ndarray                # (4 * LUT_HEIGHT, LUT_WIDTH, 4) float32, light already applied
    ambient: np.ndarray            # the sky's irradiance / pi on an upward surface (rgb)
    zenith: np.ndarray             # radiance straight up
    horizon: np.ndarray            # radiance at the horizon, averaged over azimuth
    dome_power: float              # exponent of the zenith-horizon blend that fits 15 degrees
    dome_mie: float                # strength of the Mie glow of sky_dome, relative to sun_light
    stars: np.ndarray              # 3x3 celestial -> world

    def key_light(self, height: float) -> tuple[np.ndarray, np.ndarray]:
        """The light that shades clouds at `height`: the sun while it lights them, else the moon."""
        sun = SUN_INTENSITY * transmittance(self.sun_dir, height)
        if sun.max() > 1e-3 * SUN_INTENSITY or self.moon_dir[2] < 0:
            return self.sun_dir, sun
        return self.moon_dir, self.moon_light / np.maximum(transmittance(self.moon_dir), 1e-6) * transmittance(self.moon_dir, height)

    def sky_light(self, height: float) -> np.ndarray:
        """Ambient sky light at altitude: the sea-level ambient with the air below removed."""
        return self.ambient * math.exp(-height / (2 * H_RAYLEIGH)) + 0.0


def sky_radiance(state: SkyState, dirs, g: float = MIE_G) -> np.ndarray:
    """Radiance (..., 3) of the sky (no discs, no stars) from the LUT's own inscatter, exactly."""
    d = np.asarray(dirs, dtype=np.float64)
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    out = 0.0
    for light_dir, e in ((state.sun_dir, math.pi * SUN_INTENSITY), (state.moon_dir, math.pi * _moon_e(state.moon_fraction))):
        ray, mie = inscatter(d, light_dir)
        c = d @ light_dir
        out = out + e * (ray * phase_rayleigh(c)[..., None] + mie * phase_mie(c, g)[..., None])
    return out


def _moon_e(fraction: float) -> np.ndarray:
    return SUN_INTENSITY * MOON_ALBEDO * fraction * NIGHT_GAIN * (MOON_RADIUS ** 2) * SCOTOPIC_TINT


def _lut_radiance(lut: np.ndarray, dirs: np.ndarray, sun: np.ndarray, moon: np.ndarray,
                  isotropic_mie: bool = False) -> np.ndarray:
    """Phase-weighted radiance at the LUT's own texel directions (for the integrals below)."""
    h = LUT_HEIGHT
    out = 0.0
    for k, light in enumerate((sun, moon)):
        c = dirs @ light
        out = out + lut[2 * k * h:(2 * k + 1) * h, :, :3] * phase_rayleigh(c)[..., None]
        pm = np.full(c.shape, 1 / (4 * math.pi)) if isotropic_mie else phase_mie(c)
        out = out + lut[(2 * k + 1) * h:(2 * k + 2) * h, :, :3] * pm[..., None]
    return out


def twilight_gain(sun_dir) -> np.ndarray:
    """The eye's adaptation through twilight (#21 item 5), a stand-in like NIGHT_GAIN: the sun's
    sky light is raised from 1 at sunset to TWILIGHT_GAIN with the sun TWILIGHT_END_DEG down,
    log-linearly, so the blue hour reads as a deep blue sky, not a black one, and
    the stars (which fade with the sky's luminance) come out only as it darkens.
    A blue shift (TWILIGHT_TINT) grows with it (the blue of the blue hour).
    Past TWILIGHT_FADE_DEG the gain fades out by TWILIGHT_DARK_DEG: what single scattering lights then
    is the thin air 60-100 km up toward the sun, which the full gain would show as an orange
    band on the horizon long after dusk (NIGHT_GAIN, the moon's, was 8x too bright there)."""
    el = math.degrees(math.asin(float(np.clip(sun_dir[2], -1, 1))))
    f = float(np.clip(-el / TWILIGHT_END_DEG, 0.0, 1.0))
    x = float(np.clip((-el - TWILIGHT_FADE_DEG) / (TWILIGHT_DARK_DEG - TWILIGHT_FADE_DEG), 0.0, 1.0))
    return TWILIGHT_GAIN ** f * TWILIGHT_TINT ** f * (1.0 - x * x * (3.0 - 2.0 * x))


# The Purkinje shift twice over: the eye's, and the blue that multiple scattering adds to the
# twilight sky, which single scattering misses (its zenith at -5 degrees came out violet).
TWILIGHT_TINT = SCOTOPIC_TINT ** 2
TWILIGHT_GAIN = 50.0       # the most the sun's sky is raised (more lit the horizon band at -9 degrees like dusk)
TWILIGHT_END_DEG = 6.0     # reached at the end of civil twilight
TWILIGHT_FADE_DEG = 9.0    # then held, and faded out
TWILIGHT_DARK_DEG = 15.0   # by here


@lru_cache(maxsize=64)
def _state(hours: float, latitude_deg: float, day: int, sun_key: tuple) -> SkyState:
    sun_dir = np.array(sun_key)
    moon_dir, fraction = moon_position(hours, latitude_deg, day)
    dirs = lut_directions()
    blocks = []
    sun_e = math.pi * SUN_INTENSITY * twilight_gain(sun_dir)
    for light_dir, e in ((sun_dir, sun_e), (moon_dir, math.pi * _moon_e(fraction))):
        ray, mie = inscatter(dirs, light_dir)
        blocks += [ray * e, mie * e]
    lut = np.concatenate([np.concatenate([b, np.ones(b.shape[:-1] + (1,))], -1) for b in blocks], 0).astype(np.float32)

    sky = _lut_radiance(lut, dirs, sun_dir, moon_dir)
    # Irradiance on an upward surface: sum of L cos(theta) d(omega) over the LUT's texels, where
    # el = (pi / 2) v^2 gives d(el) = pi v dv.
    v = (np.arange(LUT_HEIGHT) + 0.5) / LUT_HEIGHT
    el = 0.5 * math.pi * v * v
    w = np.sin(el) * np.cos(el) * (math.pi * v / LUT_HEIGHT) * (2 * math.pi / LUT_WIDTH)
    sky_e = (sky * w[:, None, None]).sum((0, 1))

    sun_light = SUN_INTENSITY * transmittance(sun_dir) * _disc_visible(sun_dir, SUN_RADIUS)
    moon_t = transmittance(moon_dir) * _disc_visible(moon_dir, MOON_RADIUS)
    moon_light = _moon_e(fraction) * moon_t
    moon_disc = SUN_INTENSITY * MOON_ALBEDO * transmittance(moon_dir) * _disc_visible(moon_dir, MOON_RADIUS)
    # The moon is too dim to be a separate light in the main pass: its direct light joins the
    # ambient on an upward surface (cosine-weighted), so moonlit nights still read.
    ambient = sky_e / math.pi + moon_light * max(moon_dir[2], 0.0)

    # sky_dome (shaders/sky_color.wgsl) redraws the sky from a few numbers for reflections:
    # zenith and horizon colours (azimuth means, Mie taken as isotropic), the exponent of their
    # blend that matches 15 degrees up, and the Mie aureole's strength relative to sunlight.
    base = _lut_radiance(lut, dirs, sun_dir, moon_dir, isotropic_mie=True)
    zenith, horizon = base[-1].mean(0), base[0].mean(0)
    row15 = int(round(np.interp(math.radians(15.0), el, np.arange(LUT_HEIGHT))))
    frac = np.clip((base[row15].mean(0) - horizon).sum() / max((zenith - horizon).sum(), 1e-12), 0.02, 0.98)
    dome_power = float(np.clip(math.log(frac) / math.log(math.sin(el[row15])), 0.1, 4.0)) if (zenith - horizon).sum() > 0 else 1.0
    dome_mie = float(lut[LUT_HEIGHT, :, :3].mean() / max(sun_light.mean(), 1e-9)) if sun_light.max() > 0 else 0.0
    return SkyState(sun_dir, moon_dir, fraction, sun_light, moon_light, moon_disc, lut, ambient,
                    zenith, horizon, dome_power, dome_mie, star_rotation(hours, latitude_deg, day))


def _disc_visible(light_dir, radius: float) -> float:
    """Fraction of a disc above the horizon (the sun sinks into the sea over its diameter)."""
    el = math.asin(float(np.clip(light_dir[2], -1, 1)))
    return float(np.clip((el + radius) / (2 * radius), 0.0, 1.0))


def sky_state(hours: float, latitude_deg: float, day: int, sun_dir) -> SkyState:
    """The sky for a time of day (cached: the frame, the sky and the fog all ask for it)."""
    key = tuple(round(float(x), 6) for x in np.asarray(sun_dir) / np.linalg.norm(sun_dir))
    return _state(round(float(hours), 6), round(float(latitude_deg), 6), int(day), key)


def state_for(sun) -> SkyState:
    """The sky state of a scene.sun.Sun (kept on it: ~7 passes ask each frame, and a still sun
    is the same object from frame to frame)."""
    key = sun._state()
    kept = sun.__dict__.get("_sky_state")
    if kept is None or kept[0] != key:
        kept = sun.__dict__["_sky_state"] = (key, sky_state(sun.hours, sun.latitude_deg, sun.day_of_year,
                                                            sun.direction()))
    return kept[1]


# -- what the GPU passes see (shaders/atmosphere.wgsl SkyState) --------------------------------

SUN_DISC_MAX = 3.0e4   # the disc's radiance is capped (hue kept) to stay well inside rgba16float


SKY_STATE_BYTES = 13 * 16   # the size of pack_sky_state's block


def write_lut(queue, texture, state: SkyState) -> None:
    """Upload the state's sky LUT into an rgba16float texture of (LUT_WIDTH, 4 LUT_HEIGHT): the
    sky pass's and the reflection's copies (the reflection runs before the sky pass)."""
    a = np.ascontiguousarray(state.lut.astype(np.float16))
    queue.write_texture({"texture": texture, "mip_level": 0, "origin": (0, 0, 0)}, a.tobytes(),
                        {"offset": 0, "bytes_per_row": a.shape[1] * a.shape[2] * a.itemsize,
                         "rows_per_image": a.shape[0]}, (a.shape[1], a.shape[0], 1))


_PACKED: dict = {}


def pack_sky_state(state: SkyState, moon_scale: float = 1.0, sun_scale: float = 1.0) -> bytes:
    """The SkyState uniform block: 13 vec4s, float32 (kept per state: five passes upload it)."""
    key = (id(state), float(moon_scale), float(sun_scale))
    kept = _PACKED.get(key)
    if kept is not None and kept[0] is state:
        return kept[1]
    if len(_PACKED) > 64:
        _PACKED.clear()
    data = _pack_sky_state(state, moon_scale, sun_scale)
    _PACKED[key] = (state, data)
    return data


def _pack_sky_state(state: SkyState, moon_scale: float, sun_scale: float) -> bytes:
    if sun_scale > 0:
        disc = state.sun_light / (SUN_RADIUS * sun_scale) ** 2
        disc = disc * min(1.0, SUN_DISC_MAX / max(float(disc.max()), 1e-12))
    else:
        disc = np.zeros(3)   # sky.sun_size 0: no disc (its radiance would be sunlight / 0)
    key_dir, key_high = state.key_light(HIGH_CLOUD_HEIGHT)
    _, key_low = state.key_light(LOW_CLOUD_HEIGHT)
    rows = [
        np.append(state.sun_dir, math.cos(SUN_RADIUS * sun_scale)),
        np.append(disc, 0.0),
        np.append(state.moon_dir, state.moon_fraction),
        np.append(state.moon_disc, math.tan(MOON_RADIUS * moon_scale)),
        np.append(state.moon_light, 0.0),
        np.append(key_dir, 0.0),
        np.append(key_high, 0.0),
        np.append(key_low, 0.0),
        np.append(state.sky_light(HIGH_CLOUD_HEIGHT), 0.0),
        np.append(state.sky_light(LOW_CLOUD_HEIGHT), 0.0),
    ]
    inv = state.stars.T   # world -> celestial
    rows += [np.append(inv[i], 0.0) for i in range(3)]
    return np.concatenate(rows).astype(np.float32).tobytes()
