"""Quality presets parse and change what they say they change."""

from __future__ import annotations

import pytest

from atoll.api import Settings
from atoll.errors import UsageError
from atoll.frame import presets
from atoll.frame.frame import build_passes
from atoll.graph import FrameGraph
from atoll.graph.settings import preset_values, resolve


def test_presets_are_settings_values_only():
    """Every per-preset value names a real preset and passes its setting's own checks; the
    presets themselves hold no pass parameters or resources."""
    passes = build_passes()
    for p in passes:
        for key, st in getattr(p, "settings", {}).items():
            assert set(st.presets) <= set(presets.NAMES), f"{p.name}.{key}: {set(st.presets)}"
    for name in presets.NAMES:
        resolve(passes, {}, name)   # raises on a value outside its range or choices
        assert set(vars(presets.get(name))) == {"name", "about", "terrain_lod_m"}


@pytest.mark.parametrize("name", presets.NAMES)
def test_preset_takes_effect_in_the_frame(renderer, name):
    s = Settings(width=160, height=96, camera="beach", quality=name)
    frame = renderer.render(s)
    p = presets.get(name)
    values = preset_values(renderer.graph.passes, name)
    for pass_name, kv in values.items():
        for key, value in kv.items():
            assert renderer.ctx.inputs.params[pass_name][key] == value
    for res, t in renderer.graph.resources.items():   # sizes that follow a setting follow the preset
        if isinstance(t.scale, (str, tuple)) or (t.fixed and any(isinstance(x, str) for x in t.fixed)):
            assert renderer.ctx.size_of(res) == renderer.graph.size_of(res, 160, 96)
    ssao_scale = {"low": 0.25, "very_high": 1.0}.get(name, 0.5)
    assert renderer.ctx.size_of("ao_depth") == (round(160 * ssao_scale), round(96 * ssao_scale))
    assert renderer.ctx.inputs.terrain_lod_m == p.terrain_lod_m
    assert frame.image.std() > 5


def test_finer_presets_draw_more_terrain(renderer):
    tris = {}
    for name in ("low", "very_high"):
        frame = renderer.render(Settings(width=160, height=96, camera="beach", quality=name))
        tris[name] = next(s.triangles for s in frame.stats if s.name == "zprepass")
    assert tris["very_high"] > 1.5 * tris["low"]


def test_default_preset_follows_the_adapter(renderer):
    renderer.render(Settings(width=64, height=36))
    expected = "medium" if renderer.gpu.is_software else "very_high"
    assert renderer.ctx.inputs.preset.name == expected


def test_unknown_preset_is_refused():
    with pytest.raises(UsageError, match="unknown preset 'ultra'"):
        Settings(quality="ultra").validate()


def test_presets_set_cascade_count_and_map_size(renderer):
    """low fits 3 cascades into 512^2 maps: the table marks the rest unused, the maps are that
    size and the cascade texel is twice as coarse as at 1024 for the same slice."""
    texel = {}
    for name, count, size in (("low", 3, 512), ("medium", 5, 1024)):
        renderer.render(Settings(width=160, height=96, camera="beach", quality=name))
        table = renderer.capture("sun_cascades")           # (5, 8, 4): row k = cascade k
        assert (table[:count, 4, 0] == 1.0).all() and (table[count:, 4, 0] == 0.0).all()
        assert renderer.ctx.size_of("sun_shadow_maps") == (size, size)
        shadows = next(p for p in renderer.graph.passes if p.name == "sun_shadows")
        assert shadows.report(renderer.ctx)["resolution"] == size and len(shadows.cascades) == count
        texel[name] = table[0, 4, 1]
    assert abs(texel["low"] / texel["medium"] - 2.0) < 0.1


def test_presets_set_ocean_tessellation(renderer):
    """The presets' grids are for 1280x720 and scale with the output: the triangles drawn follow
    the scaled grid, and a cell covers the same pixels at every size."""
    tris, grids = {}, {}
    for name, w, h in (("low", 640, 360), ("very_high", 640, 360), ("very_high", 320, 180)):
        frame = renderer.render(Settings(width=w, height=h, camera="sea", quality=name))
        tris[name, w] = next(s.triangles for s in frame.stats if s.name == "ocean")
        ocean = next(p for p in renderer.graph.passes if p.name == "ocean")
        grids[name, w] = ocean.grid_size(renderer.ctx)
    p = {n: preset_values(renderer.graph.passes, n)["ocean"] for n in ("low", "very_high")}   # the pass's own presets
    for (name, w), (gx, gy) in grids.items():
        h = w * 9 // 16
        assert (gx, gy) == (max(16, round(p[name]["grid_x"] * w / 1280)), max(16, round(p[name]["grid_y"] * h / 720)))
    # the same share of the grid lies above the horizon at either preset: triangles scale with the cells
    cells = {k: (gx - 1) * (gy - 1) for k, (gx, gy) in grids.items()}
    assert tris["very_high", 640] / tris["low", 640] == pytest.approx(cells["very_high", 640] / cells["low", 640], rel=0.08)
    assert tris["very_high", 640] / tris["very_high", 320] == pytest.approx(
        cells["very_high", 640] / cells["very_high", 320], rel=0.08)


@pytest.mark.parametrize("name, bloom, shafts", [("low", 0.125, 0.125), ("medium", 0.25, 0.25),
                                                 ("very_high", 0.25, 0.5)])
def test_presets_size_bloom_and_shafts_through_their_scale_settings(renderer, name, bloom, shafts):
    renderer.render(Settings(width=160, height=96, camera="beach", quality=name))
    size = lambda s: (max(1, round(160 * s)), max(1, round(96 * s)))  # noqa: E731
    assert renderer.ctx.inputs.params["bloom"]["scale"] == bloom
    assert renderer.ctx.size_of("bloom") == renderer.ctx.size_of("bloom_bright") == size(bloom)
    assert renderer.ctx.size_of("bloom_far") == size(bloom / 2)
    assert renderer.ctx.size_of("shafts") == renderer.ctx.size_of("shafts_mask") == size(shafts)
