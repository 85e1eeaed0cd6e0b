"""The `atoll sequence` subcommand: its options and the checks before any rendering."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from ..errors import AtollError, UsageError
from .plan import CHUNK, WARMUP


def add_parser(sub, add_frame_options) -> None:
    p = sub.add_parser("sequence", help="render a camera path to numbered PNGs (and a video), resumable, on Ray")
    p.add_argument("--path", required=True, metavar="FILE", help="camera path file (TOML [[keyframe]] tables)")
    p.add_argument("--out", required=True, metavar="DIR", help="folder for frame_00000.png ... (existing frames are kept)")
    p.add_argument("--range", dest="frames", default="0:", metavar="A:B",
                   help="render frames A to B-1 at times frame / fps (default 0: to the path's end)")
    # the older name of --range (--frames N is a count in view and bench)
    p.add_argument("--frames", dest="frames", default="0:", help=argparse.SUPPRESS)
    p.add_argument("--fps", type=float, default=24.0, help="frames per second (default 24)")
    p.add_argument("--video", default=None, metavar="OUT.mp4", help="also encode the frames into an H.264 mp4")
    p.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS",
                   help="render on Ray: a local cluster (ray.init()), or the cluster at ADDRESS")
    p.add_argument("--workers", type=int, default=None,
                   help="Ray workers (default: one per GPU of the cluster, else one per CPU)")
    p.add_argument("--chunk", type=int, default=CHUNK,
                   help=f"frames per chunk of the fixed grid each started with its own warm-up (default {CHUNK})")
    p.add_argument("--warmup", type=int, default=WARMUP,
                   help=f"frames rendered, not written, before each chunk for eye adaptation (default {WARMUP})")
    add_frame_options(p)


def run(args, settings, writable_file) -> int:
    from ..io_safety import check_out_dir
    from .path import read_path
    from .plan import parse_frames
    from .run import Job, run_sequence

    if args.camera is not None or args.eye is not None:
        raise UsageError("--camera/--eye/--look-at: the path gives the camera")
    if not (math.isfinite(args.fps) and 0 < args.fps <= 1000):
        raise UsageError(f"--fps {args.fps:g}: must be above 0 and at most 1000")
    if not 1 <= args.chunk <= 100000 or not 0 <= args.warmup <= 10000:
        raise UsageError("--chunk must be 1..100000 and --warmup 0..10000")
    if args.workers is not None and not 1 <= args.workers <= 1024:
        raise UsageError(f"--workers {args.workers}: must be 1..1024")
    if args.workers is not None and args.ray is None:
        raise UsageError("--workers goes with --ray")
    if args.ray is not None:
        from .ray_pool import check_reachable  # a socket probe: Ray itself is imported later

        check_reachable(args.ray)
    path, text = read_path(args.path)   # read once: a pipe or /dev/stdin is refused, not read twice
    frames = parse_frames(args.frames, args.fps, path)
    video = writable_file(args.video, "--video", ".mp4") if args.video else None
    out = check_out_dir(args.out)
    job = Job(path, text, args.fps, frames, out, settings, args.chunk, args.warmup)
    check_frames(job, args.path)
    try:
        report = run_sequence(job, adapter=args.adapter, ray_address=args.ray, workers=args.workers)
    except OSError as e:  # a full disk, a folder made read-only meanwhile: the frames so far stay
        raise AtollError(f"--out {args.out}: {e.strerror or e}") from None
    print(f"atoll: {report.line(job)}", file=sys.stderr, flush=True)
    if video:
        from .video import encode_video

        try:
            encode_video([job.file(n) for n in frames], video, args.fps)
        except OSError as e:
            raise AtollError(f"--video {args.video}: {e.strerror or e}") from None
        print(f"atoll: wrote {video} ({len(frames)} frames at {args.fps:g} fps)", file=sys.stderr, flush=True)
    return 0


def check_frames(job, shown: str) -> None:
    """Every frame the job renders (warm-up included) checked before anything is written: a path
    that only fails at render time would leave a sequence.json and frames behind."""
    from ..frame.frame import build_passes
    from ..graph.settings import resolve
    from .plan import plan_runs

    for run in plan_runs(job.frames, job.chunk, job.warmup):
        for i, (n, s) in enumerate(zip(run.frames, job.settings(run))):
            at = f"--path {shown}: frame {n} ({n / job.fps:g} s)"
            if np.allclose(s.eye, s.look_at):
                raise UsageError(f"{at}: the camera's position reaches its look_at (the path must keep them apart)")
            try:
                s.validate()
                if i == 0:   # the parameters differ between frames only in dof.focus (bounded by the path)
                    resolve(build_passes(), s.params)
            except UsageError as e:
                raise UsageError(f"{at}: {e}") from None
