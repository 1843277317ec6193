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


def test_a_file_that_is_not_hdf5_is_a_format_error(tmp_path):
    path = tmp_path / "notes.h5"
    path.write_text("not HDF5\n")
    with pytest.raises(rio.FormatError, match="not readable as HDF5"):
        rio.load(str(path))


def test_a_quadmc_file_without_runs_is_a_format_error(tmp_path):
    path = tmp_path / "empty.h5"
    with h5py.File(path, "w") as f:
        f.attrs["format"], f.attrs["format_version"] = "quadmc-results", 1
    with pytest.raises(rio.FormatError, match="required object"):
        rio.load(str(path))


def test_dataframe_has_one_tidy_row_per_flown_run(tmp_path):
    pd = pytest.importorskip("pandas")
    from quadmc_report.frame import read_frame
    path = synthetic.write(tmp_path / "r.h5", n_samples=3,
                           params={"peak": ("/wind/gusts/1/peak", [1.0, 2.0, 3.0])},
                           failures={(1, 2): (1, "diverged: |V| > 100 m/s")})
    with h5py.File(path, "a") as f:  # one run never flown: not a row
        f["runs/done"][47] = 0
        f["runs/status"][47] = -1
    df = read_frame(path)
    assert isinstance(df, pd.DataFrame) and len(df) == 47
    assert list(df.columns[:8]) == ["run_id", "sample_id", "variant_id", "variant", "status",
                                    "message", "reference", "wall_time_s"]
    raw = h5py.File(path, "r")
    assert np.array_equal(df.energy_J.to_numpy(), raw["metrics/energy_J"][:47], equal_nan=True)
    assert np.array_equal(df.run_id.to_numpy(), np.arange(47))
    row = df.loc[df.run_id == 18].iloc[0]
    assert (row.status, row.variant, row.sample_id) == ("diverged", df.variant.cat.categories[2], 1)
    assert row.message.startswith("diverged") and np.isnan(row.energy_J)
    assert df.reference.sum() == 3 and set(df.variant[df.reference]) == {"simplified"}
    assert list(df.peak.unique()) == [1.0, 2.0, 3.0]
    assert df.gyro.dtype == np.int8
    assert np.array_equal(df.gyro.to_numpy(), raw["factors/gyro"][:47])
    assert df.attrs["units"]["energy_J"] == "J" and df.attrs["pointers"]["peak"] == \
        "/wind/gusts/1/peak"
    assert df.attrs["study"]["name"] == "synthetic"
    # Tidy: a groupby over names works without any decoding.
    means = df[df.status == "ok"].groupby("variant")["energy_J"].mean()
    assert means.index[0] == "simplified" and np.isfinite(means.iloc[0])


def test_dataframe_of_a_choice_of_objects_is_categorical(tmp_path):
    pytest.importorskip("pandas")
    from quadmc_report.frame import read_frame
    choices = [{"xx": 0.081, "yy": 0.081, "zz": 0.142}, {"xx": 0.081, "yy": 0.142, "zz": 0.081}]
    study = {"name": "c", "parameters": [{"name": "inertia", "pointer": "/vehicle/inertia",
                                          "choice": {"values": choices}}],
             "factors": {"variants": {"simplified": {}}}}
    path = synthetic.write(tmp_path / "c.h5", n_samples=4,
                           variants=synthetic.PAPER_VARIANTS[:1], study=study,
                           params={"inertia": ("/vehicle/inertia", [0, 1, 1, 0])})
    df = read_frame(path)
    assert str(df.inertia.dtype) == "category"
    assert df.inertia.tolist()[1] == '{"xx": 0.081, "yy": 0.142, "zz": 0.081}'


def test_dataframe_prefixes_a_parameter_named_like_a_toggle(tmp_path):
    pytest.importorskip("pandas")
    from quadmc_report.frame import read_frame
    path = synthetic.write(tmp_path / "ri.h5", n_samples=2,
                           params={"rotor_inertia": ("/vehicle/rotor_inertia", [3e-5, 6e-5])})
    df = read_frame(path)
    assert df["rotor_inertia"].dtype == np.int8  # the toggle
    assert list(df["param:rotor_inertia"].unique()) == [3e-5, 6e-5]
    assert df.attrs["pointers"]["param:rotor_inertia"] == "/vehicle/rotor_inertia"
