"""Metrics against hand computation, thresholds from recipes, the sweep grid and the contact sheet."""

import time

import numpy as np
import pytest

from ombrage.pipeline.batch.sheet import contact_sheet
from ombrage.pipeline.batch.sweep import variants
from ombrage.pipeline.compare.metrics import Thresholds, measure, thresholds
from ombrage.pipeline.recipe import RecipeError, read_recipe


def images():
    a = np.zeros((4, 5, 4), np.float32)
    a[..., 3] = 1.0
    b = a.copy()
    b[1, 2, 0] = 0.5
    return a, b


def test_metrics_by_hand():
    a, b = images()
    m, maps = measure(a, b)
    # one channel of one of 20 pixels is off by 0.5: mean over 60 values, squared error 0.25
    assert m["mae"] == pytest.approx(0.5 / 60)
    assert m["rmse"] == pytest.approx((0.25 / 60) ** 0.5)
    assert m["psnr"] == pytest.approx(10 * np.log10(240))
    assert (m["max"], m["max_at"]) == (0.5, [2, 1])  # x = column 2, y = row 1 from the top
    srgb_half = 1.055 * 0.5 ** (1 / 2.4) - 0.055  # 0.7354
    assert m["max_display"] == pytest.approx(255 * srgb_half, rel=1e-5)
    assert (m["over"], m["mask"], m["passed"]) == (0.05, 0.0, False)
    assert maps["diff"][1, 2].tolist() == [255, 0, 0] and maps["diff"][0, 0].tolist() == [0, 0, 0]  # ×16, clipped
    assert maps["flip"].shape == (4, 5, 3) and 0 < m["flip"] < 1


def test_identical_images_and_coverage():
    a, _ = images()
    m, _ = measure(a, a)
    assert (m["mae"], m["psnr"], m["flip"], m["passed"]) == (0.0, None, 0.0, True)
    b = a.copy()
    b[0, 0, 3] = 0.0  # one pixel of 20 covered by a only: 5 % > 0.5 %
    m, _ = measure(a, b)
    assert m["mask"] == pytest.approx(0.05) and m["covered"] == pytest.approx(19 / 20) and not m["passed"]
    assert measure(a, b, Thresholds(mask=0.1))[0]["passed"]


def test_thresholds_from_the_recipe(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("[compare]\ntolerance = 4.0\n[compare.numpy_eevee]\nshare = 0.9\n")
    data = read_recipe(path)
    assert thresholds(data, "numpy_eevee") == Thresholds(tolerance=4.0, share=0.9, mask=0.005)
    assert thresholds(data, "numpy_cycles") == Thresholds(tolerance=4.0, share=0.999, mask=0.005)
    path.write_text("[compare.numpy_blender]\nshare = 0.9\n")
    with pytest.raises(RecipeError, match=r"s.toml: compare.numpy_blender: unknown key"):
        read_recipe(path)


def test_sweep_grid(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('[[objects]]\nmesh = "cube"\n')
    grid = variants(path, ["objects.0.material.shininess=4,16", "objects.0.material.specular=[0,0,0],[1, 1, 1]"])
    assert [o for o, _ in grid] == [
        (("objects.0.material.shininess", 4), ("objects.0.material.specular", [0, 0, 0])),
        (("objects.0.material.shininess", 16), ("objects.0.material.specular", [0, 0, 0])),
        (("objects.0.material.shininess", 4), ("objects.0.material.specular", [1, 1, 1])),
        (("objects.0.material.shininess", 16), ("objects.0.material.specular", [1, 1, 1])),
    ]
    assert grid[3][1] == ["shininess = 16", "specular = [1, 1, 1]"]
    assert read_recipe(path, grid[1][0])["objects"][0]["material"]["shininess"] == 16
    for bad, message in (
        ("shininess", "expected KEY=VALUE"),
        ("objects.3.mesh=1", "objects.3: no such entry"),
        ("objects.0.mesh=cube", "cannot read 'cube' as a TOML value"),
    ):
        with pytest.raises(RecipeError, match=message):
            read_recipe(path, variants(path, [bad])[0][0])


def test_contact_sheet_layout():
    red = np.zeros((10, 20, 4), np.float32)
    red[..., 0] = red[..., 3] = 1.0
    sheet = contact_sheet("t", ["a = 1", "a = 2"], ["b = 1"], [[red, None]], (20, 10))
    assert sheet.shape == (2 * 22 + 6 + 16, 6 + 5 * 8 + 2 * 26, 3)  # title and column labels, one row, two cells
    top, left = 2 * 22 + 6, 6 + 5 * 8
    assert sheet[top + 5, left + 10].tolist() == [255, 0, 0]  # the render, as displayed
    assert sheet[top + 1, left + 26 + 1].tolist() == [89, 13, 13]  # the failed cell's colour (0.35, 0.05, 0.05)
    assert sheet[2:40, :].max() > 200  # labels are drawn


def test_a_job_hash_follows_the_files_a_recipe_names_not_its_long_strings(tmp_path):
    """A caption longer than a file name may be is no file (it made the hash raise ENAMETOOLONG);
    an image the recipe names is hashed by content."""
    from ombrage.pipeline.batch.jobs import Job, job_hash

    (tmp_path / "t.png").write_bytes(b"first")
    recipe = tmp_path / "r.toml"
    recipe.write_text(
        f'[figure]\nsection = "9.2"\ncaption = "{"a caption, " * 40}"\n'
        '[[objects]]\nmesh = "plane"\nuv = "planar"\n'
        '[objects.material.textures.diffuse]\nimage = "t.png"\n'
    )
    job = Job(str(recipe), "numpy", "r")
    before = job_hash(job, "v")
    (tmp_path / "t.png").write_bytes(b"second")
    assert job_hash(job, "v") != before


def test_scenes_are_measured_as_their_last_render_comes_in(tmp_path):
    """A scene's pairs are measured once every engine it expects has rendered, in the report's
    engine order whatever order the renders came in (by hand: one channel of one pixel off by 0.5);
    a scene an interrupted batch left without one engine is measured when asked, with what it has,
    and an engine that failed is left out of the pairs."""
    from ombrage.pipeline.batch.jobs import Job
    from ombrage.pipeline.compare.measures import Measures
    from ombrage.pipeline.imageio import write_exr

    a, b = images()
    images_dir = tmp_path / "images"
    for scene in ("one", "two"):
        write_exr(images_dir / f"{scene}.numpy.exr", a)
        write_exr(images_dir / f"{scene}.cycles.exr", b)
    ok, failed = {"error": None}, {"error": "eevee failed: no GPU"}
    expected = {"one": ["numpy", "cycles", "eevee"], "two": ["numpy", "cycles"]}
    with Measures(expected, {"one": {}, "two": {}}, images_dir, 2) as measures:
        for engine, record in (("eevee", failed), ("cycles", ok), ("numpy", ok)):
            measures.add(Job("one.toml", engine, "one"), record)
        measures.add(Job("two.toml", "cycles", "two"), ok)  # its NumPy render never came
        diff = images_dir / "one.numpy-cycles.diff.png"
        deadline = time.monotonic() + 120
        while not diff.is_file() and time.monotonic() < deadline:  # measured on arrival, not when asked
            time.sleep(0.1)
        assert diff.is_file() and not (images_dir / "two.numpy-cycles.diff.png").exists()
        one = measures.of({"scene": "one", "engines": {"numpy": ok, "cycles": ok, "eevee": failed}})
        two = measures.of({"scene": "two", "engines": {"cycles": ok}})
    assert list(one) == ["numpy/cycles"] and two == {}
    assert one["numpy/cycles"]["mae"] == pytest.approx(0.5 / 60) and one["numpy/cycles"]["max_at"] == [2, 1]


def test_a_measuring_process_that_dies_leaves_the_scene_measured_here(tmp_path):
    """The measuring pool broken (a process killed): the next scene is measured when asked."""
    import os
    import signal

    from ombrage.pipeline.batch.jobs import Job
    from ombrage.pipeline.compare.measures import Measures
    from ombrage.pipeline.imageio import write_exr

    a, b = images()
    write_exr(tmp_path / "one.numpy.exr", a)
    write_exr(tmp_path / "one.cycles.exr", b)
    ok = {"error": None}
    with Measures({"one": ["numpy", "cycles"]}, {"one": {}}, tmp_path, 1) as measures:
        first = measures._pool.submit(os.getpid)  # the process up, then killed
        os.kill(first.result(), signal.SIGKILL)
        for engine in ("numpy", "cycles"):
            measures.add(Job("one.toml", engine, "one"), ok)
        one = measures.of({"scene": "one", "engines": {"numpy": ok, "cycles": ok}})
    assert one["numpy/cycles"]["mae"] == pytest.approx(0.5 / 60)


def test_a_scenes_blender_engines_are_one_task_and_numpy_renders_alone():
    """Cycles and EEVEE of one scene (recipe, overrides, size, name) go to a worker together, to be
    built once; a NumPy render, another scene or another variant of a sweep are tasks of their own."""
    from ombrage.pipeline.batch.jobs import Job
    from ombrage.pipeline.batch.run import tasks

    jobs = [Job("/a.toml", e, "a") for e in ("numpy", "cycles", "eevee")]
    jobs += [Job("/b.toml", "eevee", "b"), Job("/b.toml", "cycles", "b", size=(8, 8))]
    jobs += [Job("/a.toml", e, "a-1", overrides=(("render.width", [1]),)) for e in ("cycles", "eevee")]
    got = [[(j.name, j.engine, j.size) for j in task] for task in tasks(jobs)]
    assert got == [
        [("a", "numpy", None)],
        [("a", "cycles", None), ("a", "eevee", None)],
        [("b", "eevee", None)],
        [("b", "cycles", (8, 8))],
        [("a-1", "cycles", None), ("a-1", "eevee", None)],
    ]


def test_the_numpy_renders_of_one_radiosity_solution_are_one_task_solved_once(tmp_path, monkeypatch):
    """Figures 31 and 32 see the same box: one task, which solves it once and gives each figure the
    image a solve of its own gives. Other solver settings, another method or a recipe that does not
    load make tasks of their own (the last reports its error when it runs)."""
    from ombrage.pipeline.batch import work
    from ombrage.pipeline.batch.jobs import Job
    from ombrage.pipeline.batch.run import tasks
    from ombrage.pipeline.radiosity import display

    from pipeline_helpers import COURSE

    box, combined = (str(COURSE / f"{name}.toml") for name in ("31-cornell-radiosity", "32-cornell-combined"))
    coarse = (("radiosity.patch_size", 4.0),)
    jobs = [Job(box, "numpy", "31", size=(8, 8)), Job(combined, "numpy", "32", size=(16, 16))]
    jobs += [Job(box, "numpy", "31-coarse", overrides=coarse), Job(str(COURSE / "02-diffuse.toml"), "numpy", "02")]
    jobs += [Job(str(tmp_path / "missing.toml"), "numpy", "missing")]
    assert [[j.name for j in task] for task in tasks(jobs)] == [["31", "32"], ["31-coarse"], ["02"], ["missing"]]
    alone = []
    for job in jobs[:2]:
        display._SOLVED.clear()
        alone.append(work.render_job(job)["image"])
    display._SOLVED.clear()
    solve, solves = display.solve, []

    def counted(*args):
        solves.append(args)
        return solve(*args)

    monkeypatch.setattr(display, "solve", counted)
    results = work.render_jobs(tuple(jobs[:2]))
    assert len(solves) == 1
    for result, image in zip(results, alone, strict=True):
        assert result["error"] is None and np.array_equal(result["image"], image)
