"""Borrowed array views: the same data, shape and strides, no reference count.

Every compiled function increments the reference count of each array it is
passed (those inside tuples too) when it starts and decrements it when it
returns, with an atomic add on the array's memory record.  The loop's
functions take tens of arrays each, tens of times a step.  A view made by
:func:`borrowed` has no memory record (a null ``meminfo``, as the arrays of
``numba.carray``), so numba's reference counting of it is a null test.
(Linux ``perf`` had put about a fifth of a short step's samples on those
atomics; with the views their share fell to 4 %, but the time per step did
not change measurably on its own: the atomics' cost was mostly hidden behind
the arithmetic.  The other changes of that commit made the step faster.)

The views must not outlive their arrays: :func:`~.loop.run` makes them from
its own arguments, which its caller holds for the whole call, and returns
none of them.
"""
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import make_array


@intrinsic
def borrowed(typingctx, arr):
    """A view of the array ``arr`` without a memory record (see the module)."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):
        view = make_array(arr)(context, builder, value=args[0])
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        view.parent = cgutils.get_null_value(view.parent.type)
        return view._getvalue()

    return arr(arr), codegen
