"""Lane vectors: W float64 values, one per scene, that every operation treats lane by lane.

A lane vector is a ``UniTuple(float64, W)`` in Numba's types (W comes from the operands, so it
is fixed at compile time) and becomes an LLVM ``<W x double>`` inside each operation: the
operations below emit one packed instruction for all lanes (``vaddpd``, ``vmulpd`` on ymm
registers with AVX2), so the vectorization does not depend on LLVM's auto-vectorizers, which
give up on the step's short loops over arrays they cannot prove apart.  Each lane's result is
the IEEE operation of its two operands, the same bits as the scalar operation: no fast-math
flags, so no contraction into FMA and no reassociation (kernels/accelerate.py).

Lane arrays are C-contiguous 2-D float64 arrays with the lane axis innermost, ``a[i, lane]``;
:func:`load` and :func:`store` move row i as one vector.  The sentinel ``lanes`` that fixes W
where no operand does is ``(0,) * W`` (:func:`splat`, :func:`load`).
"""
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

_I32 = ir.IntType(32)


def _width(ty):
    return ty.count if isinstance(ty, types.UniTuple) else None


def _is_lanes(ty):
    return isinstance(ty, types.UniTuple) and ty.dtype == types.float64


def _to_vector(context, builder, ty, value, width):
    """An LLVM <width x double> of a lane vector, or a scalar in every lane."""
    vector = ir.Constant(ir.VectorType(ir.DoubleType(), width), ir.Undefined)
    if not _is_lanes(ty):
        value = context.cast(builder, value, ty, types.float64)
    for i in range(width):
        item = builder.extract_value(value, i) if _is_lanes(ty) else value
        vector = builder.insert_element(vector, item, _I32(i))
    return vector


def _to_lanes(context, builder, lanes_ty, vector):
    value = cgutils.get_null_value(context.get_value_type(lanes_ty))
    for i in range(lanes_ty.count):
        value = builder.insert_value(value, builder.extract_element(vector, _I32(i)), i)
    return value


def _binary(name):
    def typer(typingctx, a, b):
        width = _width(a) or _width(b)
        if width is None or not all(_is_lanes(t) or isinstance(t, types.Number) for t in (a, b)):
            return None
        if _width(a) and _width(b) and _width(a) != _width(b):
            return None
        lanes_ty = types.UniTuple(types.float64, width)

        def codegen(context, builder, signature, args):
            x = _to_vector(context, builder, a, args[0], width)
            y = _to_vector(context, builder, b, args[1], width)
            return _to_lanes(context, builder, lanes_ty, getattr(builder, name)(x, y))
        return lanes_ty(a, b), codegen
    typer.__name__ = name
    return intrinsic(typer)


add = _binary("fadd")
sub = _binary("fsub")
mul = _binary("fmul")
div = _binary("fdiv")


def _unary(operation, doc):
    def typer(typingctx, a):
        if not _is_lanes(a):
            return None

        def codegen(context, builder, signature, args):
            return _to_lanes(context, builder, a,
                             operation(builder, _to_vector(context, builder, a, args[0], a.count)))
        return a(a), codegen
    typer.__doc__ = doc
    return intrinsic(typer)


def _llvm_sqrt(builder, x):
    fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(x.type, [x.type]),
                                        f"llvm.sqrt.v{x.type.count}f64")
    return builder.call(fn, [x])


neg = _unary(lambda builder, x: builder.fneg(x),
             "-a, lane by lane (a sign flip, as the scalar unary minus).")
sqrt = _unary(_llvm_sqrt, "The correctly rounded square root of every lane (llvm.sqrt, as "
                          "math.sqrt compiles to).")


@intrinsic
def where_nonzero(typingctx, c, a, b):
    """a in the lanes where c != 0.0 (NaN included, as the scalar test), b elsewhere."""
    if not (_is_lanes(c) and _is_lanes(a) and _is_lanes(b)) or not c.count == a.count == b.count:
        return None

    def codegen(context, builder, signature, args):
        width = c.count
        cv, av, bv = (_to_vector(context, builder, t, v, width) for t, v in zip((c, a, b), args))
        zero = ir.Constant(cv.type, [0.0] * width)
        return _to_lanes(context, builder, a,
                         builder.select(builder.fcmp_unordered("!=", cv, zero), av, bv))
    return a(c, a, b), codegen


@intrinsic
def splat(typingctx, x, lanes):
    """x in every lane; ``lanes`` is the width sentinel (0,) * W."""
    if not isinstance(x, types.Number) or not isinstance(lanes, types.UniTuple):
        return None
    lanes_ty = types.UniTuple(types.float64, lanes.count)

    def codegen(context, builder, signature, args):
        return _to_lanes(context, builder, lanes_ty,
                         _to_vector(context, builder, x, args[0], lanes.count))
    return lanes_ty(x, lanes), codegen


def _row_pointer(context, builder, array_ty, array, row, width):
    arr = context.make_array(array_ty)(context, builder, value=array)
    shape = cgutils.unpack_tuple(builder, arr.shape, 2)
    strides = cgutils.unpack_tuple(builder, arr.strides, 2)
    item = cgutils.get_item_pointer2(context, builder, arr.data, shape, strides, array_ty.layout,
                                     [row, context.get_constant(types.intp, 0)])
    return builder.bitcast(item, ir.VectorType(ir.DoubleType(), width).as_pointer())


def _lane_array(ty):
    return (isinstance(ty, types.Array) and ty.ndim == 2 and ty.dtype == types.float64
            and ty.layout == "C")


@intrinsic
def load(typingctx, a, i, lanes):
    """Row i of the lane array a (a[i, :W]) as a lane vector."""
    if not _lane_array(a) or not isinstance(i, types.Integer) or not isinstance(
            lanes, types.UniTuple):
        return None
    lanes_ty = types.UniTuple(types.float64, lanes.count)

    def codegen(context, builder, signature, args):
        row = context.cast(builder, args[1], i, types.intp)
        pointer = _row_pointer(context, builder, a, args[0], row, lanes.count)
        return _to_lanes(context, builder, lanes_ty, builder.load(pointer, align=8))
    return lanes_ty(a, i, lanes), codegen


@intrinsic
def store(typingctx, a, i, v):
    """a[i, :W] = v."""
    if not _lane_array(a) or not isinstance(i, types.Integer) or not _is_lanes(v):
        return None

    def codegen(context, builder, signature, args):
        row = context.cast(builder, args[1], i, types.intp)
        pointer = _row_pointer(context, builder, a, args[0], row, v.count)
        builder.store(_to_vector(context, builder, v, args[2], v.count), pointer, align=8)
        return context.get_dummy_value()
    return types.none(a, i, v), codegen
