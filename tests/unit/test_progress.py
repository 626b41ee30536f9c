"""The package's one progress display: on a terminal only, off under quiet (a tty-like stream)."""

from __future__ import annotations

import io

import pytest

from halfcar_mj import _progress


class Terminal(io.StringIO):
    """A stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


def test_status_line_on_a_terminal() -> None:
    tty = Terminal()
    with _progress.status("starting 2 local Dask workers", stream=tty):
        pass
    text = tty.getvalue()
    assert text.startswith("halfcar: starting 2 local Dask workers ...")
    assert text.rstrip().endswith("s)") and " done (" in text and text.count("\n") == 1


def test_status_says_failed_when_the_wait_fails() -> None:
    tty = Terminal()
    with pytest.raises(RuntimeError), _progress.status("designing", stream=tty):
        raise RuntimeError("boom")
    assert tty.getvalue() == "halfcar: designing ... failed\n"


@pytest.mark.parametrize("how", ["quiet", "scope", "pipe"])
def test_nothing_shown_under_quiet_or_off_a_terminal(how) -> None:
    stream = io.StringIO() if how == "pipe" else Terminal()
    with _progress.quiet_scope(how == "scope"):
        with _progress.status("x", quiet=how == "quiet", stream=stream):
            pass
        with _progress.progress(3, "runs", "run", quiet=how == "quiet", stream=stream) as bar:
            bar.update(3)
    assert stream.getvalue() == ""


def test_bar_on_a_terminal_and_scope_restored() -> None:
    tty = Terminal()
    with _progress.quiet_scope(True):
        assert not _progress.shown(stream=tty)
    assert _progress.shown(stream=tty)
    with _progress.progress(4, "tune fuzzy", "run", stream=tty) as bar:
        bar.update(4)
    assert "tune fuzzy" in tty.getvalue() and "4/4" in tty.getvalue()


def test_slow_design_shows_a_status_line(monkeypatch) -> None:
    # make() wraps the designs that take seconds (H-infinity on the full car) in a status.
    from halfcar_mj import controllers

    seen: list[str] = []

    class Recorder:
        def __init__(self, text):
            seen.append(text)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

    assert "hinf" in controllers._SLOW_DESIGNS["full"]
    monkeypatch.setattr(controllers, "status", Recorder)
    monkeypatch.setattr(controllers, "_SLOW_DESIGNS", {"pitch": ("passive",)})
    controllers.make("passive")
    assert seen == ["designing passive for the pitch car"]


def test_tune_counts_its_runs_on_a_terminal(monkeypatch) -> None:
    from halfcar_mj import tune

    calls: list[tuple] = []
    real = tune.progress

    def spy(total, desc, unit="it", quiet=False, stream=None):
        calls.append((total, desc, unit))
        return real(total, desc, unit, quiet, stream)

    monkeypatch.setattr(tune, "progress", spy)
    monkeypatch.setattr(tune, "fuzzy_cost", lambda sc, gains, base: sum(gains.values()))
    res = tune.tune_fuzzy("seed", maxiter=2)
    assert calls == [(2 * 2 + 5, "tune fuzzy on seed", "run")]
    assert res["n_runs"] <= 2 * 2 + 5


def test_a_nested_status_keeps_to_one_line() -> None:
    tty = Terminal()
    with _progress.status("checking", stream=tty), _progress.status("designing", stream=tty):
        pass
    assert tty.getvalue().startswith("halfcar: checking ... done (")
    assert "designing" not in tty.getvalue() and tty.getvalue().count("\n") == 1
