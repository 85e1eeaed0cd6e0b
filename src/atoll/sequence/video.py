"""The sequence's PNGs encoded into an H.264 mp4 by imageio-ffmpeg's bundled ffmpeg, atomically."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from ..errors import AtollError
from ..images import atomic_output


def encode_video(frames: list[Path], out: Path, fps: float) -> None:
    """Frames (PNG paths, in order) -> `out` (mp4). yuv420p needs even sizes: an odd width or
    height gets its last column or row repeated rather than a resample."""
    import imageio_ffmpeg

    first = Image.open(frames[0])
    w, h = first.size
    size = (w + w % 2, h + h % 2)
    with atomic_output(out) as tmp:
        # the temporary name ends in .tmp, so the container is named, not guessed from it
        writer = imageio_ffmpeg.write_frames(str(tmp), size, fps=fps, codec="libx264", quality=8,
                                             macro_block_size=1, ffmpeg_log_level="error",
                                             output_params=["-f", "mp4", "-movflags", "+faststart"])
        try:
            writer.send(None)
            for f in frames:
                img = np.asarray(Image.open(f).convert("RGB"))
                if img.shape[:2] != (h, w):
                    raise AtollError(f"--video: {f.name} is {img.shape[1]}x{img.shape[0]}, the first frame {w}x{h}")
                writer.send(np.ascontiguousarray(np.pad(img, ((0, size[1] - h), (0, size[0] - w), (0, 0)), mode="edge")))
        except (OSError, RuntimeError) as e:
            raise AtollError(f"--video {out}: ffmpeg failed: {str(e).strip().splitlines()[-1] if str(e).strip() else e}") from None
        finally:
            writer.close()


def count_frames(path: Path) -> int:
    """Frames in a video, decoded by ffmpeg (tests and the sequence report)."""
    import imageio_ffmpeg

    return imageio_ffmpeg.count_frames_and_secs(str(path))[0]
