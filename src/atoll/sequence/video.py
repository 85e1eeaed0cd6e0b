"""The sequence's PNGs encoded into an H.264 mp4 by imageio-ffmpeg's bundled ffmpeg, atomically.

The video is written under a temporary name, and renamed into place only after ffmpeg exited 0
and the file, opened again, holds every frame: a full disk (ffmpeg's "Error writing trailer"),
a killed ffmpeg or a signal leave no file, and ffmpeg's own messages become one error line.
"""

from __future__ import annotations

import subprocess
import tempfile
from fractions import Fraction
from pathlib import Path

import numpy as np
from PIL import Image

from ..errors import AtollError
from ..images import atomic_output


def _last_line(text: bytes) -> str:
    lines = [ln.strip() for ln in text.decode("utf-8", "replace").splitlines() if ln.strip()]
    return " ".join(lines[-1].split())[:300] if lines else ""


def encode_video(frames: list[Path], out: Path, fps: float) -> None:
    """Frames (PNG paths, in order) -> `out` (mp4). yuv420p needs even sizes: an odd width or
    height gets its last column or row repeated rather than a resample."""
    import imageio_ffmpeg

    with Image.open(frames[0]) as first:
        w, h = first.size
    size = (w + w % 2, h + h % 2)
    with atomic_output(out) as tmp, tempfile.TemporaryFile() as log:
        # the temporary name ends in .tmp, so the container is named, not guessed from it
        cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-v", "error", "-f", "rawvideo", "-vcodec", "rawvideo",
               "-s", f"{size[0]}x{size[1]}", "-pix_fmt", "rgb24", "-r", str(Fraction(fps).limit_denominator()),
               "-i", "-", "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p", "-crf", "10",
               "-f", "mp4", "-movflags", "+faststart", str(tmp)]
        p = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=log)
        try:
            for f in frames:
                with Image.open(f) as im:
                    img = np.asarray(im.convert("RGB"))
                if img.shape[:2] != (h, w):
                    raise AtollError(f"--video: {f.name} is {img.shape[1]}x{img.shape[0]}, the first frame {w}x{h}")
                p.stdin.write(np.ascontiguousarray(np.pad(img, ((0, size[1] - h), (0, size[0] - w), (0, 0)),
                                                          mode="edge")).tobytes())
            p.stdin.close()
            rc = p.wait()
        except BrokenPipeError:   # ffmpeg stopped reading: its message says why
            rc = p.wait()
        except BaseException:
            p.kill()
            p.wait()
            raise
        finally:
            if p.stdin and not p.stdin.closed:
                try:
                    p.stdin.close()
                except OSError:
                    pass
        log.seek(0)
        why = _last_line(log.read())
        if rc != 0:
            raise AtollError(f"--video {out}: ffmpeg failed: {why or f'exit status {rc}'}")
        try:
            got = count_frames(tmp)
        except Exception as e:   # imageio-ffmpeg's RuntimeError for a file it cannot open
            got, why = 0, _last_line(str(e).encode()) or why
        if got != len(frames):
            raise AtollError(f"--video {out}: the written video holds {got} of {len(frames)} frames"
                             f"{f' ({why})' if why else ''}")


def count_frames(path: Path) -> int:
    """Frames in a video, decoded by ffmpeg (tests and the sequence report)."""
    import imageio_ffmpeg

    return imageio_ffmpeg.count_frames_and_secs(str(path))[0]
