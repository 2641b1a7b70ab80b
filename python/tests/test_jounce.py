"""The Python package against the command line: the same cars, the same rows bit for
bit, the same study tables byte for byte; errors that name the key; arrays that cannot
dangle; the GIL released and Ctrl-C honoured."""

import csv
import gc
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import jounce

from _cli import ROOT, cli, run_cli  # noqa: E402


def test_simulate_of_the_reference_case_is_the_cli_csv_bit_for_bit(tmp_path):
    out = tmp_path / "reference.csv"
    run_cli("simulate", "-o", out)
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    run = jounce.simulate("reference")
    assert list(run.names) == rows[0]
    cli_data = np.array([[float(v) for v in r] for r in rows[1:]])
    assert cli_data.shape == run.data.shape == (5001, len(rows[0]))
    # Shortest round-trip decimal text parses back to the same double: equal means bitwise.
    assert np.array_equal(cli_data.view(np.uint64), run.data.view(np.uint64))
    # Negative control: a different step is a different trace.
    other = jounce.simulate("reference", dt=5e-4)
    assert not np.array_equal(other["body.z"][::2], run["body.z"])


def test_a_car_from_a_file_a_string_a_dict_and_a_preset_is_one_car(tmp_path):
    text = jounce.car("reference").to_toml()
    path = tmp_path / "car.toml"
    path.write_text(text)
    import tomllib  # Python 3.11+: the test machine's

    cars = [jounce.car(path), jounce.car(str(path)), jounce.car(text), jounce.car(tomllib.loads(text)), jounce.Car.preset("reference")]
    z = [jounce.simulate(c, t_end=1.0)["body.z"] for c in cars]
    for other in z[1:]:
        assert np.array_equal(z[0], other)


def test_a_wrong_key_or_value_raises_a_config_error_naming_it():
    d = {"body": {"mass": 1276.0}}
    with pytest.raises(jounce.ConfigError) as e:
        jounce.car(d)
    assert "missing field" in str(e.value)
    text = jounce.car("reference").to_toml().replace("stiffness = 30570.0", "stifness = 30570.0", 1)
    with pytest.raises(jounce.ConfigError) as e:
        jounce.car(text)
    assert "stifness" in str(e.value) and e.value.key == "front.spring.stifness"
    # A dict names the key by its whole path too (it has no text to point into).
    import tomllib

    d = tomllib.loads(jounce.car("reference").to_toml())
    d["body"]["mas"] = d["body"].pop("mass")
    with pytest.raises(jounce.ConfigError) as e:
        jounce.car(d)
    assert e.value.key == "body.mas" and "unknown field `mas`" in str(e.value)
    text = jounce.car("reference").to_toml().replace("mass = 1276.0", "mass = -5.0", 1)
    with pytest.raises(jounce.ConfigError) as e:
        jounce.car(text)
    assert e.value.key == "body.mass" and e.value.value == "-5" and "positive" in e.value.reason
    with pytest.raises(jounce.ConfigError):
        jounce.car(Path("/nonexistent/car.toml"))
    assert issubclass(jounce.ConfigError, jounce.JounceError)
    with pytest.raises(jounce.SolverError):
        jounce.simulate("reference", dt=0.0)
    # A solver the case does not know is the call's own argument, not a study's key.
    with pytest.raises(jounce.SolverError) as e:
        jounce.simulate("reference", solver="euler")
    assert e.value.key == "solver" and e.value.value == "euler"


def test_arrays_are_read_only_views_of_an_array_numpy_owns():
    run = jounce.simulate("reference", t_end=1.0)
    col = run["body.z"]
    assert not col.flags.writeable and not run.data.flags.writeable
    with pytest.raises(ValueError):
        col[0] = 1.0
    assert np.shares_memory(col, run.data)
    kept = col.copy()
    del run
    gc.collect()
    # The view keeps its buffer alive: nothing dangles once the run is gone.
    assert np.array_equal(col, kept)


def test_pandas_frame_when_pandas_is_there():
    pd = pytest.importorskip("pandas")
    frame = jounce.simulate("reference", t_end=0.5).to_pandas()
    assert isinstance(frame, pd.DataFrame) and frame.index.name == "t" and "body.z" in frame.columns


def test_modes_frf_validate_ride_and_roads():
    m = jounce.modes("reference")
    assert len(m) == 4
    # The CLI's `jounce modes` prints f_n to four decimals: the same modes.
    printed = run_cli("modes").stdout.splitlines()
    f_cli = [float(l.split()[0]) for l in printed if l and not l.startswith("#") and l.split()[0][0].isdigit()]
    assert [round(x["f_n_hz"], 4) for x in m] == f_cli
    # The reference car's quadratic dampers have no damping at rest: refused, unless asked.
    with pytest.raises(jounce.SolverError) as e:
        jounce.frf("reference")
    assert "no damping at rest" in str(e.value) and e.value.key == "allow_undamped"
    r = jounce.frf("reference", f_min=1.0, f_max=20.0, n=50, allow_undamped=True)
    assert r["f_hz"].shape == (50,) and r["body.z"].shape == (50,) and r["units"]["tire.front.load"] == "N/m"
    # Below the body's bounce the body follows the road: transmissibility → 1, and its phase
    # lags by less than the rear road's own delay (τ = wheelbase/v = 0.155 s: 360°·f·τ).
    low = jounce.frf("reference", f_min=0.01, f_max=0.02, n=2, allow_undamped=True)
    lag = -np.angle(low["body.z"][0], deg=True)
    assert abs(abs(low["body.z"][0]) - 1.0) < 1e-3 and 0 < lag < 360 * 0.01 * 2.578 / (60 / 3.6)
    # A seat's acceleration is −ω² times the height of its point (here the CG: body.z).
    r = jounce.frf("reference", f_min=1.0, f_max=5.0, n=3, seats=[("cg", 0.0, 0.0)], allow_undamped=True)
    w = 2 * np.pi * r["f_hz"]
    assert np.allclose(r["seat cg acceleration"], -(w**2) * r["body.z"], rtol=1e-12, atol=0)
    checks = jounce.validate("reference")
    assert checks and all(c["passed"] for c in checks), [c["id"] for c in checks if not c["passed"]]
    assert {c["status"] for c in checks} == {"pass"}, "the reference car: every check applies and runs"
    metrics = jounce.ride("reference", seats=[("driver", 0.5, 0.0)], t_end=5.0)
    assert set(metrics["seats"]) == {"driver"} and set(metrics["tires"]) == {"front", "rear"}
    assert metrics["seats"]["driver"]["wk_rms"] > 0
    # ISO 8608 class C: Gd(n0) = 256e-6 m³; σ² = Gd·n0²·(1/n_min − 1/n_max) over the
    # generated band 0.011–2.83 cycles/m, 2.32e-4 m² (σ = 15.2 mm).
    x, z = jounce.iso8608("C", 1000.0, seed=3)
    assert x.shape == z.shape and x[0] == 0.0
    var = 256e-6 * 0.1**2 * (1 / 0.011 - 1 / 2.83)
    assert abs(np.var(z) / var - 1) < 0.05, np.var(z) / var
    with pytest.raises(jounce.ConfigError):
        jounce.iso8608("Z", 100.0)


def test_a_road_written_by_the_cli_reads_back_and_its_psd_is_the_class(tmp_path):
    # `jounce road` writes a class-C road; read back, its Welch PSD lies on ISO 8608's
    # Gd(n): 1000 m at 5 cm in 2048-sample (102 m) windows, half overlapping, average ~18
    # periodograms, a scatter of ~24 % per bin. Measured: mean ratio 0.991 over the band,
    # bins 0.70-1.17; asserted within 5 % and [0.5, 1.6].
    text = jounce.car("reference").to_toml()
    text = text[: text.index("[road")] + '[road.left]\ntype = "iso8608"\nclass = "C"\nlength = 1000.0\nseed = 5\n'
    cfg = tmp_path / "car.toml"
    cfg.write_text(text)
    out = tmp_path / "road.csv"
    run_cli("road", "--config", cfg, "-o", out)
    x, z = jounce.read_road(out)
    assert x[0] == 0.0 and x.shape == z.shape
    n, g = jounce.psd(z, x[1] - x[0], segment=2048)
    band = (n > 0.05) & (n < 2.0)
    ratio = g[band] / jounce.iso8608_psd("C", n[band])
    assert abs(np.mean(ratio) - 1) < 0.05 and np.all((ratio > 0.5) & (ratio < 1.6)), (np.mean(ratio), ratio.min(), ratio.max())
    # Negative control: class D is four times class C, and the road is not that.
    assert abs(np.mean(g[band] / jounce.iso8608_psd("D", n[band])) - 0.25) < 0.05
    with pytest.raises(jounce.ConfigError) as e:
        jounce.read_road(tmp_path / "missing.csv")
    assert e.value.key == "path"


def test_help_gives_units_and_conventions():
    doc = jounce.simulate.__doc__
    assert "[s]" in doc and "deviations from static" in doc
    assert "SI" in jounce.__doc__ and "pushes its anchors apart" in jounce.__doc__


def small_study(tmp_path: Path, n: int = 8) -> Path:
    text = (ROOT / "docs/studies/dampers_class_c.toml").read_text()
    text = text.replace("t_end = 20.0", "t_end = 4.0").replace("length = 500.0", "length = 150.0").replace("n = 128", f"n = {n}")
    path = tmp_path / "study.toml"
    path.write_text(text)
    return path


def test_a_study_runs_resumes_shards_and_reads_like_the_cli(tmp_path):
    study = small_study(tmp_path)
    s = jounce.Study(study)
    assert len(s) == 8 and s.factors == ["front.damper.c", "rear.damper.c", "front.spring.stiffness"]
    ours = tmp_path / "ours.csv"
    assert s.run(ours, threads=2) == {"total": 8, "skipped": 0, "ran": 8, "failed": 0}
    cli_out = tmp_path / "cli.csv"
    run_cli("study", "run", study, "-o", cli_out)
    assert ours.read_bytes() == cli_out.read_bytes()
    assert ours.with_suffix(".parquet").read_bytes() == cli_out.with_suffix(".parquet").read_bytes()
    # Resume: a second run finds every design done.
    assert s.run(ours)["skipped"] == 8
    # Shards: each runs its own designs.
    half = tmp_path / "half.csv"
    assert s.run(half, shard=(2, 2))["total"] == 4
    assert list(jounce.read_results(half)["design"]) == [1, 3, 5, 7]
    table = s.results(ours)
    assert list(table) == ["design", *s.factors, *s.outputs, "error"]
    assert np.array_equal(table["front.damper.c"], s.points[:, 0])
    assert all(e is None for e in table["error"])
    pd = pytest.importorskip("pandas")
    assert isinstance(s.results(ours, as_frame=True), pd.DataFrame)
    # A design a controller of the cluster would send twice is refused.
    with pytest.raises(jounce.StudyError):
        s.write_results(s.run_designs([0]) * 2, tmp_path / "twice.csv")


def test_a_search_runs_like_the_cli_and_reads_as_a_study(tmp_path):
    study = tmp_path / "search.toml"
    study.write_text(
        textwrap.dedent(
            """
            outputs = ["wk_rms.driver", "tire_dynamic.max"]
            [case]
            model = "quarter"
            t_end = 1.5
            skip = 0.2
            [[seats]]
            name = "driver"
            x = 0.0
            [[factors]]
            key = "front.damper.c"
            range = [500.0, 8000.0]
            scale = "log"
            [optimizer]
            type = "nsga2"
            population = 6
            generations = 2
            seed = 3
            minimize = ["wk_rms.driver", "tire_dynamic.max"]
            """
        )
    )
    s = jounce.Study(study)
    ours = tmp_path / "ours.csv"
    gens = s.optimize(ours, threads=2)
    assert [g["generation"] for g in gens] == [0, 1, 2] and gens[-1]["evaluations"] == 18
    assert all(g["hypervolume"] > 0 for g in gens)
    cli_out = tmp_path / "cli.csv"
    run_cli("study", "optimize", study, "-o", cli_out, "--threads", "1")
    assert ours.read_bytes() == cli_out.read_bytes()
    assert ours.with_suffix(".parquet").read_bytes() == cli_out.with_suffix(".parquet").read_bytes()
    # Every evaluation is a row, read as any study's table is.
    table = s.results(ours)
    assert list(table["design"]) == list(range(18))
    # A rerun resumes every generation from the file.
    assert all(g["resumed"] == 6 for g in s.optimize(ours))


SEARCH_ON_ROADS = """
outputs = ["mean:wk_rms.driver", "max:tire_dynamic.max"]
[case]
model = "quarter"
t_end = 1.5
skip = 0.2
speed_kmh = 80.0
[case.road]
left = { type = "iso8608", class = "C", length = 100.0, seed = 1 }
[[seats]]
name = "driver"
x = 0.0
[[factors]]
key = "front.damper.c"
range = [500.0, 8000.0]
scale = "log"
[scenarios]
vary = [{ key = "road.left.seed", values = [1, 2] }]
check = [{ key = "road.left.seed", values = [3] }]
[optimizer]
type = "nsga2"
population = 6
generations = 2
seed = 3
minimize = ["mean:wk_rms.driver", "max:tire_dynamic.max"]
"""


def test_a_search_evaluated_on_a_dask_cluster_is_the_cli_search_byte_for_byte(tmp_path):
    distributed = pytest.importorskip("distributed")
    from jounce.dask import optimize_study

    study = tmp_path / "search.toml"
    study.write_text(SEARCH_ON_ROADS)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            gens = optimize_study(study, client, tmp_path / "dask.csv", batch=4)
    assert [g["evaluations"] for g in gens] == [6, 12, 18]
    cli_out = tmp_path / "cli.csv"
    run_cli("study", "optimize", study, "-o", cli_out)
    for tail in ["", ".convergence.csv", ".check.csv"]:
        ours, theirs = Path(str(tmp_path / "dask.csv") + tail), Path(str(cli_out) + tail)
        assert ours.read_bytes() == theirs.read_bytes(), tail
    assert (tmp_path / "dask.parquet").read_bytes() == cli_out.with_suffix(".parquet").read_bytes()


def test_a_search_evaluator_that_raises_stops_the_search_with_its_exception(tmp_path):
    study = tmp_path / "search.toml"
    study.write_text(SEARCH_ON_ROADS)
    s = jounce.Study(study)
    calls = []

    def flaky(designs, check):
        calls.append(len(designs))
        if len(calls) == 2:
            raise RuntimeError("worker lost")
        return s.evaluate(designs, check)

    with pytest.raises(RuntimeError, match="worker lost"):
        s.optimize(tmp_path / "flaky.csv", evaluator=flaky)
    # Generation 0 was saved: the rerun on this machine's threads resumes it, to the
    # bytes of an uninterrupted search.
    gens = s.optimize(tmp_path / "flaky.csv")
    assert [g["resumed"] for g in gens] == [6, 0, 0]
    s.optimize(tmp_path / "whole.csv")
    assert (tmp_path / "flaky.csv").read_bytes() == (tmp_path / "whole.csv").read_bytes()
    # A failed design crosses with its kind; an unknown kind is refused by name.
    outputs, kind, message = s.evaluate([[-100.0]])[0]
    assert outputs is None and kind == "infeasible" and "front.damper.c" in message, message
    assert s.evaluate([[900.0]])[0][1:] == (None, None)
    with pytest.raises(jounce.StudyError, match="outcome\\[0\\].kind"):
        s.optimize(tmp_path / "bad.csv", evaluator=lambda d, c: [(None, "oops", "x")] * len(d))
    with pytest.raises(jounce.StudyError, match="designs\\[0\\]"):
        s.evaluate([[1.0, 2.0]])


def test_the_dask_recipe_on_a_local_cluster_is_the_cli_table_byte_for_byte(tmp_path):
    distributed = pytest.importorskip("distributed")
    from jounce.dask import run_study

    text = textwrap.dedent(
        """
        outputs = ["wk_rms.driver", "tire_dynamic.max", "strut_rms.max"]
        [case]
        model = "bicycle"
        t_end = 3.0
        skip = 0.5
        [[seats]]
        name = "driver"
        x = 0.5
        [[factors]]
        key = "front.damper.c"
        range = [500.0, 6000.0]
        scale = "log"
        [[factors]]
        key = "rear.damper.c"
        range = [500.0, 6000.0]
        scale = "log"
        [sampling]
        type = "sobol"
        n = 200
        seed = 7
        """
    )
    study = tmp_path / "dask.toml"
    study.write_text(text)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            out = run_study(study, client, tmp_path / "dask.csv", batch=16)
    cli_out = tmp_path / "cli.csv"
    run_cli("study", "run", study, "-o", cli_out)
    assert Path(out).read_bytes() == cli_out.read_bytes()
    assert Path(out).with_suffix(".parquet").read_bytes() == cli_out.with_suffix(".parquet").read_bytes()
    assert len(jounce.read_results(out)["design"]) == 200


def test_the_gil_is_released_while_rust_runs():
    ticks = 0
    done = threading.Event()

    def work():
        # About a second of work (TSIT45 at a tight tolerance over 300 s).
        jounce.simulate("reference", model="full", solver="tsit45", rtol=1e-10, t_end=300.0, dt=0.05)
        done.set()

    t = threading.Thread(target=work)
    start = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    elapsed = time.perf_counter() - start
    # A run holding the GIL would leave this thread no turn until it ended (one tick).
    assert elapsed > 0.3 and ticks > 50, (elapsed, ticks)


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process")
@pytest.mark.parametrize("what", ["simulate", "study"])
def test_ctrl_c_stops_a_long_run_cleanly(tmp_path, what):
    if what == "simulate":
        # BDF, a row a simulated second: about 100 s of work, a few rows a millisecond.
        code = "import jounce; print('go', flush=True); jounce.simulate('reference', model='full', solver='bdf', t_end=1e5, dt=1.0)"
    else:
        study = small_study(tmp_path, n=4096)
        code = f"import jounce; s = jounce.Study({str(study)!r}); print('go', flush=True); s.run({str(tmp_path / 'r.csv')!r}, batch=64)"
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "go"
    time.sleep(1.0)
    sent = time.perf_counter()
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    stopped = time.perf_counter() - sent
    assert p.returncode != 0 and "KeyboardInterrupt" in err, err
    # Within a batch's time (a study) or 50 ms of polling (a run), not at the end of the run.
    assert stopped < 10.0, stopped
    if what == "study":
        # The batches done before the signal were saved.
        assert (tmp_path / "r.csv").exists()


def test_the_example_damper_study_runs_and_its_figure_is_committed(tmp_path):
    pytest.importorskip("matplotlib")
    pytest.importorskip("pandas")
    env = dict(os.environ, JOUNCE_FIGURE=str(tmp_path / "pareto.png"), JOUNCE_RESULTS=str(tmp_path / "r.csv"))
    p = subprocess.run([sys.executable, str(ROOT / "examples/python/damper_study.py")], env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "pareto.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # Its run is the worked study's committed table, byte for byte.
    assert (tmp_path / "r.csv").read_bytes() == (ROOT / "docs/studies/dampers_class_c.csv").read_bytes()
    assert (ROOT / "docs/figures/python/damper_pareto.png").is_file()
    assert "non-dominated" in p.stdout


def test_a_run_past_the_end_of_a_sampled_road_is_refused():
    # 100 m of road at 60 km/h (16.7 m/s) lasts 6 s for the front tire: 4 s runs, 20 s is
    # refused by simulate and by ride alike (past its end the road would be flat).
    text = jounce.car("reference").to_toml()
    text = text[: text.index("[road")] + '[road.left]\ntype = "iso8608"\nclass = "C"\nlength = 100.0\nseed = 5\n'
    car = jounce.car(text)
    assert len(jounce.simulate(car, t_end=4.0)) == 4001
    for call in (lambda: jounce.simulate(car, t_end=20.0), lambda: jounce.ride(car, t_end=20.0)):
        with pytest.raises(jounce.SolverError, match="runs from station 0 m to 100 m, but the run reaches"):
            call()


def test_a_load_case_is_the_cli_run_bit_for_bit(tmp_path):
    text = jounce.car("reference").to_toml() + textwrap.dedent(
        """
        [[load_case]]
        name = "laden"
        payload = [{ mass = 300.0, x = -2.0 }]
        """
    )
    path = tmp_path / "car.toml"
    path.write_text(text)
    base = jounce.car(path)
    assert base.load_cases == ["design", "laden"]
    laden = base.with_load_case("laden")
    out = tmp_path / "laden.csv"
    run_cli("simulate", "--config", path, "--load-case", "laden", "--t-end", "1", "-o", out)
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    cli_data = np.array([[float(v) for v in r] for r in rows[1:]])
    run = jounce.simulate(laden, t_end=1.0)
    assert np.array_equal(cli_data.view(np.uint64), run.data.view(np.uint64))
    # The load case's statics are in its info, and the design load's run differs.
    assert "load case `laden` (+300 kg)" in laden.info()
    assert "load case" not in base.info()
    assert not np.array_equal(jounce.simulate(base, t_end=1.0)["damper.rear.force"], run["damper.rear.force"])
    with pytest.raises(jounce.ConfigError) as e:
        base.with_load_case("boat")
    assert e.value.key == "load" and "design, laden" in str(e.value)


def test_a_config_seat_rides_on_its_cushion():
    # A [[seat]] of the car: reported first, with its SEAT value (seat over floor Wk
    # r.m.s.), beside the body's point asked for, which has none.
    text = jounce.Car.preset("reference").to_toml() + (
        '\n[[seat]]\nname = "cushion"\nx = 0.5\nmass = 15.0\nstiffness = 45000.0\n'
        "damping = 600.0\noccupant = { mass = 45.0 }\n"
    )
    metrics = jounce.ride(text, seats=[("floor", 0.5, 0.0)], t_end=5.0)
    assert list(metrics["seats"]) == ["cushion", "floor"]
    seat, floor = metrics["seats"]["cushion"], metrics["seats"]["floor"]
    assert abs(seat["seat_value"] - seat["wk_rms"] / floor["wk_rms"]) < 1e-12
    assert floor["seat_value"] is None, "a point of the body has no SEAT value"
    with pytest.raises(jounce.JounceError):
        jounce.ride(text, seats=[("cushion", 0.5, 0.0)], t_end=2.0)


def test_the_case_guards_a_python_run_as_the_cli_does():
    # The stiff preset's 2.8-kHz top-mount mode: RK4 at 1 ms is beyond its stability
    # bound (1.6362e-4 s), refused before it starts as `jounce simulate` refuses it,
    # instead of "the state blew up"; allow_unstable runs it (and it does blow up).
    with pytest.raises(jounce.SolverError, match="stability bound") as e:
        jounce.simulate("stiff", t_end=0.5)
    assert "1.6362e-4 s" in str(e.value)
    with pytest.raises(jounce.SolverError, match="blew up"):
        jounce.simulate("stiff", t_end=0.5, allow_unstable=True)
    # The bound's own step runs.
    assert jounce.simulate("stiff", t_end=0.05, dt=1.5e-4).data.shape[0] > 300
    # Errors in the call's own words.
    with pytest.raises(jounce.ConfigError) as e:
        jounce.simulate("reference", model="ful")
    assert e.value.key == "model" and e.value.value == "ful"
    with pytest.raises(jounce.SolverError) as e:
        jounce.simulate("reference", solver="rk45")
    assert e.value.key == "solver"


def test_the_case_records_the_channels_asked_for():
    # One option of the case (`record`), the same in a study file's [case] and the CLI's
    # --record: t first, then the channels named, bit for bit the full run's columns.
    full = jounce.simulate("reference", t_end=0.5)
    some = jounce.simulate("reference", t_end=0.5, record=["body.pitch", "body.z"])
    assert some.names == ("t", "body.pitch", "body.z")
    for n in some.names:
        assert np.array_equal(some[n].view(np.uint64), full[n].view(np.uint64))
    none = jounce.simulate("reference", t_end=0.5, record="none")
    assert none.data.shape == (0, 0) and none.stats["steps"] == full.stats["steps"]
    # Negative control: a channel the model does not have is refused, naming the key.
    with pytest.raises(jounce.ConfigError) as e:
        jounce.simulate("reference", t_end=0.5, record=["body.roll"])
    assert e.value.key == "record" and e.value.value == "body.roll"


def test_the_api_has_no_traps():
    # Presets by the names Rust has; a path with `=` in it is a path, not TOML.
    assert jounce.Car.presets() == ["reference", "stiff"]
    with pytest.raises(jounce.ConfigError) as e:
        jounce.car("/nonexistent/a=b.toml")
    assert "cannot read" in str(e.value)
    # numpy integers are integers (a count is not refused as a float), numpy floats floats.
    a = jounce.simulate("reference", t_end=np.float64(0.5), dt=np.float64(1e-3), record=["body.z"])
    b = jounce.simulate("reference", t_end=0.5, record=["body.z"])
    assert np.array_equal(a.data, b.data)
    d = tomllib_loads(jounce.car("reference").to_toml())
    d["road"]["left"]["amplitude"] = np.float64(0.03)
    assert np.array_equal(jounce.simulate(d, t_end=0.5)["body.z"], jounce.simulate("reference", t_end=0.5)["body.z"])
    # Keywords a Python user writes: car=, road_class=.
    assert jounce.simulate(car="reference", t_end=0.2).data.shape[0] == 201
    x, z = jounce.iso8608(road_class="C", length=100.0, seed=np.int64(3))
    assert len(x) == len(z) > 100
    # ride() on the quarter car with its defaults: the CG, as `jounce ride`.
    m = jounce.ride("reference", model="quarter", corner="rear", t_end=3.0)
    assert list(m["seats"]) == ["cg"] and list(m["tires"]) == ["rear"]


def tomllib_loads(text):
    import tomllib

    return tomllib.loads(text)


def test_one_error_shape_for_a_car_a_study_a_road_file_and_a_dict(tmp_path):
    """Every refused input raises with the same fields — key (dotted), value, reason,
    unit, file, line — as tests/errors.rs checks the Rust errors (one ParamError)."""
    fields = ("key", "value", "reason", "unit", "file", "line")
    text = jounce.car("reference").to_toml().replace("[body]\n", "[body]\nmas = 1.0\n", 1)
    assert "mas = 1.0" in text
    car = tmp_path / "car.toml"
    car.write_text(text)
    line = text.splitlines().index("mas = 1.0") + 1
    with pytest.raises(jounce.ConfigError) as e:
        jounce.Car.from_file(str(car))
    assert (e.value.key, e.value.file, e.value.line) == ("body.mas", str(car), line)
    # The same key in a dict: no file, no line.
    import tomllib

    d = tomllib.loads(text)
    with pytest.raises(jounce.ConfigError) as e:
        jounce.car(d)
    assert e.value.key == "body.mas" and e.value.line is None
    # A value out of range carries its unit.
    with pytest.raises(jounce.ConfigError) as e:
        jounce.car(jounce.car("reference").to_toml().replace("mass = 1276.0", "mass = -5.0", 1))
    assert (e.value.key, e.value.value, e.value.unit) == ("body.mass", "-5", "kg")
    # A study file.
    study = tmp_path / "s.toml"
    study.write_text('[case]\nt_end = 2.0\n[[factors]]\nkey = "front.damper.c"\nvaluez = [1.0]\n')
    with pytest.raises(jounce.StudyError) as e:
        jounce.Study(study)
    assert e.value.key.endswith("valuez") and e.value.file == str(study) and e.value.line == 5
    # A road file.
    road = tmp_path / "road.csv"
    road.write_text("station [m],z [m]\n0,0\n1,abc\n")
    with pytest.raises(jounce.ConfigError) as e:
        jounce.read_road(road)
    assert (e.value.key, e.value.value, e.value.file, e.value.line) == ("z [m]", "abc", str(road), 3)
    # A call's keyword (a case dict).
    with pytest.raises(jounce.SolverError) as e:
        jounce.simulate("reference", dt=-1e-3)
    assert e.value.key == "dt" and e.value.value == "-0.001"
    for err in (e.value,):
        assert all(hasattr(err, f) for f in fields)
    # The negative control: a good file raises nothing.
    car.write_text(jounce.car("reference").to_toml())
    assert jounce.Car.from_file(str(car))


def test_the_metric_names_are_the_cli_s_and_a_study_s():
    """ride()'s keys are the metric table's names (`jounce outputs`), the JSON's and a
    study's; the strut's compression and rebound peaks are among them."""
    names = {m["name"]: m for m in jounce.outputs()}
    assert names["strut_compression"]["unit"] == "m" and names["strut_compression"]["of"] == "struts"
    m = jounce.ride("reference", t_end=3.0)
    for kind in ("seats", "rotations", "tires", "struts"):
        for item in m[kind].values():
            assert {k for k, v in names.items() if v["of"] == kind} <= set(item), (kind, item)
    s = m["struts"]["front"]
    assert s["strut_peak"] == max(s["strut_compression"], s["strut_rebound"])


def test_an_opencrg_surface_reads_as_its_grid_and_its_tracks():
    sample = Path(__file__).resolve().parents[2] / "tests" / "data" / "opencrg" / "handmade_banked.crg"
    u, v, z = jounce.read_crg(sample)
    assert z.shape == (len(u), len(v)) == (23, 7)
    # The banked sample at u = 3: its grid is 0 at both edges and its banking 0.022, so
    # the edges stand at ±0.022 · 1.5 = ±0.033 m (to 1e-12 m).
    stations, heights = jounce.read_crg(sample, v=1.5)
    assert len(stations) == 23 and stations[0] == 0.0
    assert abs(heights[3] - 0.033) < 1e-12 and abs(z[3, -1] - 0.033) < 1e-12
    _, right = jounce.read_crg(sample, v=-1.5)
    assert abs(right[3] + 0.033) < 1e-12
    with pytest.raises(jounce.ConfigError, match="no_such.crg"):
        jounce.read_crg(sample.parent / "no_such.crg")
