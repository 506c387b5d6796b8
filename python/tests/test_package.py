"""The Python package against the Rust crates: the same bits as `ftc run` and the Rust
controller, fracal against closed forms, robodyn's invariants, errors with the CLI's message."""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import fonftsm_ftc as ftc

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "paper" / "faults_on_reference.toml"


def ftc_binary() -> pathlib.Path:
    """The release `ftc` of this checkout (built when missing), or `$FTC`."""
    if "FTC" in os.environ:
        return pathlib.Path(os.environ["FTC"])
    exe = ROOT / "target" / "release" / "ftc"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "--locked", "-p", "ftc-cli"], cwd=ROOT, check=True)
    return exe


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    """`ftc run` of 1 s of the §6.4 scenario started on the reference, every sample traced."""
    out = tmp_path_factory.mktemp("cli")
    subprocess.run(
        [str(ftc_binary()), "run", str(SCENARIO), "--set", "simulation.horizon=1", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    result = json.loads((out / "result.json").read_text())
    names = (out / "trace.csv").read_text().splitlines()[0].split(",")
    trace = np.loadtxt(out / "trace.csv", delimiter=",", skiprows=1)
    return result, dict(zip(names, trace.T))


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def test_a_run_is_the_cli_run_bit_for_bit(cli_run):
    result, columns = cli_run
    r = ftc.run(SCENARIO, set={"simulation.horizon": 1})
    assert r.id == result["id"]
    assert r.metrics == result["metrics"]  # floats read back exactly: the same bits
    assert r.divergence == result.get("divergence")
    t = r.trace["t"]
    assert np.array_equal(bits(t), bits(columns["t"]))
    for j in range(3):
        assert np.array_equal(bits(r.trace["q"][:, j]), bits(columns[f"q{j + 1}"]))
        assert np.array_equal(bits(r.trace["tau"][:, j]), bits(columns[f"tau{j + 1}"]))


@pytest.mark.parametrize(
    "name", ["section_6_2.toml", "faults.toml", "two_dof.toml", "harness_check.toml", "on_reference.toml"]
)
def test_every_shipped_scenario_runs_as_the_cli(name, tmp_path):
    """0.3 s of each shipped scenario: the result's id, metrics and divergence as `ftc run`'s."""
    path = ROOT / "scenarios" / "paper" / name
    subprocess.run(
        [str(ftc_binary()), "run", str(path), "--set", "simulation.horizon=0.3", "--out", str(tmp_path)],
        check=True,
        capture_output=True,
    )
    cli = json.loads((tmp_path / "result.json").read_text())
    r = ftc.run(path, set={"simulation.horizon": 0.3}, trace=False)
    assert (r.id, r.metrics, r.divergence) == (cli["id"], cli["metrics"], cli.get("divergence"))


def test_a_dict_and_toml_text_run_as_the_file():
    a = ftc.run(SCENARIO, set={"simulation.horizon": 0.2}, trace=False)
    b = ftc.run_toml(SCENARIO.read_text(), set={"simulation.horizon": 0.2}, trace=False)
    c = ftc.run(a.result["scenario"], trace=False)
    assert a.metrics == b.metrics == c.metrics
    assert a.trace == {}


def test_the_controller_is_the_rust_controller_bit_for_bit(cli_run):
    result, columns = cli_run
    spec = result["scenario"]["controller"]
    c = ftc.Controller(spec, "puma560-akb-explicit", 1e-3)
    n = len(columns["t"])
    for k in range(n):
        t = columns["t"][k]
        q = np.array([columns[f"q{j}"][k] for j in (1, 2, 3)])
        qd = np.array([columns[f"qd{j}"][k] for j in (1, 2, 3)])
        qr, qdr, qddr = ftc.reference_paper(t)
        tau = c.control(k, q, qd, qr, qdr, qddr)
        want = np.array([columns[f"tau{j}"][k] for j in (1, 2, 3)])
        assert np.array_equal(bits(tau), bits(want)), f"sample {k}"


def test_errors_carry_the_cli_message():
    with pytest.raises(ftc.FtcError, match=r"`controller.alpha`.*NaN: must be in \(0, 1\).*override"):
        ftc.run(SCENARIO, set={"controller.alpha": float("nan")})
    with pytest.raises(ftc.FtcError, match="not a regular file"):
        ftc.run(ROOT / "scenarios")
    with pytest.raises(ftc.FtcError, match="unknown field"):
        ftc.run_toml("[controller]\nlaw = 'computed_torque'\nkp = 1\nkd = 2\nbogus = 3\n")


def test_a_fractional_integral_matches_its_closed_form():
    alpha, h = 0.5, 1e-3
    t = np.arange(2001) * h
    for backend in ("full", "soe"):
        op = ftc.Operator("integral", alpha, h, method="trapezoid", backend=backend, capacity=4000)
        y = op.run(t)
        exact = t ** (1 + alpha) / math.gamma(2 + alpha)  # the trapezoid rule is exact for linear f
        assert np.max(np.abs(y - exact)) < 1e-10 * np.max(exact)


def test_run_is_step_by_step_and_takes_channels():
    x = np.column_stack([np.sin(np.arange(500) * 0.01), np.cos(np.arange(500) * 0.01)])
    a = ftc.Operator("caputo", 0.3, 0.01, channels=2, method="quadratic")
    b = ftc.Operator("caputo", 0.3, 0.01, channels=2, method="quadratic")
    whole = a.run(x)
    stepped = np.array([b.step(row) for row in x])
    assert whole.shape == x.shape
    assert np.array_equal(bits(whole), bits(stepped))
    with pytest.raises(ftc.FtcError, match="channels"):
        a.run(np.zeros((3, 5)))


def test_mittag_leffler_on_arrays():
    x = np.linspace(-5, 2, 15)
    assert np.allclose(ftc.mittag_leffler(1.0, 1.0, x), np.exp(x), rtol=1e-13)
    assert np.allclose(ftc.mittag_leffler(2.0, 1.0, -(x**2)), np.cos(x), rtol=1e-10, atol=1e-13)
    z = np.array([[0.5j, -1 + 1j]])
    e = ftc.mittag_leffler(1.0, 1.0, z)
    assert e.shape == z.shape and np.allclose(e, np.exp(z), rtol=1e-13)


def test_models_keep_their_invariants_on_batches():
    rng = np.random.default_rng(2018)
    for name in ("puma560-akb-explicit", "twolink-feng2002", "puma560-akb-mdh-6dof"):
        m = ftc.Model(name)
        q = rng.uniform(-2, 2, size=(20, m.dof))
        qd = rng.uniform(-1, 1, size=(20, m.dof))
        qdd = rng.uniform(-1, 1, size=(20, m.dof))
        mm = m.mass_matrix(q)
        assert mm.shape == (20, m.dof, m.dof)
        assert np.allclose(mm, np.transpose(mm, (0, 2, 1)), atol=1e-12)
        assert np.all(np.linalg.eigvalsh(mm) > 0)
        tau = m.inverse_dynamics(q, qd, qdd)
        assert np.allclose(m.forward_dynamics(q, qd, tau), qdd, atol=1e-9)
        one = m.mass_matrix(q[0])
        assert np.array_equal(one, mm[0])
    with pytest.raises(ftc.FtcError, match="3 joints"):
        ftc.Model("puma560-akb-explicit").gravity(np.zeros(2))
    with pytest.raises(ftc.FtcError):
        ftc.Model("no-such-model")


CAMPAIGN = """
name = "two-gains"
[model]
name = "puma560-akb-explicit"
[trajectory]
kind = "paper"
[controller]
law = "computed_torque"
kp = 400.0
kd = 40.0
[initial_state]
q = [0.0, 0.0, 0.0]
[simulation]
ts = 1e-3
horizon = 0.2
[sweep]
[[sweep.vary]]
key = "controller.kp"
values = [400.0, 900.0]
[sweep.monte_carlo]
runs = 2
seed = 7
[[sweep.monte_carlo.draws]]
keys = ["model.plant.inertia_scale"]
distribution = { kind = "uniform", low = 0.9, high = 1.1 }
array = 3
"""


def test_a_sweep_is_the_cli_sweep(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(CAMPAIGN)
    records = ftc.sweep(path, threads=2)
    assert [r["index"] for r in records] == [0, 1, 2, 3]
    assert {r["controller.kp"] for r in records} == {400.0, 900.0}
    assert all(r["rmse_1"] > 0 for r in records)
    out = tmp_path / "cli"
    subprocess.run([str(ftc_binary()), "sweep", str(path), "--out", str(out)], check=True, capture_output=True)
    cli = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    full = ftc.sweep(path, results=True)
    assert [r["metrics"] for r in full] == [r["metrics"] for r in cli]
    assert [r["id"] for r in full] == [r["id"] for r in cli]
    # Resuming a directory the CLI wrote computes nothing new and gives the same runs.
    again = ftc.sweep(path, out=out, results=True)
    assert [r["metrics"] for r in again] == [r["metrics"] for r in cli]
    with pytest.raises(ftc.FtcError, match="sweep.vary"):
        bad = tmp_path / "bad.toml"
        bad.write_text(CAMPAIGN.replace('key = "controller.kp"', 'key = "controller.kp"\nwhat = 1'))
        ftc.sweep(bad)


def test_records_make_a_dataframe(tmp_path):
    pd = pytest.importorskip("pandas")
    path = tmp_path / "c.toml"
    path.write_text(CAMPAIGN)
    frame = ftc.records_frame(ftc.sweep(path))
    assert isinstance(frame, pd.DataFrame) and len(frame) == 4
    assert frame.groupby("controller.kp")["rmse_1"].count().tolist() == [2, 2]
