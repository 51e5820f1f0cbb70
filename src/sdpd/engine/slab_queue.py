"""Dynamic hand-out of the slabs of one colour phase to the threads of a pair pass.

The pair passes run the slabs of a colour phase concurrently (docs/model.md; the
colouring is in :mod:`sdpd.engine.neighbors`).  Handed out statically (numba's ``prange`` splits its
range into one block per thread), a thread that the machine slows down (another process, a
shared virtual machine) holds up the phase while the other threads wait at its end.  Instead,
each ``prange`` iteration takes the phase's next untaken slab from a counter,

    q = next_slab(queue, ph)        # atomically: q = queue[ph]; queue[ph] += 1

and keeps taking until the counter passes the phase's slab count, so a thread that is ahead
takes more slabs (``passes/common.mako`` writes this loop into every generated pass).

Which thread computes a slab does not change what is computed: a slab's pairs are summed in
the same order whoever runs it, slabs of one phase write to disjoint particles, and the phases
follow one another.  Results stay bit for bit independent of the thread count and of timing.
"""
from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["next_slab"]


@intrinsic
def next_slab(typingctx, queue, ph):
    """``next_slab(queue, ph) -> int``: atomically increments ``queue[ph]`` (int64, C array)
    and returns its value before the increment (a relaxed atomic fetch-and-add: the counter
    orders nothing else; the phases are separated by the end of their parallel loop)."""
    if not (isinstance(queue, types.Array) and queue.dtype == types.int64 and queue.ndim == 1):
        return None
    sig = types.int64(queue, types.intp)

    def codegen(context, builder, signature, args):
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1]])
        return builder.atomic_rmw("add", ptr, ir.Constant(ir.IntType(64), 1), "monotonic")

    return sig, codegen
