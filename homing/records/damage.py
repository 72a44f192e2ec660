"""Ways a log file gets damaged, as pure functions of its bytes.

For the fuzz tests (tests/test_fuzz_logs.py) and the larger campaign in
benchmarks/fuzz_logs.py: a disk or a copy that flips bytes, a transfer cut short, a zeroed
block (a bad sector, a sparse file), bytes inserted or lost, chunks in the wrong order.
"""

from __future__ import annotations

import io
from collections.abc import Sequence

import numpy as np
from mcap.reader import make_reader

BLOCK = 4096
"""A disk block: the unit a bad sector or a hole in a sparse file zeroes."""

KINDS = ("flip", "truncate", "zero", "insert", "delete", "swap_chunks", "swap_blocks")


def flip(data: bytes, offsets: Sequence[int], masks: Sequence[int]) -> bytes:
    """XOR the byte at each offset with its mask (1-255: every flip changes the byte)."""
    out = bytearray(data)
    for o, m in zip(offsets, masks, strict=True):
        out[o % len(out)] ^= m
    return bytes(out)


def truncate(data: bytes, at: int) -> bytes:
    return data[:at]


def zero(data: bytes, offset: int, size: int = BLOCK) -> bytes:
    end = min(len(data), offset + size)
    return data[:offset] + bytes(end - offset) + data[end:]


def insert(data: bytes, offset: int, extra: bytes) -> bytes:
    return data[:offset] + extra + data[offset:]


def delete(data: bytes, offset: int, n: int) -> bytes:
    return data[:offset] + data[offset + n :]


def swap(data: bytes, a: tuple[int, int], b: tuple[int, int]) -> bytes:
    """Exchange two non-overlapping spans (start, length); they may differ in length."""
    (s1, n1), (s2, n2) = sorted([a, b])
    if s1 + n1 > s2:
        raise ValueError(f"spans {a} and {b} overlap")
    return (
        data[:s1] + data[s2 : s2 + n2] + data[s1 + n1 : s2] + data[s1 : s1 + n1] + data[s2 + n2 :]
    )


def chunk_spans(data: bytes) -> list[tuple[int, int]]:
    """(start, length) of every chunk record of an intact file, from its summary."""
    summary = make_reader(io.BytesIO(data)).get_summary()
    if summary is None:
        return []
    return sorted((c.chunk_start_offset, c.chunk_length) for c in summary.chunk_indexes)


def random_damage(
    rng: np.random.Generator, data: bytes, kind: str | None = None
) -> tuple[str, bytes]:
    """One damage of a random kind (or of ``kind``), drawn from ``rng``: (kind, new bytes)."""
    kind = kind or str(rng.choice(KINDS))
    n = len(data)
    if kind == "flip":
        k = int(rng.integers(1, 21))  # up to 20 bytes, as a failing disk or cable does
        return kind, flip(data, rng.integers(0, n, k).tolist(), rng.integers(1, 256, k).tolist())
    if kind == "truncate":
        return kind, truncate(data, int(rng.integers(0, n)))
    if kind == "zero":
        return kind, zero(data, int(rng.integers(0, n)))
    if kind == "insert":
        extra = rng.integers(0, 256, int(rng.integers(1, 65)), dtype=np.uint8).tobytes()
        return kind, insert(data, int(rng.integers(0, n + 1)), extra)
    if kind == "delete":
        return kind, delete(data, int(rng.integers(0, n)), int(rng.integers(1, 65)))
    if kind == "swap_chunks":
        spans = chunk_spans(data)
        if len(spans) >= 2:
            i, j = rng.choice(len(spans), 2, replace=False)
            return kind, swap(data, spans[i], spans[j])
        kind = "swap_blocks"
    if kind == "swap_blocks":
        size = int(rng.integers(1, min(BLOCK, n // 2) + 1))
        a = int(rng.integers(0, n - 2 * size + 1))
        b = int(rng.integers(a + size, n - size + 1))
        return kind, swap(data, (a, size), (b, size))
    raise ValueError(f"unknown damage {kind!r}; one of {KINDS}")
