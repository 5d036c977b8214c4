"""Step convergence on paper example 1: RK4 at order 4, Newmark at order 2, and the two agree."""
import numpy as np

import sweepbeam as sb

OUTPUT = 0.01  # s; every run samples the same times so that histories subtract directly


def histories(integrator, per_output, variable):
    scene = sb.paper_example(1)
    return [sb.simulate(scene, "proposed", integrator=integrator, dt=OUTPUT / k, output_interval=OUTPUT)[variable].values
            for k in per_output]


def observed_orders(runs):
    """Richardson: successive differences of runs at dt, dt/2, dt/4 ... shrink by 2^order."""
    diffs = np.array([np.abs(a - b).max() for a, b in zip(runs[:-1], runs[1:])])
    return diffs, np.log2(diffs[:-1] / diffs[1:])


def test_rk4_converges_at_fourth_order():
    # The lateral probe u2 is converged to 1e-13 m already at dt = 0.5 ms (its modes are slow);
    # the axial probe u1 carries the 759 and 2277 rad/s axial modes, whose error shows the order.
    # dt = 0.5, 0.25, 0.125, 0.0625 ms: omega_max dt = 1.1 ... 0.14, before round-off (1e-15 m).
    diffs, orders = observed_orders(histories("rk4", [20, 40, 80, 160], "u1_probe"))
    assert np.all(np.abs(orders - 4.0) < 0.3), (diffs, orders)


def test_newmark_converges_at_second_order():
    diffs, orders = observed_orders(histories("newmark", [2, 4, 8, 16, 32], "u2_probe"))
    # Measured 2.00 +- 0.005: the average acceleration rule's error is a clean (omega dt)^2.
    assert np.all(np.abs(orders - 2.0) < 0.1), (diffs, orders)


def test_rk4_and_newmark_agree():
    rk4 = histories("rk4", [20], "u2_probe")[0]
    newmark = histories("newmark", [32, 64], "u2_probe")
    # Newmark's remaining error at dt/64 is (its last Richardson difference) / (2^2 - 1) ~ 1e-8 m;
    # RK4's at dt/20 is 1e-13 m.  Agreement within 3x Newmark's estimate.
    estimate = np.abs(newmark[0] - newmark[1]).max() / 3
    assert np.abs(rk4 - newmark[1]).max() < 3 * estimate
    assert np.abs(rk4 - newmark[1]).max() < 1e-7
