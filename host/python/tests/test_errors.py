"""Bad input raises ValueError with the command line's message, the keyword argument
named where the command line names its flag; an unstable run and a Ctrl-C raise their
own exceptions; nothing crashes the interpreter."""

import os
import re
import signal
import threading
import time

import numpy as np
import pytest

import vibro


def keywords(text):
    """`text` with its flags spelled as keyword arguments."""
    return re.sub(r"--([a-z][a-z0-9-]*)", lambda m: m.group(1).replace("-", "_"), text)


def cli_message(cli, *args):
    """The command line's message, its flags spelled as keyword arguments. A value
    refused while the arguments are parsed comes in clap's frame ("invalid value 'v'
    for '--flag <FLAG>': reason"), which reads as "flag reason" from Python."""
    done = cli.run(*args)
    assert done.returncode == 2, done.stderr
    line = next(l for l in done.stderr.splitlines() if l.startswith("error: "))
    message = line.removeprefix("error: ")
    message = re.sub(r"^invalid value '[^']*' for '(--[a-z0-9-]+) <[A-Z_]+>': ", r"\1 ", message)
    return keywords(message)


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        (dict(r=1.5), ["--r", "1.5"]),
        (dict(eps=-1.0), ["--eps", "-1.0"]),
        (dict(b=0.0, r=1.0), ["--b", "0.0", "--r", "1.0"]),
        (dict(dt=0.0), ["--dt", "0.0"]),
        (dict(outputs=["speed"]), ["--outputs", "speed"]),
    ],
)
def test_bad_input_is_a_value_error_with_the_cli_message(cli, kwargs, flags):
    with pytest.raises(ValueError) as err:
        vibro.simulate(paths=4, time=10.0, **kwargs)
    assert str(err.value) == cli_message(cli, "simulate", "--paths", "4", "--time", "10.0", *flags)


def test_a_negative_count_is_named_as_a_bad_value_of_its_keyword():
    with pytest.raises(ValueError, match=r"^paths must be a whole number >= 0, got -1"):
        vibro.simulate(paths=-1)
    with pytest.raises(TypeError, match=r"paths must be a whole number"):
        vibro.simulate(paths=2.5)


def test_bad_model_names_the_parameter():
    with pytest.raises(ValueError, match=r"^r must lie in"):
        vibro.pdf("energy", [0.1], r=0.0)
    with pytest.raises(ValueError, match=r"^x must be energies >= 0"):
        vibro.pdf("energy", [0.1, -0.2])
    with pytest.raises(ValueError, match=r"finite"):
        vibro.pdf("velocity", [np.nan])
    with pytest.raises(ValueError, match=r"shape \(n, 2\)"):
        vibro.pdf("joint", [0.1, 0.2])
    with pytest.raises(ValueError, match=r"kind"):
        vibro.pdf("momentum", [0.1])
    with pytest.raises(ValueError, match=r"theory"):
        vibro.Model(theory="averaged")
    with pytest.raises(ValueError, match=r'scheme: unknown value "rk4" \(expected one of splitting'):
        vibro.simulate(scheme="rk4")


def test_an_unstable_run_raises_unstable_error(cli):
    flags = ["--scheme", "euler", "--dt", "0.9", "--c", "100", "--eps", "1", "--paths", "2"]
    with pytest.raises(vibro.UnstableError) as err:
        vibro.simulate(scheme="euler", dt=0.9, c=100.0, eps=1.0, paths=2)
    assert str(err.value) == cli_message(cli, "simulate", *flags)
    assert isinstance(err.value, vibro.VibroError)


def test_warnings_are_python_warnings(cli):
    with pytest.warns(vibro.VibroWarning, match="impact rate"):
        vibro.stats(r=0.5, theory="paper")
    # The density's warnings are those of vibro pdf.
    done = cli.run("pdf", "energy", "--at", "0.1", "--theory", "paper", "--r", "0.5")
    expected = [keywords(l.removeprefix("warning: ")) for l in done.stderr.splitlines()]
    assert expected and all("is off the exact law of this model" in e for e in expected)
    with pytest.warns(vibro.VibroWarning) as seen:
        vibro.pdf("energy", [0.1], theory="paper", r=0.5)
    assert [str(w.message) for w in seen] == expected


def test_long_runs_release_the_gil():
    ticks = 0
    run = threading.Thread(target=lambda: vibro.simulate(paths=64, time=2000.0, threads=1))
    run.start()
    began = time.perf_counter()
    while run.is_alive():
        ticks += 1
        time.sleep(0.001)
    # The main thread ran all along: about one tick per millisecond of the run.
    assert ticks > 0.3 * (time.perf_counter() - began) * 1000


def test_ctrl_c_interrupts_a_long_simulation():
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    began = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        # About ten minutes of work on two cores, were it not stopped.
        vibro.simulate(paths=4000, time=20000.0)
    assert time.perf_counter() - began < 10.0
    # The engine runs again afterwards.
    assert vibro.simulate(paths=2, time=10.0)["mean_energy"]["value"] > 0


def test_ctrl_c_interrupts_an_exact_solve_between_grids():
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    began = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        # Eight grids, about 15 s, were it not stopped; at 0.5 s the grid in progress
        # takes about a second.
        vibro.stats(theory="exact", tol=1e-6)
    assert time.perf_counter() - began < 5.0
    assert vibro.stats(theory="exact", tol=1e-2)["mean_energy"] > 0


def test_a_run_warns_only_about_what_it_computes():
    import warnings

    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        vibro.simulate(r=0.5, paths=4, time=50.0, outputs=["displacement"])
        assert not [w for w in seen if "impact" in str(w.message)]
        vibro.simulate(r=0.5, paths=4, time=50.0, outputs=["impact_rate"])
        assert [w for w in seen if "slow" in str(w.message)]
