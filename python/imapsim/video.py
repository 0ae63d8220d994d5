"""MP4 episode videos from render() frames, through the engine's own H.264 writer."""
import numpy as np

from imapsim import _core


class VideoWriter:
    """Writes (H, W, 3) uint8 frames to an H.264 MP4 at `fps`. Refuses to overwrite an existing
    file unless force=True. Use as a context manager or call close()."""

    def __init__(self, path, width, height, fps=10.0, force=False):
        self._writer = _core.Mp4Writer(str(path), int(width), int(height), float(fps), bool(force))
        self.path = str(path)

    def write(self, frame):
        self._writer.write(np.ascontiguousarray(frame, dtype=np.uint8))

    @property
    def frames_written(self):
        return self._writer.frames_written

    def close(self):
        self._writer.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
