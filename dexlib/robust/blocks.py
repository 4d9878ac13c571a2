"""Uncertainty block structures, written as MATLAB's Robust Control Toolbox writes them.

Each row of ``blk`` is one block of Delta:

- ``[-k, 0]``: a real repeated scalar delta I_k,
- ``[k, 0]``: a complex repeated scalar delta I_k,
- ``[p, q]`` (q > 0): a full complex p-by-q block.

With Delta = diag(Delta_i), the system M that Delta sees maps Delta's output to its input:
M is (sum q_i) x (sum p_i) and stability of the loop is det(I - M Delta) != 0.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class NoUncertaintyError(ValueError):
    """An analysis of an M-Delta loop was given a system with no uncertainty channels."""


@dataclass(frozen=True)
class Block:
    """One block of the structure: its kind and its size.

    Attributes
    ----------
    kind : {"real", "complex", "full"}
        ``"real"`` a repeated real scalar delta I_k, ``"complex"`` a repeated complex scalar,
        ``"full"`` a full complex block.
    rows : int
        Rows of Delta_i (its output, an input of M).
    cols : int
        Columns of Delta_i (its input, an output of M); equal to ``rows`` for a scalar block.
    scalar : bool
        True for a repeated scalar block (``kind`` "real" or "complex").

    Examples
    --------
    >>> b = Block("real", 2, 2)
    >>> b.scalar, b.rows, Block("full", 2, 3).scalar
    (True, 2, False)
    """

    kind: str   #: 'real' (repeated real scalar), 'complex' (repeated complex scalar), 'full'
    rows: int   #: rows of Delta_i (its output, an input of M)
    cols: int   #: columns of Delta_i (its input, an output of M)

    @property
    def scalar(self) -> bool:
        """True for a repeated scalar block (real or complex)."""
        return self.kind in ("real", "complex")


def parse_blk(blk) -> list[Block]:
    """Parse MATLAB-style block rows.

    Parameters
    ----------
    blk : array-like of int, shape (n, 2)
        One row per block: ``[-k, 0]`` a real repeated scalar, ``[k, 0]`` a complex repeated
        scalar, ``[p, q]`` (p, q > 0) a full complex p x q block.  A single row may be given
        as a flat pair.

    Returns
    -------
    list of Block
        The blocks, in the order of the rows.

    Raises
    ------
    ValueError
        For an empty structure, a zero-size block, or a row that is not [k, 0] / [-k, 0] /
        [p, q] with positive integers.

    Examples
    --------
    >>> parse_blk([[-2, 0], [1, 1]])
    [Block(kind='real', rows=2, cols=2), Block(kind='full', rows=1, cols=1)]
    """
    blk = np.atleast_2d(np.asarray(blk))
    if blk.size == 0 or blk.shape[1] != 2:
        raise ValueError(f"blk must have rows [k, 0], [-k, 0] or [p, q]; got shape {blk.shape}")
    out = []
    for i, (a, b) in enumerate(blk):
        if int(a) != a or int(b) != b:
            raise ValueError(f"blk row {i} = {[a, b]}: entries must be integers")
        a, b = int(a), int(b)
        if a == 0:
            raise ValueError(f"blk row {i} = {[a, b]}: a block needs a nonzero size")
        if b == 0:
            out.append(Block("real" if a < 0 else "complex", abs(a), abs(a)))
        elif a > 0 and b > 0:
            out.append(Block("full", a, b))
        else:
            raise ValueError(f"blk row {i} = {[a, b]}: a full block [p, q] needs p, q > 0; a real "
                             f"repeated scalar is written [-k, 0]")
    return out


def dims(blocks) -> tuple[int, int]:
    """(rows, cols) of Delta: M must be cols x rows."""
    return sum(b.rows for b in blocks), sum(b.cols for b in blocks)


def check_shape(M, blocks) -> None:
    r, c = dims(blocks)
    if np.shape(M)[-2:] != (c, r):
        raise ValueError(f"M is {np.shape(M)[-2]}x{np.shape(M)[-1]} but the block structure needs "
                         f"{c}x{r} (Delta is {r}x{c})")


def assemble(blocks, values) -> np.ndarray:
    """Delta = diag(...) from one value per block: a scalar for scalar blocks, a rows x cols
    matrix for full blocks."""
    r, c = dims(blocks)
    D = np.zeros((r, c), complex)
    i = j = 0
    for b, v in zip(blocks, values):
        D[i:i + b.rows, j:j + b.cols] = v * np.eye(b.rows) if b.scalar else np.asarray(v).reshape(b.rows, b.cols)
        i, j = i + b.rows, j + b.cols
    return D


def norm(blocks, values) -> float:
    """max_i ||Delta_i|| (the norm in which mu is defined)."""
    return max(abs(v) if b.scalar else np.linalg.norm(np.asarray(v).reshape(b.rows, b.cols), 2)
               for b, v in zip(blocks, values))


def as_complex(blocks) -> list[Block]:
    """The same structure with real scalars replaced by complex ones (complex-mu relaxation)."""
    return [Block("complex", b.rows, b.cols) if b.kind == "real" else b for b in blocks]


def ranges(blocks):
    """Row (Delta output) and column (Delta input) index ranges of each block."""
    i = j = 0
    out = []
    for b in blocks:
        out.append((slice(i, i + b.rows), slice(j, j + b.cols)))
        i, j = i + b.rows, j + b.cols
    return out
