"""Reading results files: the layout of schemas/results.md, and refusal of unknown formats."""

import h5py
import numpy as np
import pytest

import synthetic
from quadmc_report import io as rio


def test_reads_the_layout(tmp_path):
    path = synthetic.write(tmp_path / "r.h5", n_samples=3,
                           params={"peak": ("/wind/gusts/1/peak", [1.0, 2.0, 3.0])},
                           failures={(1, 2): (1, "diverged: |V| > 100 m/s")})
    res = rio.load(path)
    assert res.n_runs == 48 and res.n_variants == 16
    assert res.variant_names[0] == "simplified" and res.variant_names[-1] == \
        "gyro+centripetal+drag+wind"
    assert res.variant_factors()[5] == {"gyro": 0, "centripetal": 1, "drag": 0, "wind": 1,
                                        "rotor_inertia": 0}
    assert res.reference_variant() == 0
    assert res.param_pointers["peak"] == "/wind/gusts/1/peak"
    assert np.array_equal(res.params["peak"], np.repeat([1.0, 2.0, 3.0], 16))
    assert res.metric_units["energy_J"] == "J"
    failed = np.flatnonzero(res.status != 0)
    assert list(failed) == [18] and res.status_name(res.status[18]) == "diverged"
    assert res.message[18].startswith("diverged")
    assert set(res.trajectories[0]) == set(res.variant_names)
    assert res.trajectories[0]["full" if "full" in res.variant_names else "wind"][
        "position"].shape[1] == 3


def test_refuses_unknown_format_version(tmp_path):
    path = synthetic.write(tmp_path / "v99.h5", n_samples=2, format_version=99)
    with pytest.raises(rio.FormatError, match="unsupported results format_version 99"):
        rio.load(path)


def test_refuses_a_file_that_is_not_quadmc_results(tmp_path):
    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "openmc-statepoint"
        f.attrs["format_version"] = 1
    with pytest.raises(rio.FormatError, match="not a quadmc results file"):
        rio.load(str(path))


def test_runs_not_done_are_dropped_not_counted_as_failures(tmp_path):
    path = synthetic.write(tmp_path / "partial.h5", n_samples=2)
    with h5py.File(path, "a") as f:
        f["runs/done"][20:] = 0
        f["runs/status"][20:] = -1  # the runner's "not run" code
    res = rio.load(path)
    assert res.n_runs == 20 and res.attrs["runs_not_done"] == 12
    assert np.all(res.status == 0)


def test_status_names_from_an_hdf5_enum(tmp_path):
    path = synthetic.write(tmp_path / "enum.h5", n_samples=1, failures={(0, 1): (2, "threw")})
    with h5py.File(path, "a") as f:
        codes = f["runs/status"][()]
        del f["runs/status"]
        dt = h5py.enum_dtype({"ok": 0, "diverged": 1, "exception": 2, "timeout": 3},
                             basetype="i1")
        f.create_dataset("runs/status", data=codes, dtype=dt)
    res = rio.load(path)
    assert res.status_name(res.status[1]) == "exception"
