"""Top-down frames of an episode (``render_mode="rgb_array"``), the same on every backend.

A frame is drawn from the Track and the SCR state alone (plus the opponents' positions),
never from a simulator's own viewer, so a highway-env and a SUMO episode of the same
track look the same and videos compare. The road is painted once into a background
image; each frame copies it and draws the rangefinder beams, the opponents and the ego
(Pillow's rasteriser: a frame costs about a millisecond, so recording barely slows an
episode).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, ImageDraw

from lkbench.core.errors import InputError
from lkbench.task.sensors import SCRState
from lkbench.world.track import Track

GRASS = (86, 125, 70)
ROAD = (95, 95, 100)
AXIS = (200, 200, 200)
START = (200, 40, 40)
EGO = (30, 120, 180)
OPPONENT = (150, 60, 170)
BEAM = (250, 220, 90)
CAR_LENGTH = 5.0
CAR_WIDTH = 2.0
#: Video containers lkbench writes, by file suffix.
VIDEO_SUFFIXES = (".mp4", ".gif")


class TopDownRenderer:
    """Frames of one track: ``width`` pixels wide, the height following the track."""

    def __init__(self, track: Track, beams_deg: Sequence[float], width: int = 640) -> None:
        self.track = track
        self.beams = np.radians(np.asarray(beams_deg, dtype=np.float64))
        edges = np.vstack([track.left_edge, track.right_edge])
        margin = 8.0
        self._low = edges.min(axis=0) - margin
        extent = edges.max(axis=0) + margin - self._low
        self._scale = width / extent[0]
        height = math.ceil(extent[1] * self._scale)
        # Even sizes: video encoders (yuv420p) need them.
        self.size = (width + width % 2, height + height % 2)
        self._background = self._paint_road()

    def _px(self, points: np.ndarray) -> list[tuple[float, float]]:
        """World (m, y up) -> pixel coordinates (y down)."""
        p = (np.asarray(points, dtype=np.float64).reshape(-1, 2) - self._low) * self._scale
        return [(float(x), float(self.size[1] - y)) for x, y in p]

    def _paint_road(self) -> Image.Image:
        image = Image.new("RGB", self.size, GRASS)
        draw = ImageDraw.Draw(image)
        left, right = self.track.left_edge, self.track.right_edge
        n = len(left)
        for i in range(n):  # one quad per centerline segment: any shape, any winding
            j = (i + 1) % n
            draw.polygon(self._px(np.array([left[i], left[j], right[j], right[i]])), fill=ROAD)
        axis = self._px(np.vstack([self.track.points, self.track.points[:1]]))
        draw.line(axis, fill=AXIS, width=1)
        draw.line(self._px(np.array([left[0], right[0]])), fill=START, width=3)
        return image

    def _car(self, draw: ImageDraw.ImageDraw, x: float, y: float, yaw: float, color) -> None:
        c, s = math.cos(yaw), math.sin(yaw)
        half_l, half_w = CAR_LENGTH / 2, CAR_WIDTH / 2
        corners = np.array(
            [
                (x + c * dx - s * dy, y + s * dx + c * dy)
                for dx, dy in (
                    (half_l, half_w),
                    (half_l, -half_w),
                    (-half_l, -half_w),
                    (-half_l, half_w),
                )
            ]
        )
        draw.polygon(self._px(corners), fill=color, outline=(0, 0, 0))

    def frame(
        self, state: SCRState, opponents: Sequence[tuple[float, float]], beams: bool = True
    ) -> np.ndarray:
        """The frame of one step: an (height, width, 3) uint8 array."""
        image = self._background.copy()
        draw = ImageDraw.Draw(image)
        if beams:  # SCR's clockwise beam angles: world direction = yaw - beam
            for angle, reach in zip(self.beams, state.track, strict=True):
                if reach > 0:
                    end = (
                        state.x + reach * math.cos(state.yaw - angle),
                        state.y + reach * math.sin(state.yaw - angle),
                    )
                    draw.line(self._px(np.array([(state.x, state.y), end])), fill=BEAM, width=1)
        for ox, oy in opponents:  # drawn along the track (backends report no heading)
            heading = float(self.track.headings[self.track.project(ox, oy).index])
            self._car(draw, ox, oy, heading, OPPONENT)
        self._car(draw, state.x, state.y, state.yaw, EGO)
        return np.asarray(image)


def check_video_path(path: Path) -> None:
    """A video file lkbench can write: .mp4 (ffmpeg, from imageio-ffmpeg) or .gif."""
    if path.suffix.lower() not in VIDEO_SUFFIXES:
        raise InputError(f"{path}: a video is {' or '.join(VIDEO_SUFFIXES)}, not {path.suffix!r}")


#: Colours of a GIF frame: the frames are flat road, grass and a few lines.
GIF_COLOURS = 64


def write_video(
    frames: Sequence[np.ndarray],
    path: Path,
    fps: float,
    on_frame: Callable[[int], None] | None = None,
) -> Path:
    """Write frames as an MP4 (H.264 through imageio-ffmpeg's bundled ffmpeg) or a GIF
    (Pillow's fast octree palette per frame: about half imageio's GIF time);
    ``on_frame(k)`` hears each frame written (a progress bar)."""
    check_video_path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tick = on_frame or (lambda k: None)
    if path.suffix.lower() == ".gif":
        images = []
        for k, frame in enumerate(frames, 1):
            images.append(
                Image.fromarray(frame).quantize(GIF_COLOURS, method=Image.Quantize.FASTOCTREE)
            )
            tick(k)
        images[0].save(
            path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0
        )
        return path
    import imageio.v2 as imageio

    writer: Any
    with imageio.get_writer(path, fps=fps, codec="libx264", macro_block_size=2) as writer:
        for k, frame in enumerate(frames, 1):
            writer.append_data(frame)
            tick(k)
    return path
