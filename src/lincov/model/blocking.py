"""How many deferred scalar updates a backend applies as one block (docs/SEMANTICS.md "Blocked updates").

A block of k updates at one time costs about ``n k / 2`` per update to form
each U_j from the frozen E and the block's earlier terms, and one rank-k
(rank-2k with consider states) symmetric update of ``n^2 k`` flops; so k is
kept well below n (the corrections stay a small share) and at most 64 (the
block's vectors, ``k n`` doubles, stay in cache).  The numpy engine and the
generated programs block differently, as their costs differ (:func:`update_block_size`,
:func:`program_block_size`); any block size gives the sequential result to rounding.
"""
from __future__ import annotations

#: the largest block
MAX_BLOCK = 64


def update_block_size(n: int) -> int:
    """The block size k for a Problem with n states: n/4 clamped to [4, 64]."""
    return max(4, min(MAX_BLOCK, n // 4))


def program_block_size(n: int) -> int:
    """The block size k of the generated C and Ada programs: n/10 clamped to [8, 64].

    Compiled, a block's ``k x k`` algebra and its ``M = N G`` (``k^2 n`` flops, against
    ``k n^2 / 2`` for the rank-k product) cost as much per flop as the product itself, so k
    stays well below n; it grows with n because a covariance too large for the cache is then
    read and written once a block (B1, n = 160: k = 16 was the fastest of 8 to 64 on the bench
    machine)."""
    return max(8, min(MAX_BLOCK, n // 10))

#: a block ends before an update whose ``b' E_0 b`` exceeds this times its ``s2 = b' E_{j-1} b``
#: (the block has shrunk E that far in b's direction): it then sees E with the block applied, which
#: keeps the sequential form's accuracy when precise measurements meet a large prior
SHRINK_LIMIT = 100.0
