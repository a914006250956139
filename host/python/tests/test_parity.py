"""The package against the command line: the same numbers, bit for bit, for the same
settings (the JSON's floats are shortest round-trip text, so parsing them gives the
very doubles the library computed)."""

import numpy as np
import pytest

import vibro

# Measurements of the run itself (wall-clock times, the process's peak memory): the
# only fields that differ between two identical runs.
TIMING = {"wall_seconds", "seconds", "pilot_seconds", "path_steps_per_second",
          "peak_memory_bytes"}


def assert_same(py, cli, where="result"):
    """Every key and value equal, arrays element for element (as float64 bits)."""
    if isinstance(cli, dict):
        assert isinstance(py, dict), where
        keys = set(cli) - TIMING
        assert set(py) - TIMING == keys, where
        for k in keys:
            assert_same(py[k], cli[k], f"{where}.{k}")
    elif isinstance(py, np.ndarray):
        expected = np.array(cli, dtype=py.dtype)
        assert py.shape == expected.shape, where
        if py.dtype == np.float64:
            assert np.array_equal(py.view(np.uint64), expected.view(np.uint64)), where
        else:
            assert np.array_equal(py, expected), where
    elif isinstance(cli, list):
        assert len(py) == len(cli), where
        for i, (p, c) in enumerate(zip(py, cli)):
            assert_same(p, c, f"{where}[{i}]")
    elif isinstance(cli, float):
        assert isinstance(py, float) and py.hex() == cli.hex(), f"{where}: {py!r} != {cli!r}"
    else:
        assert py == cli, where


SIM = dict(paths=24, time=300.0, burn=50.0, seed=7, joint_bins=12)
SIM_FLAGS = ["--paths", "24", "--time", "300.0", "--burn", "50.0", "--seed", "7"]


def test_simulate_is_the_cli_bit_for_bit(cli):
    py = vibro.simulate(r=0.7, **SIM)
    ref = cli.json("simulate", "--r", "0.7", *SIM_FLAGS, "--joint-bins", "12", "--format", "json")
    assert_same(py, ref)
    energy = py["histograms"]["energy"]
    assert energy["edges"].shape == (101,) and energy["density"].shape == (100,)
    assert energy["counts"].dtype == np.int64
    assert py["histograms"]["joint"]["density"].shape == (12, 12)
    assert py["paths"]["mean_energy"].shape == (24,)
    assert py["mean_energy"]["stderr"] > 0


def test_simulate_outputs_scheme_and_tol_are_the_cli(cli):
    py = vibro.simulate(scheme="euler", outputs=["mean_energy", "moments"], **SIM)
    ref = cli.json(
        "simulate", "--scheme", "euler", "--outputs", "mean_energy,moments",
        *SIM_FLAGS, "--joint-bins", "12", "--format", "json",
    )
    assert_same(py, ref)
    assert "histograms" not in py and list(py["sim"]["outputs"]) == ["mean_energy", "moments"]
    py = vibro.simulate(tol=0.05, paths=16, seed=3)
    ref = cli.json("simulate", "--tol", "0.05", "--paths", "16", "--seed", "3", "--format", "json")
    assert_same(py, ref)


def test_compare_is_the_cli_bit_for_bit(cli):
    py = vibro.compare(theory="paper", r=0.8, paths=16, time=200.0, burn=50.0)
    ref = cli.json(
        "compare", "--theory", "paper", "--r", "0.8", "--paths", "16", "--time", "200.0",
        "--burn", "50.0", "--format", "json",
    )
    assert_same(py, ref)
    py = vibro.compare(theory="exact", exact_tol=1e-3, paths=8, time=100.0, burn=20.0)
    ref = cli.json(
        "compare", "--theory", "exact", "--exact-tol", "1e-3", "--paths", "8", "--time",
        "100.0", "--burn", "20.0", "--format", "json",
    )
    assert_same(py, ref)
    assert_same(vibro.Model(theory="exact", tol=1e-3).compare(paths=8, time=100.0, burn=20.0), ref)


@pytest.mark.parametrize("theory", ["paper", "corrected", "exact"])
def test_stats_is_the_cli_bit_for_bit(cli, theory):
    py = vibro.stats(r=0.8, eps=0.05, theory=theory)
    ref = cli.json("stats", "--r", "0.8", "--eps", "0.05", "--theory", theory, "--format", "json")
    assert_same(py, ref)
    for key in ["mean_energy", "mean_displacement", "velocity_variance", "impact_rate"]:
        assert py[key] > 0


@pytest.mark.parametrize("kind", ["energy", "displacement", "velocity"])
@pytest.mark.parametrize("theory", ["paper", "exact"])
def test_pdf_is_the_cli_bit_for_bit(cli, kind, theory):
    x = np.linspace(0.0, 0.6, 7) if kind != "velocity" else np.linspace(-0.6, 0.6, 7)
    x[3] = 0.1 + 1e-17 * 3  # a value whose text needs all 17 digits
    py = vibro.pdf(kind, x, r=0.6, theory=theory)
    at = ",".join(repr(float(v)) for v in x)
    ref = cli.json("pdf", kind, "--r", "0.6", "--theory", theory, "--at", at, "--format", "json")
    assert_same(py, np.array(ref["pdf"]))
    assert_same(vibro.Model(r=0.6, theory=theory).params, ref["params"])


def test_joint_pdf_takes_pairs_and_is_the_cli(cli):
    pairs = np.array([[0.0, 0.1], [0.2, -0.3], [0.5, 0.5]])
    py = vibro.pdf("joint", pairs, theory="paper")
    ref = cli.json("pdf", "joint", "--theory", "paper", "--at", "0.0:0.1,0.2:-0.3,0.5:0.5",
                   "--format", "json")
    assert py.shape == (3,)
    assert_same(py, np.array(ref["pdf"]))


def test_a_model_evaluates_many_times_with_one_solve():
    model = vibro.Model(r=0.7, theory="exact")
    h = np.linspace(0.0, 0.3, 12).reshape(3, 4)
    p = model.pdf("energy", h)
    assert p.shape == (3, 4) and p.dtype == np.float64
    assert np.array_equal(p.ravel(), model.pdf("energy", h.ravel()))
    assert np.all(p > 0)


def test_a_path_range_is_the_cli_slice(cli):
    py = vibro.simulate(paths=40, time=100.0, seed=5, path_range=range(8, 24))
    ref = cli.json("simulate", "--paths", "40", "--time", "100.0", "--seed", "5",
                   "--path-range", "8..24", "--format", "json")
    assert_same(py, ref)
    assert py["paths"]["mean_energy"].shape == (16,) and py["paths"]["first"] == 8


@pytest.mark.parametrize(
    "scene, flags",
    [
        (dict(stop=-0.4, upper_stop=0.3, upper_r=0.6), ["--stop", "-0.4", "--upper-stop", "0.3", "--upper-r", "0.6"]),
        (dict(a=-1.0, stop=None), ["--a", "-1", "--stop", "none"]),
    ],
)
def test_the_scene_keywords_are_the_cli_flags(cli, scene, flags):
    model = dict(eps=1.0, b=0.3, r=0.8)
    model_flags = ["--eps", "1", "--b", "0.3", "--r", "0.8"]
    py = vibro.stats(theory="exact", **model, **scene)
    assert_same(py, cli.json("stats", "--theory", "exact", *model_flags, *flags, "--format", "json"))
    run = vibro.simulate(paths=8, time=50.0, burn=10.0, seed=3, **model, **scene)
    ref = cli.json("simulate", "--paths", "8", "--time", "50", "--burn", "10", "--seed", "3",
                   *model_flags, *flags, "--format", "json")
    assert_same(run, ref)
    assert run["params"]["stop"] == scene["stop"]
