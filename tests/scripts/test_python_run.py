"""quadmc.run (engine/python): the CLI's file bit for bit, 1 and 2 threads alike, progress,
KeyboardInterrupt and exceptions in the callback leaving a partial file that resume finishes
into the uninterrupted file; quadmc.read and quadmc.effects."""

import os

import pytest

from pymodule import ROOT, cli, import_quadmc, study_dict, write_study

quadmc = import_quadmc()
SMOKE = os.path.join(ROOT, "studies", "smoke.json")


def many_samples(samples=40):
    """smoke.json with more samples, so a run is still flying when its first sample is done."""
    return study_dict(sampling={"design": "random", "samples": samples})


@pytest.fixture(scope="module")
def cli_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "smoke.h5"
    cli("run", SMOKE, "-o", out, "--threads", 2, "--progress", "none")
    return out


def test_run_equals_cli(tmp_path, cli_file):
    # The file records the build's commit: the CLI and the module must come from one build.
    assert quadmc.git_commit in cli("version").stdout, "rebuild quadmc and quadmc_python together"
    r = quadmc.run(quadmc.Study.load(SMOKE), tmp_path / "py.h5", threads=2)
    assert r.complete and r.samples_total == 2 and r.runs_failed == 0
    assert quadmc.compare(cli_file, tmp_path / "py.h5") == []


def test_compare_sees_a_difference(tmp_path, cli_file):
    other = study_dict(seed=2)
    quadmc.run(other, tmp_path / "seed2.h5")
    assert quadmc.compare(cli_file, tmp_path / "seed2.h5") != []


def test_one_and_two_threads_same_file(tmp_path):
    d = many_samples(6)
    quadmc.run(d, tmp_path / "t1.h5", threads=1)
    quadmc.run(d, tmp_path / "t2.h5", threads=2)
    assert quadmc.compare(tmp_path / "t1.h5", tmp_path / "t2.h5") == []


def test_progress_callback_called(tmp_path):
    calls = []
    quadmc.run(SMOKE, tmp_path / "p.h5", progress=lambda *a: calls.append(a))
    assert calls and calls[-1] == (8, 0, 8)
    assert all(c[2] == 8 for c in calls)
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)


def test_progress_tqdm(tmp_path, capsys):
    quadmc.run(SMOKE, tmp_path / "bar.h5", progress=True)
    assert "8/8" in capsys.readouterr().err


def interrupted_then_resumed(tmp_path, error, raise_it):
    d = many_samples()
    path = write_study(tmp_path, d)
    whole = tmp_path / "whole.h5"
    cli("run", path, "-o", whole, "--threads", 1, "--progress", "none")
    out = tmp_path / "cut.h5"
    variants = len(quadmc.Study.from_dict(d).variants)

    def progress(done, failed, total):
        if done >= variants:  # after the first sample: deterministic, no timer
            raise_it()

    with pytest.raises(error):
        quadmc.run(path, out, threads=1, progress=progress, flush_every=1)
    partial = tmp_path / "cut.h5.partial"
    assert partial.exists() and not out.exists()
    r = quadmc.run(path, out, threads=1, resume=True)
    assert r.complete and 0 < r.samples_skipped < r.samples_total
    assert "already done" in r.log
    assert quadmc.compare(whole, out) == []
    assert not partial.exists()


def test_keyboard_interrupt_then_resume(tmp_path):
    import _thread

    def interrupt():
        _thread.interrupt_main()  # as Ctrl-C: raised by the signal check, not the callback
    interrupted_then_resumed(tmp_path, KeyboardInterrupt, interrupt)


def test_sigint_then_resume(tmp_path):
    import signal

    def interrupt():
        os.kill(os.getpid(), signal.SIGINT)  # a real Ctrl-C's signal, sent at a known point
    interrupted_then_resumed(tmp_path, KeyboardInterrupt, interrupt)


def test_keyboard_interrupt_raised_in_callback_then_resume(tmp_path):
    def interrupt():
        raise KeyboardInterrupt
    interrupted_then_resumed(tmp_path, KeyboardInterrupt, interrupt)


def test_exception_in_callback_stops_cleanly(tmp_path):
    def boom():
        raise RuntimeError("boom in progress")
    interrupted_then_resumed(tmp_path, RuntimeError, boom)


def test_run_refuses_existing_output(tmp_path):
    quadmc.run(SMOKE, tmp_path / "x.h5")
    with pytest.raises(RuntimeError, match="exists"):
        quadmc.run(SMOKE, tmp_path / "x.h5")
    assert quadmc.run(SMOKE, tmp_path / "x.h5", force=True).complete


@pytest.mark.parametrize("kwargs, error", [
    ({"threads": "2"}, TypeError),
    ({"threads": -1}, ValueError),
    ({"resume": 1}, TypeError),
    ({"shard": 3}, TypeError),
    ({"progress": 5}, TypeError),
    ({"output": 5}, TypeError),
    ({"study": 5}, TypeError),
    ({"flush_every": 0}, ValueError),
])
def test_run_bad_arguments(tmp_path, kwargs, error):
    args = {"study": SMOKE, "output": tmp_path / "bad.h5", **kwargs}
    with pytest.raises(error):
        quadmc.run(**args)


def test_shard_and_bad_shard(tmp_path):
    r = quadmc.run(SMOKE, tmp_path / "s1.h5", shard="1/2")
    assert r.samples_total == 1
    with pytest.raises((ValueError, RuntimeError)):
        quadmc.run(SMOKE, tmp_path / "s2.h5", shard="2/1")


def test_read_and_effects(tmp_path, cli_file):
    df = quadmc.read(cli_file)
    assert len(df) == 8 and set(df.variant.unique()) == set(quadmc.Study.load(SMOKE).variants)
    from_file = quadmc.effects(cli_file, metrics=["energy_J"], n_boot=200)
    from_frame = quadmc.effects(df, metrics=["energy_J"], n_boot=200)
    assert list(from_file.term) and set(from_file.term) == set(from_frame.term)
    a = from_file.set_index("term")["effect"]
    b = from_frame.set_index("term")["effect"]
    for t in a.index:
        assert a[t] == pytest.approx(b[t], rel=1e-12, abs=1e-15)
    with pytest.raises(TypeError):
        quadmc.effects(3)
