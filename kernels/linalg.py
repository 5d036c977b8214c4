"""Small dense linear algebra that allocates nothing (Newton steps inside the Newmark loop)."""
from .accelerate import jit


@jit
def solve_in_place(a, b):
    """Solve a x = b by Gaussian elimination with partial pivoting; x overwrites b, a is destroyed.

    Returns False when the matrix is numerically singular (a zero pivot), so the caller can flag
    the scene instead of propagating garbage.
    """
    n = b.shape[0]
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        if big == 0.0 or big != big:
            return False
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
            b[k], b[p] = b[p], b[k]
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            factor = a[i, k] * inv
            if factor != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= factor * a[k, j]
                b[i] -= factor * b[k]
    for k in range(n - 1, -1, -1):
        s = b[k]
        for j in range(k + 1, n):
            s -= a[k, j] * b[j]
        b[k] = s / a[k, k]
    return True
