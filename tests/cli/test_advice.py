"""Advice that fits, clipped requests refused, --workers 0, lock files: the CLI as a subprocess."""

from __future__ import annotations

import os
import sqlite3
from pathlib import Path

import pytest

from halfcar_mj import _gl
from tests.cli._run import TINY_SWEEP, assert_usage_error, halfcar, part_files

TINY = TINY_SWEEP


@pytest.mark.slow
def test_validate_stability_advice_names_the_flag_that_sets_it(tmp_path: Path) -> None:
    stiff = tmp_path / "stiff.toml"
    stiff.write_text("front_tire_stiffness = 1e12\n")
    proc = halfcar("validate", "--params", stiff, "--json", tmp_path / "v.json", cwd=tmp_path)
    line = assert_usage_error(proc, "use timestep <= 1e-05 s", "rerun with --timestep 1e-05")
    assert line.startswith("halfcar validate: error: ")
    assert sorted(os.listdir(tmp_path)) == ["stiff.toml"]


@pytest.mark.slow
def test_validate_timestep_reaches_the_time_domain_check(tmp_path: Path) -> None:
    # 0.05 s is stable for the seed car but far too coarse: check 5 runs at it, and fails.
    proc = halfcar("validate", "--timestep", "0.05", cwd=tmp_path)
    assert proc.returncode == 1, proc.stderr
    check5 = [ln for ln in proc.stdout.splitlines() if ln.startswith("5 ")]
    assert len(check5) == 1 and "FAIL" in check5[0] and "dt=0.05 s" in check5[0]


def test_render_refuses_more_seconds_than_the_run(tmp_path: Path) -> None:
    out = tmp_path / "x.mp4"
    proc = halfcar("render", "--seconds", "1e6", "--out", out, cwd=tmp_path, timeout=120)
    assert_usage_error(proc, "--seconds must be <= 12 s", "'seed'", "got 1e+06")
    assert os.listdir(tmp_path) == [] and proc.stdout == ""


def test_render_video_plan_refuses_more_seconds_than_the_run() -> None:
    from halfcar_mj import simulate
    from halfcar_mj.errors import ParameterError
    from halfcar_mj.render import video
    from halfcar_mj.render.options import VideoOptions

    run = simulate("passive", "seed", duration=0.2)
    with pytest.raises(ParameterError, match=r"seconds must be <= 0.2 s, the length of the "
                                             r"run, got 5"):
        video.plan(run, VideoOptions(seconds=5.0, quiet=True))
    assert video.plan(run, VideoOptions(seconds=0.2, quiet=True)).span == pytest.approx(0.2)


@pytest.mark.slow
def test_a_failing_gl_backend_is_named_in_one_line_with_one_that_works(tmp_path: Path) -> None:
    if not _gl.probe("egl"):  # probed here, not at collection (it starts a process)
        pytest.skip("EGL does not make a context on this machine")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "halfcar_mj", "render", "--seconds", "0.2",
                           "--out", str(tmp_path / "x.mp4")], capture_output=True, text=True,
                          timeout=180, env={**env, "MUJOCO_GL": "glx"}, cwd=tmp_path)
    line = assert_usage_error(proc, "MUJOCO_GL=glx failed", "DISPLAY",
                              "egl works on this machine: set MUJOCO_GL=egl")
    assert "GLFWError" not in proc.stderr and "install EGL" not in line
    assert os.listdir(tmp_path) == []


@pytest.mark.slow
def test_sweep_workers_0_runs_in_process_takes_over_a_stale_lock_and_leaves_none(
        tmp_path: Path) -> None:
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    db = tmp_path / "r.sqlite"
    db.with_name("r.sqlite.lock").write_text("999999999\n")  # a writer that was killed
    proc = halfcar("sweep", path, "--out", db, "--workers", "0", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    # One note, no Dask start-up, no progress off a terminal.
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("halfcar: note: ")
    assert "999999999" in lines[0] and "not running" in lines[0]
    assert "6 new (6 ok, 0 failed)" in proc.stdout and "in this process" in proc.stdout
    con = sqlite3.connect(str(db))
    try:
        assert con.execute("SELECT count(*) FROM runs").fetchone() == (6,)
    finally:
        con.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.sqlite", "tiny.toml"]
    assert part_files(tmp_path) == []
    again = halfcar("sweep", path, "--out", db, "--workers", "0", cwd=tmp_path)
    assert again.returncode == 0 and again.stderr == ""
    assert not db.with_name("r.sqlite.lock").exists()

@pytest.mark.slow
def test_closed_loop_advice_names_the_flag(tmp_path: Path) -> None:
    out = tmp_path / "x.mp4"
    proc = halfcar("render", "--timestep", "0.05", "--seconds", "0.5", "--out", out,
                   cwd=tmp_path, timeout=180)
    assert_usage_error(proc, "unstable in discrete time at timestep 0.05 s",
                       "use a smaller timestep or control period (--timestep)")
    assert os.listdir(tmp_path) == []


def test_advice_without_the_flag_names_the_scenario_key() -> None:
    import argparse

    from halfcar_mj.cli import _advice

    msg = "the Euler step at timestep 0.001 s is unstable ...: use timestep <= 1e-05 s"
    assert _advice(argparse.Namespace(timestep=None), msg).endswith(
        "use timestep <= 1e-05 s: rerun with --timestep 1e-05")
    assert _advice(argparse.Namespace(), msg).endswith(
        "set timestep = 1e-05 in the [model] table of the scenario file")
    assert _advice(argparse.Namespace(), "other") == "other"
