"""Per-channel colour histograms of a view (section IV-C, IV-K).

Histograms are *fractions*: each channel's histogram sums to 1, so views of any size compare
on one scale. The paper counts pixels ("the number of elements belong to bin i", section IV-E);
since the JDM is homogeneous of degree 1, a JDM on counts is the pixel count times the JDM on
fractions, and the paper's thresholds (ψ = 1.7, ψ' = 2) do not carry over.
"""

from __future__ import annotations

import cv2
import numpy as np

N_CHANNELS = 3  # |C|: the R, G and B channels


def value_counts(image: np.ndarray) -> np.ndarray:
    """The (|C|, 256) pixel counts of each value in each channel of an RGB uint8 image.

    OpenCV's ``calcHist``, one channel at a time, in about half the time of one ``np.bincount``
    over every channel (docs/notebook.md, 2026-12-21: histograms by OpenCV). Its float32 counts
    are exact integers (below 2^24 pixels), so the fractions are the bits numpy's counts give.
    """
    counts = [cv2.calcHist([image], [c], None, [256], (0, 256)) for c in range(N_CHANNELS)]
    return np.stack(counts).reshape(N_CHANNELS, 256).astype(np.int64)


def n_bins(bin_size: int) -> int:
    """|B| = round(256 / b) + 1 bins per channel (section IV-K).

    A pixel value v falls in bin v // b, which is always below |B|; the top bin may stay empty.
    """
    if not 1 <= bin_size <= 256:
        raise ValueError(f"bin_size must be in [1, 256], got {bin_size}")
    return int(np.floor(256 / bin_size + 0.5)) + 1


def n_features(bin_size: int, n_views: int) -> int:
    """Feature dimension n = |C| · |B| · m (eq. 18 with the exact |B|); 774 for b = 3, m = 3."""
    return N_CHANNELS * n_bins(bin_size) * n_views


class HistogramBinner:
    """Computes the |C| × |B| fraction histograms of RGB uint8 images of one fixed shape.

    Bin index = value // b: the 256-value counts of each channel (``value_counts``), folded
    into bins of width b by one ``np.add.reduceat``.
    """

    def __init__(self, bin_size: int, image_shape: tuple[int, int, int]):
        if len(image_shape) != 3 or image_shape[2] != N_CHANNELS:
            raise ValueError(f"expected an (H, W, 3) image shape, got {image_shape}")
        self.bin_size = bin_size
        self.n_bins = n_bins(bin_size)
        self.image_shape = tuple(image_shape)
        self._n_pixels = image_shape[0] * image_shape[1]
        self._starts = np.arange(0, 256, bin_size)  # first value of each non-empty bin

    def check(self, image: np.ndarray) -> np.ndarray:
        """The image as a C-contiguous array, after checking its shape and type."""
        if image.shape != self.image_shape or image.dtype != np.uint8:
            raise ValueError(
                f"expected uint8 image of shape {self.image_shape}, got {image.dtype} {image.shape}"
            )
        return np.ascontiguousarray(image)

    def binned(self, counts: np.ndarray) -> np.ndarray:
        """(..., |C|, 256) value counts folded into (..., |C|, |B|) bin counts."""
        out = np.zeros((*counts.shape[:-1], self.n_bins), dtype=np.int64)
        out[..., : len(self._starts)] = np.add.reduceat(counts, self._starts, axis=-1)
        return out

    def __call__(self, image: np.ndarray) -> np.ndarray:
        """Return the (|C|, |B|) float64 histograms of one image; each row sums to 1."""
        return self.binned(value_counts(self.check(image))) / self._n_pixels


def histograms(image: np.ndarray, bin_size: int) -> np.ndarray:
    """One-off (|C|, |B|) fraction histograms of an RGB uint8 image; bin index = value // b."""
    return HistogramBinner(bin_size, image.shape)(image)


class PartHistograms:
    """The fraction histograms of ``parts`` vertical strips of an image side by side (left to
    right, widths differing by at most a pixel), and of the whole image from the same counts.

    Ours, beyond the paper's whole-image measure: a strip keeps where in the view a colour is,
    which whole-image histograms lose (views that hold the same colours in other places alias).
    Each strip's value counts from ``value_counts`` on its columns; the whole image's counts are
    the strips' summed, so its histograms equal ``HistogramBinner``'s.
    """

    def __init__(self, bin_size: int, image_shape: tuple[int, int, int], parts: int):
        self.whole = HistogramBinner(bin_size, image_shape)  # checks the shape
        height, width, _ = image_shape
        if not 1 <= parts <= width:
            raise ValueError(f"parts must be in [1, {width}] for images {width} wide, got {parts}")
        self.parts = parts
        edges = np.linspace(0, width, parts + 1).round().astype(int)
        self._columns = [slice(a, b) for a, b in zip(edges[:-1], edges[1:], strict=True)]
        self._pixels = (np.diff(edges) * height).astype(np.float64)  # per strip

    def __call__(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The strips' (P, |C|, |B|) and the whole image's (|C|, |B|) fraction histograms."""
        w = self.whole
        image = w.check(image)
        counts = np.stack([value_counts(image[:, c]) for c in self._columns])  # views, no copy
        strips = w.binned(counts)
        whole = strips.sum(axis=0) / w._n_pixels
        return strips / self._pixels[:, None, None], whole
