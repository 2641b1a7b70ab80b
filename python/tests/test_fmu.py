"""`jounce fmu` in a real FMI client: fmpy (from PyPI) validates the FMU's description,
simulates it and drives it call by call. The FMU with its road inside is `jounce
simulate` bit for bit; a parameter set through fmpy is the same change in a config; bad
inputs give an FMI error status with a message, and the FMU resets and runs again.

The FMU's binary is crates/fmu built as a cdylib (`cargo build --release -p
jounce-fmu`, which .ci/run does), found beside the jounce binary."""

import csv
import shutil
from pathlib import Path

import numpy as np
import pytest

# fmpy is in the package's `test` extra: imported, not skipped, so that a missing client
# fails the suite instead of passing it by leaving these tests out.
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from _cli import ROOT, run_cli


def export(tmp_path, name, *args):
    out = tmp_path / name
    run_cli("fmu", *args, "-o", out)
    return out


def simulated(tmp_path, *args, record):
    out = tmp_path / "sim.csv"
    run_cli("simulate", *args, "--record", ",".join(record), "-o", out)
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    data = np.array([[float(x) for x in row] for row in rows[1:]])
    return {name: data[:, k] for k, name in enumerate(head)}


def assert_bitwise(result, sim, names):
    assert np.array_equal(result["time"], sim["t"])
    for name in names:
        # The same doubles: bits, not a tolerance (NaN-free, so array_equal is bitwise
        # up to the sign of zero, which the views below also compare).
        assert np.array_equal(result[name].view(np.uint64), sim[name].view(np.uint64)), name


FULL = ["body.z", "body.pitch", "body.roll", "wheel.rear_left.z", "tire.front_right.load", "damper.rear_right.deflection"]


@pytest.mark.parametrize("version", ["3", "2"])
def test_the_fmu_validates_and_its_run_is_jounce_simulate_bit_for_bit(tmp_path, version):
    # FMI 3.0 and 2.0: one library, two descriptions, the same run.
    fmu = export(tmp_path, "full.fmu", "--model", "full", "--fmi-version", version)
    assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(fmu), validate=True)
    assert md.fmiVersion == f"{version}.0" and md.coSimulation is not None
    names = {v.name: v for v in md.modelVariables}
    # The default outputs (body, wheels, tire loads, strut travel) with the channels'
    # units and descriptions; the config's numbers as parameters with start values.
    assert names["tire.front_left.load"].causality == "output"
    assert names["tire.front_left.load"].unit == "N"
    assert names["body.pitch"].unit == "rad" and "nose-up" in names["body.pitch"].description
    assert names["front.damper.c"].causality == "parameter"
    assert float(names["front.damper.c"].start) == 3000.0
    # 5 s of the full car on the reference sine, communication step 2 ms (two internal
    # steps of 1 ms): the rows at the communication points are simulate's every other row.
    result = simulate_fmu(str(fmu), step_size=2e-3, output_interval=2e-3, stop_time=5.0, output=FULL)
    sim = simulated(tmp_path, "--model", "full", record=FULL)
    assert len(result) == 2501
    assert_bitwise(result, {k: v[::2] for k, v in sim.items()}, FULL)


def test_a_parameter_set_through_fmpy_is_the_same_change_in_a_config(tmp_path):
    fmu = export(tmp_path, "bicycle.fmu")
    names = ["body.z", "body.pitch", "damper.front.deflection"]
    start = {"front.damper.c": 1800.0, "body.mass": 1400.0}
    result = simulate_fmu(str(fmu), step_size=1e-3, output_interval=1e-3, stop_time=5.0, start_values=start, output=names)
    text = (ROOT / "crates/vehicles/presets/reference.toml").read_text()
    text = text.replace("mass = 1276.0", "mass = 1400.0", 1).replace(
        'damper = { type = "quadratic", c = 3000.0 }         # [N s^2/m^2] (chosen)',
        'damper = { type = "quadratic", c = 1800.0 }',
    )
    config = tmp_path / "changed.toml"
    config.write_text(text)
    assert_bitwise(result, simulated(tmp_path, "--config", config, record=names), names)
    # Negative control: the unchanged car is another run.
    plain = simulate_fmu(str(fmu), step_size=1e-3, output_interval=1e-3, stop_time=5.0, output=names)
    assert not np.array_equal(plain["body.pitch"], result["body.pitch"])


def test_road_inputs_follow_a_sampled_road(tmp_path):
    # The road as inputs: the sine's height at each communication point and the chord's
    # rate to the next; the run is off the one on the sine itself by the chord's error
    # only (O(h²): 6.7e-7 m on the quarter car at 1 ms, crates/fmu/tests/instance.rs).
    fmu = export(tmp_path, "quarter.fmu", "--model", "quarter", "--road", "inputs", "--outputs", "body.z,wheel.front.z")
    t = np.arange(0, 2001) * 1e-3
    z = 0.03 * np.sin(2 * np.pi * 3.0 * t)
    zdot = np.append(np.diff(z) / 1e-3, 0.0)
    signal = np.array(list(zip(t, z, zdot)), dtype=[("time", float), ("input.road.front.z", float), ("input.road.front.z_dot", float)])
    result = simulate_fmu(str(fmu), step_size=1e-3, output_interval=1e-3, stop_time=2.0, input=signal, output=["body.z", "wheel.front.z"])
    sim = simulated(tmp_path, "--model", "quarter", "--t-end", "2", record=["body.z", "wheel.front.z"])
    d = np.abs(result["body.z"] - sim["body.z"]).max()
    assert 0 < d < 2e-6, d
    assert np.abs(result["wheel.front.z"] - sim["wheel.front.z"]).max() < 2e-5


class Client:
    """An FMU driven call by call, its log kept."""

    def __init__(self, fmu, tmp_path):
        self.md = read_model_description(str(fmu))
        self.dir = extract(str(fmu), unzipdir=str(tmp_path / "unzipped"))
        self.log = []

        def log(env, status, category, message):
            self.log.append((status, message.decode()))

        self.callback = log
        self.slave = FMU3Slave(
            guid=self.md.instantiationToken,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="test",
        )
        self.slave.instantiate(logMessage=self.callback)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}

    def start(self):
        self.slave.enterInitializationMode(startTime=0.0)
        self.slave.exitInitializationMode()

    def steps(self, n, t0=0.0, h=1e-3):
        for k in range(n):
            self.slave.doStep(currentCommunicationPoint=t0 + k * h, communicationStepSize=h)
        return self.slave.getFloat64([self.vr["body.z"]])[0]

    def close(self):
        self.slave.terminate()
        self.slave.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def test_bad_inputs_give_an_error_status_with_a_message_and_the_fmu_resets(tmp_path):
    fmu = export(tmp_path, "quarter.fmu", "--model", "quarter", "--road", "inputs")
    c = Client(fmu, tmp_path)
    c.start()
    c.slave.setFloat64([c.vr["input.road.front.z"]], [0.01])
    raised = c.steps(100)
    assert raised > 0
    # A NaN road height: fmi3Error, and the logger says which input and why.
    with pytest.raises(FMICallException, match="status 3"):
        c.slave.setFloat64([c.vr["input.road.front.z"]], [float("nan")])
    assert any(s == 3 and "input.road.front.z = NaN" in m for s, m in c.log), c.log
    # A communication step that is not whole internal steps.
    with pytest.raises(FMICallException, match="status 3"):
        c.slave.doStep(currentCommunicationPoint=0.1, communicationStepSize=1.5e-3)
    assert any("whole number" in m for _, m in c.log)
    # Reset: a run from the start again, the same as the first.
    c.slave.reset()
    c.start()
    c.slave.setFloat64([c.vr["input.road.front.z"]], [0.01])
    assert c.steps(100) == raised
    # A parameter past RK4's stability bound at 1 ms (a tire 10⁴ times stiffer): the
    # end of initialization fails with the bound in the message; a reset recovers.
    c.slave.reset()
    c.slave.setFloat64([c.vr["front.tire.stiffness"]], [2.28e9])
    c.slave.enterInitializationMode(startTime=0.0)
    with pytest.raises(FMICallException, match="status 3"):
        c.slave.exitInitializationMode()
    assert any("stability bound" in m for _, m in c.log), c.log
    c.slave.reset()
    c.start()
    c.slave.setFloat64([c.vr["input.road.front.z"]], [0.01])
    assert c.steps(100) == raised
    # A saved state, restored, repeats the steps after it.
    state = c.slave.getFMUState()
    after = c.steps(50, t0=0.1)
    c.slave.setFMUState(state)
    assert c.steps(50, t0=0.1) == after
    c.slave.freeFMUState(state)
    c.close()


def test_an_fmi2_fmu_reports_a_refused_parameter_through_its_logger(tmp_path):
    # FMI 2.0's logger is a printf-style variadic callback: the reason arrives whole.
    fmu = export(tmp_path, "quarter2.fmu", "--model", "quarter", "--fmi-version", "2")
    messages = []

    def logger(env, instance, status, category, message):
        messages.append((status, message.decode()))

    with pytest.raises(FMICallException, match="fmi2ExitInitializationMode"):
        simulate_fmu(str(fmu), stop_time=0.1, start_values={"front.tire.stiffness": 2.28e9}, logger=logger)
    assert any(s == 3 and "stability bound" in m for s, m in messages), messages
    # The same FMU with the exported tire runs.
    assert len(simulate_fmu(str(fmu), step_size=1e-3, output_interval=1e-3, stop_time=0.1)) == 101
