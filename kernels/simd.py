"""Lane vectors: W float64 values, one per scene, that every operation treats lane by lane.
(kernels/elastica.py puts a beam's quadrature points in the lanes instead.)

Two Numba types let the scalar kernels (kernels/motion.py, elastic.py, stages.py), written once
for numbers, run W scenes at a time unchanged:

- ``LaneVector(W)``, an LLVM ``<W x double>``.  ``+ - * /`` (and their in-place forms) and unary
  ``-`` of two lane vectors, or of a lane vector and a number (the number in every lane), and
  ``math.sqrt`` are each one packed instruction (``vaddpd``, ``vmulpd`` on ymm registers with
  AVX2), so the vectorization does not hang on LLVM's auto-vectorizers, which give up on the
  step's short loops over arrays they cannot prove apart.  A number unifies with a lane vector,
  so a sum started at ``0.0`` becomes a lane vector when one is added to it.  ``math.cos`` and
  ``math.sin`` of a lane vector call the scalar function on each lane (the same bits), and
  :func:`total` sums its lanes in order.
- ``LaneArray(W, ndim)``, the lanes of a C-contiguous float64 array whose last axis is the lane
  axis (``a[i, lane]``), seen as an ``ndim``-array of lane vectors: ``x[i]`` (ndim 1) or
  ``x[k, j]`` (ndim 2) loads or stores the vector of row i, ``x[i:j]`` is a view (no step).
  It holds a raw pointer: no reference count, and the caller keeps the owner alive
  (kernels/borrow.py's rule).  Indices are non-negative and unchecked, as everywhere in the
  kernels (``boundscheck=False``).

Each lane's result is the IEEE operation of its two operands, the same bits as the scalar
operation: no fast-math flags, so no contraction into FMA and no reassociation
(kernels/accelerate.py).  The branches of the scalar kernels on a value that is per scene are
written with :func:`any_nonzero` and :func:`where_nonzero`, which are the plain test and choice
for numbers and lane by lane for lane vectors.

The functions :func:`add` ... :func:`splat`, :func:`load` and :func:`store` are the same
operations by name, on 2-D lane arrays and the width sentinel ``lanes = (0,) * W``.
"""
import math
import operator

from llvmlite import ir
from numba import types
from numba.core import cgutils, ir_utils
from numba.cpython import slicing
from numba.extending import (intrinsic, lower_builtin, lower_cast, models, register_model,
                             type_callable)

from .accelerate import jit

_I32 = ir.IntType(32)


class LaneVector(types.Type):
    """W float64 lanes, one per scene."""

    def __init__(self, width):
        self.width = width
        super().__init__(name=f"LaneVector({width})")

    def unify(self, typingctx, other):
        if isinstance(other, types.Number) and not isinstance(other, types.Complex):
            return self
        return None


class LaneArray(types.Type):
    """An ndim-array of W-lane vectors over the rows of a float64 array (lane axis last)."""

    def __init__(self, width, ndim):
        self.width = width
        self.ndim = ndim
        super().__init__(name=f"LaneArray({width}, {ndim})")


@register_model(LaneVector)
class _LaneVectorModel(models.PrimitiveModel):
    def __init__(self, dmm, fe_type):
        super().__init__(dmm, fe_type, ir.VectorType(ir.DoubleType(), fe_type.width))


@register_model(LaneArray)
class _LaneArrayModel(models.StructModel):
    def __init__(self, dmm, fe_type):
        members = [("data", types.CPointer(types.float64)),
                   ("shape", types.UniTuple(types.intp, fe_type.ndim))]
        super().__init__(dmm, fe_type, members)


def _real(ty):
    return isinstance(ty, types.Number) and not isinstance(ty, types.Complex)


def _as_vector(context, builder, ty, value, width):
    """The <width x double> of a lane vector, or of a number in every lane."""
    if isinstance(ty, LaneVector):
        return value
    scalar = context.cast(builder, value, ty, types.float64)
    vector = ir.Constant(ir.VectorType(ir.DoubleType(), width), ir.Undefined)
    for i in range(width):
        vector = builder.insert_element(vector, scalar, _I32(i))
    return vector


@lower_cast(types.Number, LaneVector)
def _number_to_lanes(context, builder, fromty, toty, value):
    return _as_vector(context, builder, fromty, value, toty.width)


# --- arithmetic ------------------------------------------------------------------------------

def _binary_type(a, b):
    """The lane vector type of a binary operation on a and b, or None."""
    widths = {t.width for t in (a, b) if isinstance(t, LaneVector)}
    if len(widths) != 1 or not all(isinstance(t, LaneVector) or _real(t) for t in (a, b)):
        return None
    return LaneVector(widths.pop())


def _register_binary(operations, instruction):
    def codegen(context, builder, signature, args):
        width = signature.return_type.width
        x, y = (_as_vector(context, builder, t, v, width) for t, v in zip(signature.args, args))
        return getattr(builder, instruction)(x, y)

    for operation in operations:
        @type_callable(operation)
        def _typer(context):
            return _binary_type

        for pair in ((LaneVector, LaneVector), (LaneVector, types.Number),
                     (types.Number, LaneVector)):
            lower_builtin(operation, *pair)(codegen)


_register_binary((operator.add, operator.iadd), "fadd")
_register_binary((operator.sub, operator.isub), "fsub")
_register_binary((operator.mul, operator.imul), "fmul")
_register_binary((operator.truediv, operator.itruediv), "fdiv")


@type_callable(operator.neg)
def _type_neg(context):
    return lambda a: a if isinstance(a, LaneVector) else None


@lower_builtin(operator.neg, LaneVector)
def _neg(context, builder, signature, args):
    # A sign flip, as the scalar unary minus compiles to.
    return builder.fneg(args[0])


@type_callable(math.sqrt)
def _type_sqrt(context):
    return lambda a: a if isinstance(a, LaneVector) else None


@lower_builtin(math.sqrt, LaneVector)
def _sqrt(context, builder, signature, args):
    # The correctly rounded root of every lane (llvm.sqrt, as math.sqrt compiles to).
    x = args[0]
    fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(x.type, [x.type]),
                                        f"llvm.sqrt.v{x.type.count}f64")
    return builder.call(fn, [x])


def _lane_by_lane(name):
    """math.<name> of a lane vector: the scalar function of each lane (llvm.<name>.f64, as
    math.<name> compiles to), so every lane has the scalar call's bits."""
    function = getattr(math, name)

    @type_callable(function)
    def _typer(context):
        return lambda a: a if isinstance(a, LaneVector) else None

    @lower_builtin(function, LaneVector)
    def _lower(context, builder, signature, args):
        x = args[0]
        double = ir.DoubleType()
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(double, [double]),
                                            f"llvm.{name}.f64")
        out = x
        for i in range(x.type.count):
            out = builder.insert_element(out, builder.call(fn, [builder.extract_element(x, _I32(i))]),
                                         _I32(i))
        return out


for _name in ("cos", "sin"):
    _lane_by_lane(_name)


@intrinsic
def total(typingctx, v):
    """The sum of the lanes of v, in lane order (((v0 + v1) + v2) + ...: the scalar loop's)."""
    if not isinstance(v, LaneVector):
        return None

    def codegen(context, builder, signature, args):
        out = builder.extract_element(args[0], _I32(0))
        for i in range(1, v.width):
            out = builder.fadd(out, builder.extract_element(args[0], _I32(i)))
        return out
    return types.float64(v), codegen


def _nonzero(context, builder, ty, value):
    """c != 0.0, lane by lane for a lane vector, NaN included (an unordered compare, as the
    scalar test)."""
    if isinstance(ty, LaneVector):
        zero = ir.Constant(value.type, [0.0] * ty.width)
    else:
        value = context.cast(builder, value, ty, types.float64)
        zero = ir.Constant(value.type, 0.0)
    return builder.fcmp_unordered("!=", value, zero)


@intrinsic
def any_nonzero(typingctx, c):
    """c != 0.0 for a number; for a lane vector, whether some lane is (NaN counts as nonzero)."""
    if not (isinstance(c, LaneVector) or _real(c)):
        return None

    def codegen(context, builder, signature, args):
        mask = _nonzero(context, builder, c, args[0])
        if not isinstance(c, LaneVector):
            return mask
        found = builder.extract_element(mask, _I32(0))
        for i in range(1, c.width):
            found = builder.or_(found, builder.extract_element(mask, _I32(i)))
        return found
    return types.boolean(c), codegen


@intrinsic
def where_nonzero(typingctx, c, a, b):
    """a where c != 0.0 (NaN included, as the scalar test), b elsewhere: lane by lane for a lane
    vector c, so that a branch on a per-scene value leaves the other lanes as they were."""
    if isinstance(c, LaneVector):
        result = _binary_type(a, b)
        if result is None or result.width != c.width:
            return None
    elif _real(c) and _real(a) and _real(b):
        result = types.float64
    else:
        return None

    def codegen(context, builder, signature, args):
        if isinstance(result, LaneVector):
            x, y = (_as_vector(context, builder, t, v, result.width)
                    for t, v in zip((a, b), args[1:]))
        else:
            x, y = (context.cast(builder, v, t, types.float64) for t, v in zip((a, b), args[1:]))
        return builder.select(_nonzero(context, builder, c, args[0]), x, y)
    return result(c, a, b), codegen


# --- lane arrays -----------------------------------------------------------------------------

@intrinsic
def lanes_of(typingctx, a, lanes):
    """The LaneArray of the float64 C-contiguous array a, whose last axis holds the W lanes of
    the sentinel ``lanes`` = (0,) * W."""
    if not (isinstance(a, types.Array) and a.dtype == types.float64 and a.layout == "C"
            and a.ndim >= 2 and isinstance(lanes, types.UniTuple)):
        return None
    result = LaneArray(lanes.count, a.ndim - 1)

    def codegen(context, builder, signature, args):
        return _lane_array_of(context, builder, a, args[0], result)
    return result(a, lanes), codegen


def _lane_array_of(context, builder, array_ty, value, result):
    array = context.make_array(array_ty)(context, builder, value=value)
    shape = cgutils.unpack_tuple(builder, array.shape, array_ty.ndim)
    lanes = cgutils.create_struct_proxy(result)(context, builder)
    lanes.data = array.data
    lanes.shape = context.make_tuple(builder, types.UniTuple(types.intp, result.ndim),
                                     shape[:result.ndim])
    return lanes._getvalue()


@intrinsic
def lane_views(typingctx, arrays, lanes):
    """The namedtuple ``arrays`` of lane-axis-last arrays as the same namedtuple of LaneArrays
    (:func:`lanes_of` of each field)."""
    if not (isinstance(arrays, types.NamedTuple) and isinstance(lanes, types.UniTuple)
            and all(isinstance(t, types.Array) and t.layout == "C" and t.ndim >= 2
                    for t in arrays.types)):
        return None
    fields = [LaneArray(lanes.count, t.ndim - 1) for t in arrays.types]
    result = types.NamedTuple(fields, arrays.instance_class)

    def codegen(context, builder, signature, args):
        values = [_lane_array_of(context, builder, t, builder.extract_value(args[0], i), f)
                  for i, (t, f) in enumerate(zip(arrays.types, fields))]
        return context.make_tuple(builder, result, values)
    return result(arrays, lanes), codegen


def _aliases_its_first_argument(lhs, args, alias_map, arg_aliases):
    """Numba's alias analysis (ir_utils.find_potential_aliases), told that a view made by a call
    aliases the call's first argument: its dead-code pass drops a store into a view that is
    never read again unless the view aliases something live (an argument, a later use)."""
    source = args[0].name
    if source in arg_aliases:
        arg_aliases.add(lhs)
        return
    alias_map.setdefault(source, set()).add(lhs)
    alias_map.setdefault(lhs, set()).add(source)


for _view in (lanes_of, lane_views):
    ir_utils.alias_func_extensions[(_view._defn.__name__, _view._defn.__module__)] = \
        _aliases_its_first_argument


def _indices(index):
    """The integer indices of a getitem/setitem index type, or None."""
    if isinstance(index, types.Integer):
        return (index,)
    if isinstance(index, types.BaseTuple) and all(isinstance(t, types.Integer) for t in index):
        return tuple(index)
    return None


def _vector_pointer(context, builder, array_ty, array, index_ty, index):
    proxy = cgutils.create_struct_proxy(array_ty)(context, builder, value=array)
    shape = cgutils.unpack_tuple(builder, proxy.shape, array_ty.ndim)
    if isinstance(index_ty, types.Integer):
        indices = [context.cast(builder, index, index_ty, types.intp)]
    else:
        indices = [context.cast(builder, builder.extract_value(index, k), t, types.intp)
                   for k, t in enumerate(index_ty)]
    row = indices[0]
    for k in range(1, array_ty.ndim):
        row = builder.add(builder.mul(row, shape[k]), indices[k])
    offset = builder.mul(row, context.get_constant(types.intp, array_ty.width))
    pointer = builder.gep(proxy.data, [offset])
    return builder.bitcast(pointer, ir.VectorType(ir.DoubleType(), array_ty.width).as_pointer())


@type_callable(operator.getitem)
def _type_getitem(context):
    def typer(a, index):
        if not isinstance(a, LaneArray):
            return None
        indices = _indices(index)
        if indices is not None and len(indices) == a.ndim:
            return LaneVector(a.width)
        if a.ndim == 1 and index == types.slice2_type:
            return a
        return None
    return typer


@lower_builtin(operator.getitem, LaneArray, types.Integer)
@lower_builtin(operator.getitem, LaneArray, types.BaseTuple)
def _getitem(context, builder, signature, args):
    array_ty, index_ty = signature.args
    pointer = _vector_pointer(context, builder, array_ty, args[0], index_ty, args[1])
    return builder.load(pointer, align=8)


@lower_builtin(operator.getitem, LaneArray, types.SliceType)
def _getslice(context, builder, signature, args):
    array_ty, slice_ty = signature.args
    proxy = cgutils.create_struct_proxy(array_ty)(context, builder, value=args[0])
    (length,) = cgutils.unpack_tuple(builder, proxy.shape, 1)
    part = context.make_helper(builder, slice_ty, args[1])
    slicing.guard_invalid_slice(context, builder, slice_ty, part)
    slicing.fix_slice(builder, part, length)
    view = cgutils.create_struct_proxy(array_ty)(context, builder)
    view.data = builder.gep(proxy.data, [builder.mul(
        part.start, context.get_constant(types.intp, array_ty.width))])
    view.shape = context.make_tuple(builder, types.UniTuple(types.intp, 1),
                                    [slicing.get_slice_length(builder, part)])
    return view._getvalue()


@type_callable(operator.setitem)
def _type_setitem(context):
    def typer(a, index, value):
        if not isinstance(a, LaneArray):
            return None
        indices = _indices(index)
        fits = isinstance(value, LaneVector) and value.width == a.width or _real(value)
        if indices is None or len(indices) != a.ndim or not fits:
            return None
        return types.none
    return typer


@lower_builtin(operator.setitem, LaneArray, types.Integer, types.Any)
@lower_builtin(operator.setitem, LaneArray, types.BaseTuple, types.Any)
def _setitem(context, builder, signature, args):
    array_ty, index_ty, value_ty = signature.args
    pointer = _vector_pointer(context, builder, array_ty, args[0], index_ty, args[1])
    builder.store(_as_vector(context, builder, value_ty, args[2], array_ty.width), pointer,
                  align=8)
    return context.get_dummy_value()


# --- the operations by name ------------------------------------------------------------------

@jit(inline="always")
def add(a, b):
    return a + b


@jit(inline="always")
def sub(a, b):
    return a - b


@jit(inline="always")
def mul(a, b):
    return a * b


@jit(inline="always")
def div(a, b):
    return a / b


@jit(inline="always")
def neg(a):
    """-a, lane by lane (a sign flip, as the scalar unary minus)."""
    return -a


@jit(inline="always")
def sqrt(a):
    """The correctly rounded square root of every lane."""
    return math.sqrt(a)


@intrinsic
def splat(typingctx, x, lanes):
    """x in every lane; ``lanes`` is the width sentinel (0,) * W."""
    if not _real(x) or not isinstance(lanes, types.UniTuple):
        return None
    result = LaneVector(lanes.count)

    def codegen(context, builder, signature, args):
        return _as_vector(context, builder, x, args[0], lanes.count)
    return result(x, lanes), codegen


@jit(inline="always")
def load(a, i, lanes):
    """Row i of the 2-D lane array a (a[i, :W]) as a lane vector."""
    return lanes_of(a, lanes)[i]


@intrinsic
def _width_of(typingctx, v):
    if not isinstance(v, LaneVector):
        return None

    def codegen(context, builder, signature, args):
        return context.get_constant_null(signature.return_type)
    return types.UniTuple(types.intp, v.width)(v), codegen


@jit(inline="always")
def store(a, i, v):
    """a[i, :W] = v."""
    view = lanes_of(a, _width_of(v))
    view[i] = v
