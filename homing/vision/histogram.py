"""Per-channel colour histograms of a view (section IV-C, IV-K).

Histograms are *fractions*: each channel's histogram sums to 1, so views of any size compare
on one scale. The paper counts pixels ("the number of elements belong to bin i", section IV-E);
since the JDM is homogeneous of degree 1, a JDM on counts is the pixel count times the JDM on
fractions, and the paper's thresholds (ψ = 1.7, ψ' = 2) do not carry over.
"""

from __future__ import annotations

import numpy as np

N_CHANNELS = 3  # |C|: the R, G and B channels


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

    Bin index = value // b. One ``np.bincount`` over all channels (each channel's raw values
    offset by 256·c) gives the 256-value counts, then ``np.add.reduceat`` folds them into bins
    of width b; the offsets are precomputed for the image shape, so there is no loop.
    """

    def __init__(self, bin_size: int, image_shape: tuple[int, int, int]):
        if len(image_shape) != 3 or image_shape[2] != N_CHANNELS:
            raise ValueError(f"expected an (H, W, 3) image shape, got {image_shape}")
        self.bin_size = bin_size
        self.n_bins = n_bins(bin_size)
        self.image_shape = tuple(image_shape)
        n_pixels = image_shape[0] * image_shape[1]
        self._n_pixels = n_pixels
        self._offsets = np.tile(np.arange(N_CHANNELS, dtype=np.uint16) * 256, n_pixels)
        self._buffer = np.empty(n_pixels * N_CHANNELS, dtype=np.uint16)
        self._starts = np.arange(0, 256, bin_size)  # first value of each non-empty bin

    def flat(self, image: np.ndarray) -> np.ndarray:
        """The image's values in one contiguous row, after checking its shape and type."""
        if image.shape != self.image_shape or image.dtype != np.uint8:
            raise ValueError(
                f"expected uint8 image of shape {self.image_shape}, got {image.dtype} {image.shape}"
            )
        return np.ascontiguousarray(image).reshape(-1)

    def __call__(self, image: np.ndarray) -> np.ndarray:
        """Return the (|C|, |B|) float64 histograms of one image; each row sums to 1."""
        flat = self.flat(image)
        np.add(flat, self._offsets, out=self._buffer)
        counts = np.bincount(self._buffer, minlength=256 * N_CHANNELS).reshape(N_CHANNELS, 256)
        hist = np.zeros((N_CHANNELS, self.n_bins))
        hist[:, : len(self._starts)] = np.add.reduceat(counts, self._starts, axis=1)
        hist /= self._n_pixels
        return hist


def histograms(image: np.ndarray, bin_size: int) -> np.ndarray:
    """One-off (|C|, |B|) fraction histograms of an RGB uint8 image; bin index = value // b."""
    return HistogramBinner(bin_size, image.shape)(image)


class PartHistograms:
    """The fraction histograms of ``parts`` vertical strips of an image side by side (left to
    right, widths differing by at most a pixel), and of the whole image from the same counts.

    Ours, beyond the paper's whole-image measure: a strip keeps where in the view a colour is,
    which whole-image histograms lose (views that hold the same colours in other places alias).
    One ``np.bincount`` over every strip and channel (raw values offset by 256·(p·|C| + c)); the
    whole image's counts are the strips' summed, so its histograms equal ``HistogramBinner``'s.
    """

    def __init__(self, bin_size: int, image_shape: tuple[int, int, int], parts: int):
        self.whole = HistogramBinner(bin_size, image_shape)  # checks the shape
        height, width, _ = image_shape
        if not 1 <= parts <= width:
            raise ValueError(f"parts must be in [1, {width}] for images {width} wide, got {parts}")
        self.parts = parts
        edges = np.linspace(0, width, parts + 1).round().astype(int)
        part_of_column = np.repeat(np.arange(parts), np.diff(edges))
        offsets = (part_of_column[None, :, None] * N_CHANNELS + np.arange(N_CHANNELS)) * 256
        self._offsets = np.broadcast_to(offsets, image_shape).astype(np.uint16).reshape(-1)
        self._buffer = np.empty(self._offsets.size, dtype=np.uint16)
        self._pixels = (np.diff(edges) * height).astype(np.float64)  # per strip

    def __call__(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The strips' (P, |C|, |B|) and the whole image's (|C|, |B|) fraction histograms."""
        w = self.whole
        np.add(w.flat(image), self._offsets, out=self._buffer)
        size = self.parts * N_CHANNELS * 256
        counts = np.bincount(self._buffer, minlength=size).reshape(self.parts, N_CHANNELS, 256)
        binned = np.zeros((self.parts + 1, N_CHANNELS, w.n_bins), dtype=np.int64)
        binned[:-1, :, : len(w._starts)] = np.add.reduceat(counts, w._starts, axis=2)
        binned[-1] = binned[:-1].sum(axis=0)
        whole = binned[-1] / w._n_pixels
        return binned[:-1] / self._pixels[:, None, None], whole
