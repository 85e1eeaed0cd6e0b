"""The scene's geometry as drawables: the terrain (terrain.py), the placed objects with the glTF
and clutter paths (objects.py) and the vegetation (vegetation.py), behind one interface:

    drawable.draw(ctx, render_pass, view, phase)

`view` (View below) is what the geometry is seen from: the frame's camera or a light view, with
its frustum planes for culling, and for a light view its view-projection and its group 0 bind
group (Frame + LightView at a dynamic offset). `phase` is the geometry pass: "prepass", "main",
"shadow" (a sun cascade), "point_shadow" (a lamp's cube face) or "reflection" (the mirrored
camera); a drawable draws nothing in a phase it takes no part in (vegetation casts no lamp
shadows; it is reflected as impostors). The objects and the vegetation set their own pipelines; the
terrain is drawn with the pipeline the pass has set (the pass's shader is its technique), so a
pass draws the terrain first (draw_scene).

The terrain and the objects are the scene's, built by the renderer (api.py) into
FrameInputs.drawables; the vegetation's batches are this frame's, an output of the vegetation
pass (passes/vegetation) that the geometry passes declare as an input.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene.light_space import frustum_planes


@dataclass(frozen=True)
class View:
    planes: np.ndarray                   # (6, 4) frustum planes, inside >= 0: what culling keeps
    eye: tuple                           # the camera's eye: where LOD distances are measured from
    patches: list | tuple = ()           # the terrain's (first_index, count) ranges to draw
    view_proj: np.ndarray | None = None  # a light view's view-projection (None: the frame's camera)
    group0: tuple | None = None          # a light view's (bind group, dynamic offsets) at group 0
    reach: tuple | None = None           # a lamp's (x, y, z, radius): objects pre-cull once for its faces

    @classmethod
    def light(cls, eye, view_proj, group0, patches=(), reach=None) -> "View":
        vp = np.asarray(view_proj, np.float64)
        return cls(frustum_planes(vp), tuple(eye), patches, vp, group0, reach)


@dataclass
class Drawables:
    """The scene's drawables (FrameInputs.drawables) and this frame's camera view."""

    terrain: object = None               # terrain.TerrainDrawable
    objects: object = None               # objects.ObjectsDrawable, or None (crafted scenes)
    camera: View | None = None           # this frame's camera view (begin_frame)
    _camera_key: tuple | None = None     # (camera, terrain, lod_m, camera state) the view was made for

    def begin_frame(self, terrain, camera, lod_m: float) -> None:
        """The camera's view for this frame: its planes and the terrain patches it draws (full
        detail within lod_m); the objects' per-frame statistics restart. The same Camera object
        (the renderer keeps a still camera's, api.py _same_as_last) over the same terrain keeps
        the last View object, so the passes can key what they derive from it on its identity."""
        kept = self._camera_key
        if kept is None or kept[0] is not camera or kept[1] is not terrain or kept[2] != lod_m \
                or kept[3] != camera._state():
            planes = camera.frustum_planes()
            self.camera = View(planes, tuple(camera.eye), tuple(terrain.select_draws(camera.eye, planes, lod_m)))
            self._camera_key = (camera, terrain, lod_m, camera._state())
        if self.objects is not None:
            self.objects.encode_ms, self.objects.drawn = {}, {}


def draw_scene(ctx, rp, view: View, phase: str, vegetation=None) -> None:
    """The terrain (with the pipeline the pass has set), then the vegetation's batches of this
    frame (if any), then the objects."""
    d = ctx.inputs.drawables
    d.terrain.draw(ctx, rp, view, phase)
    if vegetation is not None:
        vegetation.draw(ctx, rp, view, phase)
    if d.objects is not None:
        d.objects.draw(ctx, rp, view, phase)
