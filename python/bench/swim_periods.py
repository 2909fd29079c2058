"""The Python side of the overhead measurement in docs/performance.md
("Python"): the scene of `examples/swim` at its defaults (the paper's
swimmer, full FCM level, unbounded, adaptive steps at tol = 3e-5), run for
exactly P periods; prints the last period's U as swim does, and the wall
time the loop spent outside the C library's stepping (the loop's time less
the stepper's own profile total, which times the same calls from inside),
per period and relative to it. Compare with

    swim --quiet --periods=P --min-periods=P --converge=1e-12

which runs the same P periods in C.

    PYTHONPATH=build/python python3 python/bench/swim_periods.py P
"""

import sys
import time

import magswim as ms

periods = int(sys.argv[1]) if len(sys.argv) > 1 else 5
swimmer_params, field_params = ms.Dimensionless().to_params()
swimmer, field = ms.Swimmer(swimmer_params), ms.Field(field_params)
swimmer.place()
run = ms.Stepper(swimmer, field)  # the library's defaults: full level, tol = 3e-5
T, L, omega = field.period, swimmer.length, field_params.omega
x = [0.0]
t0 = time.perf_counter()
for p in range(1, periods + 1):
    run.advance(p * T)
    x.append(swimmer.sphere_centre[0])
loop = time.perf_counter() - t0
inside = run.profile()["total"]
print(f"U = {(x[-2] - x[-1]) / (T * L * omega):.7f}\nperiods = {periods}\nsteps = {run.steps}")
print(f"python_s_per_period = {(loop - inside) / periods:.3g}\n"
      f"python_share = {(loop - inside) / inside:.3g}")
