"""Contact sheets: labelled mouth crops of rendered postures, tiled into one image."""
from __future__ import annotations

from typing import Sequence

import cv2
import numpy as np

from ..core.errors import InputError


def mouth_box_px(face_points_px: dict, *, shape: tuple[int, int], margin: float = 0.9) -> tuple[int, int, int, int]:
    """A crop box (x0, y0, x1, y1) around the mouth and chin of a face's points (pixels)."""
    left = np.asarray(face_points_px["corner_left"], float)
    right = np.asarray(face_points_px["corner_right"], float)
    chin = np.asarray(face_points_px["chin"], float)
    width = np.linalg.norm(right - left)
    cx = 0.5 * (left[0] + right[0])
    top = min(left[1], right[1]) - margin * width * 0.6
    bottom = chin[1] + 0.25 * width
    half = margin * width
    x0, x1 = int(max(cx - half, 0)), int(min(cx + half, shape[1]))
    y0, y1 = int(max(top, 0)), int(min(bottom, shape[0]))
    return x0, y0, x1, y1


def contact_sheet(images: Sequence[np.ndarray], labels: Sequence[str], *, box: tuple[int, int, int, int],
                  columns: int = 5, scale: float = 2.0) -> np.ndarray:
    """Tile crops of RGB frames (each (H, W, 3)) with a label under each.

    Returns
    -------
    ndarray, shape (rows * cell_h, columns * cell_w, 3), uint8 RGB
    """
    if len(images) != len(labels) or not images:
        raise InputError(f"contact sheet needs as many labels as images, got {len(images)} and {len(labels)}")
    x0, y0, x1, y1 = box
    cells = []
    for img, label in zip(images, labels):
        crop = cv2.resize(np.ascontiguousarray(img[y0:y1, x0:x1]), None, fx=scale, fy=scale,
                          interpolation=cv2.INTER_CUBIC)
        bar = np.full((28, crop.shape[1], 3), 255, np.uint8)
        cv2.putText(bar, label, (6, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (20, 20, 20), 1, cv2.LINE_AA)
        cells.append(np.vstack([crop, bar]))
    h, w = cells[0].shape[:2]
    rows = -(-len(cells) // columns)
    sheet = np.full((rows * h, columns * w, 3), 255, np.uint8)
    for i, cell in enumerate(cells):
        r, c = divmod(i, columns)
        sheet[r * h:(r + 1) * h, c * w:(c + 1) * w] = cell
    return sheet
