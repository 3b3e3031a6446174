"""The benches' timing rules (bench/timing.py): which passes are taken, in which order,
and which seconds a median is of. The clocks are the runs' own, so the seconds here are
given, not measured."""

from illustrator.bench.timing import paired_medians


def _run(name, seconds, log):
    """A run that notes its turn and reports the next of its `seconds`."""
    left = list(seconds)

    def run():
        log.append(name)
        return f"{name} result {len(log)}", left.pop(0)
    return run


def test_paired_runs_take_turns_and_keep_their_first_results():
    log = []
    (a, a_s), (b, b_s) = paired_medians(
        [_run("a", [5.0, 1.0, 3.0], log), _run("b", [0.2, 0.6, 0.4], log)], rounds=3)
    assert log == ["a", "b", "a", "b", "a", "b"]
    assert (a, b) == ("a result 1", "b result 2")
    assert (a_s, b_s) == (3.0, 0.4)  # medians of each run's own seconds


def test_a_long_first_pass_is_not_repeated_but_the_other_run_is():
    log = []
    (_, slow), (_, fast) = paired_medians(
        [_run("slow", [2.5], log), _run("fast", [0.1, 0.3, 0.2], log)], rounds=3, below=2.0)
    assert log == ["slow", "fast", "fast", "fast"]
    assert (slow, fast) == (2.5, 0.2)


def test_one_round_is_one_pass_each():
    log = []
    paired_medians([_run("a", [1.0], log), _run("b", [1.0], log)], rounds=0)
    assert log == ["a", "b"]
