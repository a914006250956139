"""The `vibro` command line the tests compare the package with: `VIBRO_CLI`, or the
workspace's test build (`--profile opt-test`, built here if it is missing; every
number is the release build's)."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


def _cli_path() -> pathlib.Path:
    if "VIBRO_CLI" in os.environ:
        return pathlib.Path(os.environ["VIBRO_CLI"])
    path = ROOT / "target" / "opt-test" / "vibro"
    if not path.exists():
        subprocess.run(
            ["cargo", "build", "--profile", "opt-test", "-p", "vibro-cli", "--quiet"],
            cwd=ROOT,
            check=True,
        )
    return path


class Cli:
    def __init__(self, path: pathlib.Path):
        self.path = path

    def run(self, *args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [str(self.path), *args], capture_output=True, text=True, check=False
        )

    def json(self, *args: str) -> dict:
        done = self.run(*args)
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout)


@pytest.fixture(scope="session")
def cli() -> Cli:
    return Cli(_cli_path())
