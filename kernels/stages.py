"""The four-stage steps' shared parts: the state derivative of a stage, RK4's stages and its
update.  kernels/integrators.rk4_step runs :func:`rk4_stages` for one scene; kernels/lanes.py
runs the same function on lane arrays (kernels/simd.py) for W scenes at once;
kernels/exponential.etd_step calls :func:`stage_derivative` in its own stages and
:func:`rk4_update` for the condensed axial slots."""
from .accelerate import jit
from .model import mode_counts


@jit(inline="always")
def stage_derivative(derivative, model, k, y, stage, c_a, c_b, ws):
    """The derivative of stage k (0-3) at y (k = 0) or at ``stage``, into ws.stage1 ... stage4,
    at the stage's time: the step's start, its middle twice, its end (the memo slots that
    kernels/drive.drive_of_step filled).  Returns (that state, its derivative)."""
    if k == 0:
        x, out = y, ws.stage1
    elif k == 1:
        x, out = stage, ws.stage2
    elif k == 2:
        x, out = stage, ws.stage3
    else:
        x, out = stage, ws.stage4
    at = 2 * ((k + 1) // 2)
    spin = ws.spin
    derivative(model, x, spin[3 + at], spin[4 + at], c_a, c_b, ws, out, spin[9 + at],
               spin[10 + at])
    return x, out


@jit(inline="always")
def rk4_update(y, i, dt, d1, d2, d3, d4):
    """y[i] after an RK4 step of dt with the stage derivatives d1 ... d4."""
    y[i] += dt / 6.0 * (d1[i] + 2.0 * d2[i] + 2.0 * d3[i] + d4[i])


@jit(inline="always")
def rk4_stages(derivative, model, y, dt, c_a, c_b, ws):
    """One RK4 step of y by dt, the step's spin rates and base loads already in ws.spin;
    ``derivative`` is called as kernels/integrators.dynamic_state_derivative."""
    stage = ws.stage_state
    n1, n2, _ = mode_counts(model)
    n = 2 * (n1 + n2)
    # One call of the derivative in a loop over the stages, not four calls: Numba copies and
    # re-types the whole inlined IR of a callee at each of its call sites, and four sites of the
    # condensed derivative made a specialized loop's compilation several minutes long.
    for k in range(4):
        _, out = stage_derivative(derivative, model, k, y, stage, c_a, c_b, ws)
        if k < 3:
            h = dt if k == 2 else 0.5 * dt
            for i in range(n):
                stage[i] = y[i] + h * out[i]
    for i in range(n):
        rk4_update(y, i, dt, ws.stage1, ws.stage2, ws.stage3, ws.stage4)
