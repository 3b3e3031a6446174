"""The `illustrate` console script as a user runs it."""

import json
import subprocess
import sys
import tempfile
from importlib.metadata import entry_points
from pathlib import Path

import illustrator
from illustrator import cli

RECORD_KEYS = {"suite", "case", "method", "n", "median_us", "max_error", "iterations"}


# The installed console script, run from a neutral directory so that the source tree
# (which holds no compiled kernel in a non-editable install) is never imported instead.
ILLUSTRATE = str(Path(sys.executable).with_name("illustrate"))


def illustrate(*args):
    return subprocess.run([ILLUSTRATE, *args], capture_output=True, text=True, timeout=120,
                          cwd=tempfile.gettempdir())


def test_console_script_is_cli_main():
    (script,) = [e for e in entry_points(group="console_scripts") if e.name == "illustrate"]
    assert script.load() is cli.main


def test_version():
    done = illustrate("--version")
    assert done.returncode == 0
    assert done.stdout.strip() == f"illustrate {illustrator.__version__}"


def test_help_lists_commands():
    done = illustrate("--help")
    assert done.returncode == 0
    assert "bench" in done.stdout


def test_bench_kernel_quick_json():
    done = illustrate("bench", "kernel", "--quick", "--json")
    assert done.returncode == 0, done.stderr
    records = [json.loads(line) for line in done.stdout.splitlines()]
    assert {r["suite"] for r in records} == {"roots", "curves", "sweep"}
    for r in records:
        assert RECORD_KEYS <= r.keys()
        assert r["median_us"] > 0
    clip = [r for r in records if r["method"] == "clip batch" and r["suite"] == "roots"]
    assert all(r["mismatches"] == 0 and r["max_error"] < 1e-12 for r in clip)


def test_bench_kernel_one_suite_table():
    done = illustrate("bench", "kernel", "--quick", "--suite", "sweep")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].split()[:3] == ["suite", "case", "method"]
    assert all(line.startswith("sweep") for line in lines[1:])


def test_bad_subcommand_is_one_line_exit_2():
    done = illustrate("frobnicate")
    assert done.returncode == 2
    assert done.stdout == ""
    assert len(done.stderr.strip().splitlines()) == 1
    assert "frobnicate" in done.stderr


def test_bad_option_is_one_line_exit_2():
    done = illustrate("bench", "kernel", "--suite", "nope")
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1
