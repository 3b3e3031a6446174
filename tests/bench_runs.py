"""Running `illustrate bench ...` as a user does, for the bench smoke tests: the
installed command, from the source checkout (where samples/ and ../shared/data are)."""

import json
import subprocess
import sys
from pathlib import Path

CHECKOUT = Path(__file__).resolve().parents[1]
ILLUSTRATE = str(Path(sys.executable).with_name("illustrate"))
TIMEOUT_S = 600  # a quick bench takes well under a minute; this is a hang


def illustrate(*args) -> subprocess.CompletedProcess:
    return subprocess.run([ILLUSTRATE, *args], capture_output=True, text=True,
                          timeout=TIMEOUT_S, cwd=CHECKOUT)


def json_records(*args) -> list[dict]:
    """The records of `illustrate bench ... --json`, which must succeed."""
    done = illustrate("bench", *args, "--json")
    assert done.returncode == 0, done.stderr
    return [json.loads(line) for line in done.stdout.splitlines()]


def rows(records, case, method_start):
    return [r for r in records if r["case"] == case and r["method"].startswith(method_start)]
