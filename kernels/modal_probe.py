"""The probe's deflections per L from a modal state y = (q1, q2, q1', q2') (the free end of a
cantilever, the midpoint of a pinned beam: kernels/model.py's probe vectors), for the batch
loop and the lane loop alike."""
from .accelerate import jit
from .model import mode_counts


@jit(inline="always")
def lateral_probe(model, y):
    """u2 / L: the lateral deflection, linear in q2."""
    n1, n2, _ = mode_counts(model)
    pu2 = model.probe_u2
    u2 = 0.0
    for j in range(n2):
        u2 += pu2[j] * y[n1 + j]
    return u2


@jit(inline="always")
def axial_probe(model, y):
    """u1 / L: the axial deflection, with the shortening of the stretch coordinates (HDV)."""
    n1, n2, _ = mode_counts(model)
    pu1, pq = model.probe_u1, model.probe_u1_quadratic
    u1 = 0.0
    for j in range(n1):
        u1 += pu1[j] * y[j]
    for j in range(n2):
        for m in range(n2):
            u1 -= 0.5 * pq[j, m] * y[n1 + j] * y[n1 + m]
    return u1
