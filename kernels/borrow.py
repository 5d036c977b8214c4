"""Borrowed arrays: the same data without a reference count, for the inner loops.

Every array a compiled function binds (a namedtuple field, an argument of an inlined function, a
slice) takes a reference, and each reference is an atomic increment and decrement.  Numba's
reference-count pruner removes most of them, but not reliably: in the step loop of the condensed
model it left some 25 pairs per state derivative, and an atomic costs as much as many of the
step's floating-point operations (the measured share of the step: docs/speed.md, "Borrowed
arrays").

``borrowed(x)`` returns ``x`` (an array, or a tuple of arrays such as a ModalModel) with the
reference-count slots emptied.  Reference counting on an empty slot is a test and a return, not
an atomic.  The caller must keep the owner alive while the borrowed value is used: the drivers
borrow what their own caller passed in (model, workspace, state), which outlives the call.  A
borrowed array must never be returned to Python: it has no owner to hand over.
"""
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


def _without_meminfo(context, builder, ty, value):
    if isinstance(ty, types.Array):
        array = context.make_array(ty)(context, builder, value=value)
        array.meminfo = cgutils.get_null_value(array.meminfo.type)
        array.parent = cgutils.get_null_value(array.parent.type)
        return array._getvalue()
    if isinstance(ty, types.BaseTuple):
        for i, member in enumerate(ty.types):
            item = _without_meminfo(context, builder, member, builder.extract_value(value, i))
            value = builder.insert_value(value, item, i)
        return value
    return value


@intrinsic
def borrowed(typingctx, x):
    def codegen(context, builder, signature, args):
        return _without_meminfo(context, builder, signature.args[0], args[0])
    return x(x), codegen
