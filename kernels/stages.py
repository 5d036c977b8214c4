"""The state derivative of one stage of the four-stage steps (kernels/integrators.rk4_step and
kernels/exponential.etd_step), which both call it once, in a loop over the stages."""
from .accelerate import jit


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
