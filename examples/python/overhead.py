"""The cost of a Python call against the CLI, for the reference case (bicycle, RK4 at
1 ms, 0-5 s, 5001 rows x 49 channels): `jounce.simulate` in this process, the solver's
own wall time inside it, and `jounce simulate` as a process writing its CSV.

    JOUNCE_BIN=target/release/jounce python examples/python/overhead.py
"""
import subprocess, time, statistics, os, jounce
car = jounce.car("reference")
def t(f, n):
    xs=[]
    for _ in range(n):
        s=time.perf_counter(); f(); xs.append(time.perf_counter()-s)
    return statistics.median(xs)*1e3, min(xs)*1e3
py = t(lambda: jounce.simulate(car), 50)
py_preset = t(lambda: jounce.simulate("reference"), 50)
wall = statistics.median([jounce.simulate(car).stats["wall_time_s"] for _ in range(20)])*1e3
cli = t(lambda: subprocess.run([os.environ["JOUNCE_BIN"], "simulate", "-o", "/tmp/jounce_overhead.csv"], check=True), 20)
cli_null = t(lambda: subprocess.run([os.environ["JOUNCE_BIN"], "simulate", "-o", "/dev/null"], check=True), 20)
print(f"python simulate(car): median {py[0]:.2f} ms (min {py[1]:.2f})")
print(f"python simulate('reference'): median {py_preset[0]:.2f} ms")
print(f"solver wall time inside: {wall:.2f} ms")
print(f"cli simulate -o file: median {cli[0]:.2f} ms (min {cli[1]:.2f}); -o /dev/null {cli_null[0]:.2f} ms")
