"""A damper study from Python, notebook style: the worked study of docs/studies.md
(the reference bicycle's front and rear quadratic dampers and front spring, 128 Sobol
designs on a class-C road at 80 km/h) run from Python, its results read into pandas,
its Pareto front of comfort against road holding found, and the trade-off drawn with
matplotlib.

    pip install "./python[test]"
    python examples/python/damper_study.py        # -> docs/figures/python/damper_pareto.png
"""

# %% Setup
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import jounce  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
study = jounce.Study(ROOT / "docs/studies/dampers_class_c.toml")
print(study)

# %% Run it (every core; the GIL is released, Ctrl-C stops after the running batch)
out = Path(os.environ.get("JOUNCE_RESULTS", "/tmp/jounce_damper_study.csv"))
out.unlink(missing_ok=True)
print(study.run(out))

# %% Read the table
frame = study.results(out, as_frame=True)
ok = frame[frame["error"].fillna("") == ""]
comfort = ok["wk_rms.driver"].to_numpy()  # [m/s²] Wk r.m.s. at the driver's seat
holding = ok["tire_dynamic.max"].to_numpy()  # [-] dynamic tire load r.m.s. / static, worse axle


# %% The Pareto front (both minimised): sort by comfort, keep each design that holds the
# road better than every design before it.
def pareto(x, y):
    order = np.lexsort((y, x))
    front, best = [], np.inf
    for i in order:
        if y[i] < best:
            front.append(i)
            best = y[i]
    return np.array(front)


front = pareto(comfort, holding)
print(f"{len(front)} of {len(ok)} designs are non-dominated")

# %% Draw it
fig, ax = plt.subplots(figsize=(8, 5.5), dpi=100)
sc = ax.scatter(comfort, holding, c=ok["front.damper.c"], cmap="viridis", norm=matplotlib.colors.LogNorm(), s=22)
ax.plot(comfort[front], holding[front], "-o", color="#d55e00", mfc="none", ms=9, label="Pareto front")
fig.colorbar(sc, ax=ax, label="front damper c [N·s²/m²]")
ax.set_xlabel("comfort: Wk r.m.s. at the driver's seat [m/s²]")
ax.set_ylabel("road holding: dynamic tire load r.m.s. / static")
ax.set_title(f"Damper study from Python: {len(ok)} designs, class-C road, 80 km/h")
ax.grid(alpha=0.3)
ax.legend()
# (JOUNCE_FIGURE: somewhere else, as the test that runs this script asks.)
target = Path(os.environ.get("JOUNCE_FIGURE", ROOT / "docs/figures/python/damper_pareto.png"))
target.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(target, metadata={"Software": None})
print(f"-> {target}")
