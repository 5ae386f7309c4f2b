"""The headless pipeline end to end: `ombrage compare`, `gallery`, `sweep` on Dask (local cluster
and a real scheduler with two workers), up-to-date skips, failures, Ctrl-C and bad input."""

import json
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from ombrage.pipeline.imageio import read_image

from pipeline_helpers import COURSE, ombrage, sphere_recipe, start

pytest.importorskip("distributed")
bpy_marker = pytest.mark.bpy


@bpy_marker
def test_compare_numpy_cycles_report_and_skip(tmp_path):
    pytest.importorskip("bpy")
    scenes = [COURSE / "07-flat-gouraud-phong.toml", COURSE / "12-wrap-modes.toml"]
    out = tmp_path / "cmp"
    run = ombrage("compare", *scenes, "--engines", "numpy,cycles", "--out", out, "--jobs", "2")
    assert run.returncode == 0, run.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert [s["scene"] for s in metrics["scenes"]] == ["07-flat-gouraud-phong", "12-wrap-modes"]
    for scene in metrics["scenes"]:
        m = scene["pairs"]["numpy/cycles"]
        assert m["passed"] and m["max_display"] < 2 and m["covered"] == 1.0  # background covers the rest
        for key in ("diff_png", "flip_png"):
            assert (out / m[key]).is_file()
        assert all(r["seconds"] > 0 and not r["skipped"] for r in scene["engines"].values())
    html = (out / "report.html").read_text()
    assert "07-flat-gouraud-phong" in html and "images/12-wrap-modes.cycles.png" in html
    assert "numpy (swap)" in html and "http" not in html.replace("https://", "")  # nothing fetched from the web
    # the same batch again: every output is up to date, nothing renders
    again = ombrage("compare", *scenes, "--engines", "numpy,cycles", "--out", out, "--jobs", "1")
    assert again.returncode == 0
    records = [json.loads(p.read_text()) for p in (out / "images").glob("*.json")]
    assert len(records) == 4 and all(r["skipped"] is False for r in records)  # sidecars are the first run's
    assert all(
        r["skipped"] for s in json.loads((out / "metrics.json").read_text())["scenes"] for r in s["engines"].values()
    )


def _fake_bpy(folder, source):
    """The environment of an `ombrage` process whose workers import, as bpy, a module of `source`."""
    folder.mkdir()
    (folder / "bpy.py").write_text(source)
    return {"PYTHONPATH": f"{folder}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}


@bpy_marker
def test_compare_exit_1_beyond_threshold_and_engine_failing_in_worker(tmp_path):
    pytest.importorskip("bpy")
    # a threshold no two renderers meet: every shaded pixel equal to the last bit (Cycles' float sums differ)
    strict = sphere_recipe(tmp_path / "strict.toml", extra="[compare]\ntolerance = 0.0\nshare = 1.0\n")
    run = ombrage("compare", strict, "--engines", "numpy,cycles", "--out", tmp_path / "a")
    assert run.returncode == 1 and "BEYOND THRESHOLD" in run.stdout
    assert json.loads((tmp_path / "a" / "metrics.json").read_text())["scenes"][0]["status"] == "fail"
    # a Blender that cannot start in the workers: NumPy still renders, the failure is reported
    scene = sphere_recipe(tmp_path / "sphere.toml")
    env = _fake_bpy(tmp_path / "broken", "raise ImportError('simulated: this Blender cannot start')\n")
    run = ombrage("compare", scene, "--engines", "numpy,cycles", "--out", tmp_path / "b", env=env)
    assert run.returncode == 1, run.stderr
    assert "cycles failed: ImportError: simulated: this Blender cannot start" in run.stdout
    assert (tmp_path / "b" / "images" / "sphere.numpy.exr").is_file()
    assert "simulated" in (tmp_path / "b" / "report.html").read_text()


def test_a_task_that_kills_its_workers_is_retried_job_by_job(tmp_path):
    """Cycles and EEVEE of a scene are one task; when it keeps killing its workers (a Blender that
    exits as it starts), each of its jobs is tried alone and reported lost on its own, and the
    scene's NumPy render arrives all the same."""
    scene = sphere_recipe(tmp_path / "sphere.toml")
    env = {
        **_fake_bpy(tmp_path / "dying", "import os\nos._exit(3)\n"),
        "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "0",
    }
    run = ombrage("compare", scene, "--engines", "numpy,cycles,eevee", "--out", tmp_path / "out", env=env)
    assert run.returncode == 1, run.stderr
    engines = json.loads((tmp_path / "out" / "metrics.json").read_text())["scenes"][0]["engines"]
    assert engines["numpy"]["error"] is None
    for engine in ("cycles", "eevee"):
        assert engines[engine]["error"].startswith("lost its worker"), engines[engine]
        # tried alone: Dask's key names this job only
        assert f"'sphere.{engine}-" in engines[engine]["error"] and "+" not in engines[engine]["error"]
    assert (tmp_path / "out" / "images" / "sphere.numpy.exr").is_file()


def test_sweep_contact_sheet_and_failing_variant(tmp_path):
    scene = sphere_recipe(tmp_path / "sphere.toml")
    run = ombrage(
        "sweep",
        scene,
        "--set",
        "objects.0.material.diffuse=[0.9, 0.1, 0.1],[0.1, 0.9, 0.1]",
        "--set",
        "ambient.intensity=0.0,-1.0",
        "--out",
        tmp_path / "s",
        "--jobs",
        "2",
    )
    assert run.returncode == 2  # a variant the scene refuses is bad input; the others finished
    assert "sphere.002.numpy       diffuse = [0.9, 0.1, 0.1], intensity = -1.0     0.00  failed: " in run.stdout
    assert "sphere.toml: ambient: intensity: must be >= 0 (got -1.0)" in run.stdout
    assert "Traceback" not in run.stdout + run.stderr
    red = read_image(tmp_path / "s" / "images" / "sphere.000.numpy.exr")
    green = read_image(tmp_path / "s" / "images" / "sphere.001.numpy.exr")
    centre = (36, 48)
    assert red[centre][0] > 0.3 > red[centre][1] and green[centre][1] > 0.3 > green[centre][0]
    sheet = read_image(tmp_path / "s" / "sphere.numpy.sheet.png")
    assert sheet.shape[1] > 2 * 96 and sheet.shape[0] > 2 * 72


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for(predicate, timeout=120):
    end = time.time() + timeout
    while time.time() < end:
        if predicate():
            return True
        time.sleep(0.2)
    return False


def test_real_scheduler_two_workers_one_killed(tmp_path):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = tmp_path / "scheduler.log"
    scheduler = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "distributed.cli.dask_scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--no-dashboard",
        ],
        stderr=log.open("w"),
    )
    workers = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "distributed.cli.dask_worker",
                address,
                "--nthreads",
                "1",
                "--no-nanny",
                "--no-dashboard",
            ],
            stderr=subprocess.DEVNULL,
        )
        for _ in range(2)
    ]
    try:
        scene = sphere_recipe(tmp_path / "sphere.toml", size=(320, 240), supersample=4)
        batch = start(
            "sweep",
            scene,
            "--set",
            "ambient.intensity=0.0,0.1,0.2,0.3,0.4,0.5,0.6,0.7",
            "--out",
            tmp_path / "s",
            "--scheduler",
            address,
        )
        images = tmp_path / "s" / "images"
        assert _wait_for(lambda: images.is_dir() and any(images.glob("*.json")))
        first = json.loads(next(images.glob("*.json")).read_text())["worker"]
        # mid-batch, kill the worker that has not delivered yet: it is rendering, and that render is retried
        busy = next(w for w in workers if not first.endswith(f":{w.pid}"))
        busy.kill()
        out, err = batch.communicate(timeout=300)
        assert batch.returncode == 0, err
        records = [json.loads(p.read_text()) for p in images.glob("*.json")]
        assert len(records) == 8 and not any(r["error"] for r in records)
        assert _wait_for(lambda: "Remove worker" in log.read_text(), timeout=30)  # the scheduler saw it go
        # each variant adds its own ambient term p_a·I_a = 0.8 × 0.1·i to the sphere's red channel
        centre = [read_image(images / f"sphere.{i:03d}.numpy.exr")[120, 160, 0] for i in range(8)]
        np.testing.assert_allclose(np.array(centre) - centre[0], 0.08 * np.arange(8), atol=1e-5)
    finally:
        for p in (*workers, scheduler):
            p.kill()


CTRL_C_AT_SPAWN = textwrap.dedent("""
    import os, signal, sys, threading
    from multiprocessing import util

    spawn = util.spawnv_passfds

    def spawn_then_ctrl_c(path, args, passfds):
        # Ctrl-C right after the main thread starts a process, before the process's start data is written
        pid = spawn(path, args, passfds)
        if threading.current_thread() is threading.main_thread() and any(b"spawn_main" in os.fsencode(a) for a in args):
            util.spawnv_passfds = spawn
            print("ctrl-c sent", file=sys.stderr, flush=True)
            os.kill(os.getpid(), signal.SIGINT)
        return pid

    if __name__ == "__main__":
        util.spawnv_passfds = spawn_then_ctrl_c
        from ombrage.pipeline.cli import main
        sys.exit(main(sys.argv[1:]))
""")


def test_ctrl_c_as_a_measuring_process_starts_leaves_no_traceback(tmp_path):
    """The race a CI run met once: Ctrl-C between the start of a process measuring a scene and the
    writing of its start data left that process's traceback (EOFError) on the terminal."""
    scenes = [sphere_recipe(tmp_path / f"s{i}.toml") for i in range(2)]
    script = tmp_path / "ctrl_c_at_spawn.py"
    script.write_text(CTRL_C_AT_SPAWN)
    args = ["compare", *scenes, "--engines", "numpy", "--out", tmp_path / "c", "--jobs", "1"]
    run = subprocess.run([sys.executable, script, *map(str, args)], capture_output=True, text=True, timeout=300)
    assert "ctrl-c sent" in run.stderr  # the measuring process was started from the main thread
    assert run.returncode == 130, run.stderr
    assert "interrupted" in run.stderr and "Traceback" not in run.stderr, run.stderr


def test_ctrl_c_keeps_finished_renders_and_writes_the_report(tmp_path):
    scenes = [sphere_recipe(tmp_path / f"s{i}.toml", size=(480, 360), supersample=4) for i in range(4)]
    batch = start("compare", *scenes, "--engines", "numpy", "--out", tmp_path / "c", "--jobs", "1")
    images = tmp_path / "c" / "images"
    assert _wait_for(lambda: images.is_dir() and any(images.glob("*.json")))
    batch.send_signal(signal.SIGINT)
    out, err = batch.communicate(timeout=120)
    assert batch.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    done = sorted(p.stem for p in images.glob("*.json"))
    assert 1 <= len(done) < 4
    assert all((images / f"{d}.exr").is_file() and (images / f"{d}.png").is_file() for d in done)
    report = (tmp_path / "c" / "report.html").read_text()
    assert "INTERRUPTED" in report and done[0].split(".")[0] in report
    assert not list((tmp_path / "c").rglob(".*partial*"))  # no half-written file


@pytest.mark.parametrize(
    "args, message",
    [
        (["compare", "missing.toml"], "missing.toml: file not found"),
        (["compare", "{scene}", "--engines", "numpy,blender"], "--engines: unknown engine 'blender'"),
        (["compare", "{scene}", "--out", "{file}/sub"], "cannot write outputs here"),
        (["gallery", "--scenes", "{empty}"], "no scene recipes"),
        (["sweep", "{scene}"], "--set: give at least one"),
        (["sweep", "{scene}", "--set", "camera.fov=wide"], "camera.fov: cannot read 'wide'"),
        (["compare", "{bad_image}"], "nowhere.png: image file not found"),
        (["compare", "{corrupt_image}"], "corrupt.png: cannot read image"),
        (["export", "{scene}", "--usd", "{tmp}/x.obj"], "a USD stage ends in"),
        (["render", "{tmp}/missing.usda"], "missing.usda: no such USD stage"),
    ],
)
def test_bad_input_one_line_exit_2(tmp_path, args, message):
    scene = sphere_recipe(tmp_path / "scene.toml")
    sphere_recipe(tmp_path / "bad_image.toml", extra='[objects.material.textures.diffuse]\nimage = "nowhere.png"\n')
    sphere_recipe(tmp_path / "corrupt_image.toml", extra='[objects.material.textures.diffuse]\nimage = "corrupt.png"\n')
    (tmp_path / "corrupt.png").write_bytes(b"\x89PNG\r\n\x1a\n not really")
    (tmp_path / "file").write_text("")
    (tmp_path / "empty").mkdir()
    names = {
        "scene": scene,
        "file": tmp_path / "file",
        "empty": tmp_path / "empty",
        "tmp": tmp_path,
        "bad_image": tmp_path / "bad_image.toml",
        "corrupt_image": tmp_path / "corrupt_image.toml",
    }
    run = ombrage(*[a.format(**names) for a in args], cwd=tmp_path)
    assert run.returncode == 2, run.stdout + run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ombrage: error: ") and message in lines[0], run.stderr


def test_disk_full_leaves_no_half_written_report(tmp_path, monkeypatch):
    """A full disk while the report is written: exit 2 naming the file, the previous report intact."""
    import errno

    from ombrage.pipeline import cli, files

    scene = sphere_recipe(tmp_path / "scene.toml")
    out = tmp_path / "out"
    out.mkdir()
    (out / "report.html").write_text("the previous report")
    real_write = files.write_bytes

    def full_disk(path, data):
        if str(path).endswith(".html"):
            with files.replacing(path) as partial:
                partial.write_bytes(data[: len(data) // 2])
                raise OSError(errno.ENOSPC, "No space left on device", str(path))
        real_write(path, data)

    monkeypatch.setattr(files, "write_bytes", full_disk)
    assert cli.main(["compare", str(scene), "--engines", "numpy", "--out", str(out), "--jobs", "1"]) == 2
    assert (out / "report.html").read_text() == "the previous report"
    assert not list(out.rglob(".*partial*"))
    assert (out / "metrics.json").is_file() and (out / "images" / "scene.numpy.exr").is_file()


def test_help_on_every_command():
    for command in ("render", "compare", "gallery", "sweep", "export", "preview"):
        run = ombrage(command, "--help")
        assert run.returncode == 0 and "usage: ombrage " + command in run.stdout
    np.testing.assert_equal(ombrage().returncode, 2)
