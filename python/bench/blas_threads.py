"""The BLAS-thread measurement of docs/performance.md ("OpenBLAS threads"):
n coupled swimmers side by side, 20a apart along z (the paper's swimmer,
full FCM level, unbounded), fixed steps of T/1000. With a checkpoint path,
the first run steps through the straight start's initial layer (WARM steps)
and writes the state there; later runs restore it, so what a process spends
is STEPS steps of the settled beat. Prints the particle count and the wall
and CPU seconds per step. Run it under OPENBLAS_NUM_THREADS=1 and =2 in turn.

    OPENBLAS_NUM_THREADS=2 PYTHONPATH=build/python \\
        python3 python/bench/blas_threads.py N STEPS [CHECKPOINT [WARM]]
"""

import os
import sys
import time

import magswim as ms

n = int(sys.argv[1]) if len(sys.argv) > 1 else 2
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 50
checkpoint = sys.argv[3] if len(sys.argv) > 3 else None
warm = int(sys.argv[4]) if len(sys.argv) > 4 else 300
swimmer_params, field_params = ms.Dimensionless().to_params()
swimmers = [ms.Swimmer(swimmer_params) for _ in range(n)]
for k, s in enumerate(swimmers):
    s.place((0.0, 0.0, 20.0 * k))
field = ms.Field(field_params)
run = ms.Stepper(swimmers, field, tol=0)  # fixed steps of T/1000: the same work for any threads
if checkpoint and os.path.exists(checkpoint):
    run.checkpoint_read(checkpoint)
elif checkpoint:
    run.advance(warm * field.period / 1000)
    run.checkpoint_write(checkpoint)
    sys.exit(0)
w0, c0 = time.perf_counter(), time.process_time()
for _ in range(steps):
    run.step()
wall, cpu = time.perf_counter() - w0, time.process_time() - c0
print(f"swimmers = {n}\nparticles = {run.n_particles}\nsteps = {steps}\n"
      f"wall_s_per_step = {wall / steps:.6g}\ncpu_s_per_step = {cpu / steps:.6g}")
