"""How many deferred scalar updates every backend applies as one block (docs/SEMANTICS.md "Blocked updates").

A block of k updates at one time costs about ``n k / 2`` per update to form
each U_j from the frozen E and the block's earlier terms, and one rank-k
(rank-2k with consider states) symmetric update of ``n^2 k`` flops; so k is
kept well below n (the corrections stay a small share) and at most 64 (the
block's vectors, ``k n`` doubles, stay in cache).  Shared by the numpy engine
and the generated programs, so every backend blocks the same way.
"""
from __future__ import annotations

#: the largest block
MAX_BLOCK = 64


def update_block_size(n: int) -> int:
    """The block size k for a Problem with n states: n/4 clamped to [4, 64]."""
    return max(4, min(MAX_BLOCK, n // 4))

#: a block ends before an update whose ``b' E_0 b`` exceeds this times its ``s2 = b' E_{j-1} b``
#: (the block has shrunk E that far in b's direction): it then sees E with the block applied, which
#: keeps the sequential form's accuracy when precise measurements meet a large prior
SHRINK_LIMIT = 100.0
