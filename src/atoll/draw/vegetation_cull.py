"""The vegetation culled per view in a compute pass (vegetation_cull.wgsl), writing the indirect
draws' instance counts: Python's work per frame is a few view records and one dispatch per call,
whatever the number of plants.

The plants (instances, bounding spheres, heights) are uploaded once. Each frame has up to SLOTS
views: the camera (the z-prepass and the main pass draw the same lists), the shadow candidates
(the camera-culled casters, drawn for a light view nobody culled for), the water reflection and
one per sun cascade (culled by sun_shadows before it draws them). Per slot the output is an
index list per category (each species' near meshes, the impostors), each with room for every
plant it could hold, and one indirect record of 5 u32 per category whose first_instance is the
list's start: the
vertex shaders read list[instance_index] (foliage.wgsl instance_at). The records are reset by a
GPU copy of a template, not re-uploaded.

The numpy culling in draw/vegetation.py (VegetationDrawable.reference) is the reference; the
same per-species distance ranges feed both (tests/test_vegetation.py compares the lists).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import wgpu

from ..gpu.wgsl import compile_wgsl
from ..scene.vegetation import SPECIES

SLOTS = 8                         # camera, casters, reflection, 5 light views
CAMERA, CASTERS, REFLECTION, LIGHTS = 0, 1, 2, 3
LIGHT_SLOTS = SLOTS - LIGHTS
NS = len(SPECIES)
RECORDS = NS + 1                  # per slot: each species' near meshes, then the impostors
RECORD_BYTES = 20                 # 5 x u32: an indexed indirect draw (a plain one uses 4)
SLOT_BYTES = RECORDS * RECORD_BYTES
VIEW_BYTES = 512                  # one CullView, at a storage offset alignment
_VIEW_HEAD = 56                   # floats before the ranges: planes, casts, eye, sun
OPEN = np.array([[0.0, 0.0, 0.0, 1.0]] * 6)   # planes that keep everything


def view_record(slot: int, planes, eye, ranges, casts=None, sun=None) -> np.ndarray:
    """One CullView (vegetation_cull.wgsl) as 128 float32."""
    r = np.zeros(VIEW_BYTES // 4, np.float32)
    r[0:24] = np.asarray(planes, np.float64).ravel()
    r[24:48] = np.asarray(casts if casts is not None else OPEN, np.float64).ravel()
    r[48:52] = (*np.asarray(eye, np.float64)[:3], float(casts is not None))
    if sun is not None:
        sun = np.asarray(sun, np.float64)
        flat = -sun[:2] / max(np.linalg.norm(sun[:2]), 1e-6)
        r[52:55] = (flat[0], flat[1], 1.0 / max(sun[2], 0.15))
    r[_VIEW_HEAD:_VIEW_HEAD + 4 * NS] = np.asarray(ranges, np.float64).reshape(NS, 4).ravel()
    r[_VIEW_HEAD + 4 * NS] = np.array([slot], np.uint32).view(np.float32)[0]
    return r


class VegetationCull:
    """GPU copies of the plants and the per-view lists and indirect records."""

    def __init__(self, device, instances: np.ndarray, species: np.ndarray, centre: np.ndarray,
                 radii: np.ndarray, heights: np.ndarray, ranges: list, impostor_species: tuple):
        self.device = device
        n = len(instances)
        self.n = n
        if n and np.any(np.diff(species) < 0):
            raise ValueError("vegetation instances must be sorted by species")
        self.first = np.searchsorted(species, np.arange(NS)).astype(np.uint32)
        self.n_imp = int(np.isin(species, impostor_species).sum())   # plants an impostor may stand for
        storage = wgpu.BufferUsage.STORAGE
        self.plants = device.create_buffer_with_data(
            label="vegetation-plants", data=instances.tobytes() if n else bytes(32), usage=storage)
        bounds = np.zeros((max(n, 1), 8), np.float32)
        bounds[:n, :3], bounds[:n, 3], bounds[:n, 4] = centre, radii, heights
        self.bounds = device.create_buffer_with_data(label="vegetation-bounds", data=bounds.tobytes(), usage=storage)
        meta = np.zeros(4 + 4 * -(-NS // 4), np.uint32)
        meta[0], meta[1], meta[4:4 + NS] = n, self.n_imp, self.first
        self.meta = device.create_buffer_with_data(label="vegetation-cull-meta", data=meta.tobytes(),
                                                   usage=wgpu.BufferUsage.UNIFORM)
        self.per_slot = n + self.n_imp
        self.list_bytes = max(SLOTS * self.per_slot * 4, 16)
        self.fits = self.list_bytes <= device.limits["max-storage-buffer-binding-size"]
        self.template = np.zeros((SLOTS, RECORDS, 5), np.uint32)
        for slot in range(SLOTS):
            base = slot * self.per_slot
            for s, (first_index, count, base_vertex) in enumerate(ranges):
                self.template[slot, s] = (count, 0, first_index, base_vertex, base + self.first[s])
            self.template[slot, RECORDS - 1] = (6, 0, 0, base + n, 0)
        if not self.fits:   # the numpy path draws: nothing more to build
            return
        self.lists = device.create_buffer(label="vegetation-lists", size=self.list_bytes,
                                          usage=storage | wgpu.BufferUsage.COPY_SRC)
        self.args = device.create_buffer(label="vegetation-indirect", size=self.template.nbytes,
                                         usage=storage | wgpu.BufferUsage.INDIRECT | wgpu.BufferUsage.COPY_DST
                                         | wgpu.BufferUsage.COPY_SRC)
        self.reset = device.create_buffer_with_data(label="vegetation-indirect-template",
                                                    data=self.template.tobytes(), usage=wgpu.BufferUsage.COPY_SRC)
        self.views = device.create_buffer(label="vegetation-cull-views", size=SLOTS * VIEW_BYTES,
                                          usage=storage | wgpu.BufferUsage.COPY_DST)
        pad = (VIEW_BYTES - 4 * _VIEW_HEAD - 16 * NS - 16) // 16
        module = compile_wgsl(device, Path(__file__).with_name("vegetation_cull.wgsl"), label="vegetation-cull",
                              defines={"SPECIES": NS, "FIRSTS": -(-NS // 4), "PAD": pad})
        read = {"type": "read-only-storage"}
        cs = wgpu.ShaderStage.COMPUTE
        layout = device.create_bind_group_layout(entries=[
            {"binding": 0, "visibility": cs, "buffer": read},
            {"binding": 1, "visibility": cs, "buffer": read},
            {"binding": 2, "visibility": cs, "buffer": {"type": "read-only-storage", "has_dynamic_offset": True}},
            {"binding": 3, "visibility": cs, "buffer": {"type": "uniform"}},
            {"binding": 4, "visibility": cs, "buffer": {"type": "storage"}},
            {"binding": 5, "visibility": cs, "buffer": {"type": "storage"}}])
        self.pipeline = device.create_compute_pipeline(
            label="vegetation-cull", layout=device.create_pipeline_layout(bind_group_layouts=[layout]),
            compute={"module": module, "entry_point": "cull"})
        # the views binding covers LIGHT_SLOTS records from its dynamic offset
        self.bind = device.create_bind_group(layout=layout, entries=[
            {"binding": 0, "resource": {"buffer": self.plants}},
            {"binding": 1, "resource": {"buffer": self.bounds}},
            {"binding": 2, "resource": {"buffer": self.views, "offset": 0, "size": LIGHT_SLOTS * VIEW_BYTES}},
            {"binding": 3, "resource": {"buffer": self.meta}},
            {"binding": 4, "resource": {"buffer": self.args}},
            {"binding": 5, "resource": {"buffer": self.lists}}])
        self.groups = max(1, -(-n // 256))
        self._written: dict = {}   # first slot -> the view records last uploaded there

    def begin(self, encoder) -> None:
        """This frame's records start from zero instances (a GPU copy of the template)."""
        encoder.copy_buffer_to_buffer(self.reset, 0, self.args, 0, self.template.nbytes)

    def cull(self, ctx, encoder, first_slot: int, records: list[np.ndarray]) -> None:
        """Cull into the consecutive slots from first_slot (one view record each)."""
        if not records or not self.n:
            return
        data = np.concatenate(records).tobytes()
        if self._written.get(first_slot) != data:   # a still view uploads nothing
            self.device.queue.write_buffer(self.views, first_slot * VIEW_BYTES, data)
            self._written[first_slot] = data
        cp = ctx.compute_pass(encoder) if ctx is not None else encoder.begin_compute_pass(label="vegetation-cull")
        cp.set_pipeline(self.pipeline)
        cp.set_bind_group(0, self.bind, [first_slot * VIEW_BYTES])
        cp.dispatch_workgroups(self.groups, len(records), 1)
        cp.end()

    # -- read back (tests and reports; never in the frame) -------------------------------------
    def counts(self) -> np.ndarray:
        """(SLOTS, RECORDS) instance counts of the last frame's records (waits for the GPU)."""
        raw = np.frombuffer(self.device.queue.read_buffer(self.args), np.uint32).reshape(SLOTS, RECORDS, 5)
        return raw[:, :, 1].copy()

    def lists_of(self, slot: int) -> dict:
        """{(kind, species): plant indices} of one slot, in the GPU's (arbitrary) order."""
        counts = self.counts()[slot]
        data = np.frombuffer(self.device.queue.read_buffer(self.lists, slot * self.per_slot * 4, self.per_slot * 4),
                             np.uint32)
        out = {}
        for s in range(RECORDS - 1):
            start = int(self.first[s])
            out[("mesh", s)] = data[start:start + counts[s]].astype(np.int64)
        out[("impostor", -1)] = data[self.n:self.n + counts[RECORDS - 1]].astype(np.int64)
        return out
