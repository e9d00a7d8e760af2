"""NetCDF files (CF units, exact round trip, no dask), file modes, and copies of the log."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from contextlib import contextmanager

import numpy as np
import pytest
from scipy.io import netcdf_file

from vfoadr.simulation import results as R
from vfoadr.simulation.results import Recorder, Signal, SimulationResult, atomic_write, cf_units

ODD = (
    Signal("eta", ("x", "phi"), ("m", "rad"), "configuration η"),
    Signal("e_p", ("s1", "s2"), ("-", "-"), "position error"),
    Signal("d_hat", ("x", "psi"), ("m/s²", "rad/s²"), "disturbance ε̂"),
    Signal("raw", ("a b", "1st", "a_b"), ("", "N m", "1"), ""),
    Signal("raw_a", ("b",), ("kg",), "collides with raw.a b / raw.a_b as raw_a_b"),
)


def odd_result(n: int = 57) -> SimulationResult:
    rng = np.random.default_rng(1)
    t = np.arange(n) * 0.01
    signals = {s.name: rng.standard_normal((n, s.size)) for s in ODD}
    signals["eta"][3, 0] = np.nan
    signals["raw"][5, 1] = np.inf
    signals["raw"][6, 2] = -0.0
    attrs = {
        "vehicle": "paper-airship",
        "h": 0.001,
        "steps": 100_000,
        "big": 2**40,
        "count": np.int64(3),
        "ratio": np.float64(0.25),
        "ok": True,
        "metrics": {"e_p": 0.5, "nested": [1, 2.5, None]},
        "not a name": "kept",
        "empty": "",
    }
    return SimulationResult(t, signals, {s.name: s for s in ODD}, attrs)


def assert_same(back: SimulationResult, res: SimulationResult) -> None:
    np.testing.assert_array_equal(back.t, res.t)
    assert list(back.signals) == list(res.signals)
    for name, arr in res.signals.items():
        assert back.specs[name] == res.specs[name]
        assert back[name].dtype == np.float64 and back[name].shape == arr.shape
        # bit for bit (NaN, inf and the sign of zero included)
        assert back[name].tobytes() == np.ascontiguousarray(arr).tobytes(), name


# --------------------------------------------------------------------------------------------
# CF units


def test_cf_units():
    assert cf_units("m") == "m"
    assert cf_units("N m") == "N m"
    assert cf_units("-") == "1"
    assert cf_units(" - ") == "1"
    assert cf_units("1") == "1"
    assert cf_units("m/s²") == "m/s2"
    assert cf_units("rad/s³") == "rad/s3"
    assert cf_units("m s⁻¹") == "m s-1"
    assert cf_units("") is None


def test_every_netcdf_variable_has_one_cf_unit(tmp_path):
    res = odd_result()
    res.to_netcdf(tmp_path / "r.nc")
    with netcdf_file(tmp_path / "r.nc", "r", mmap=False) as f:
        assert f.Conventions == b"CF-1.8"
        assert list(f.dimensions) == ["time"]
        units = {name: getattr(v, "units", None) for name, v in f.variables.items()}
        signals = {name: getattr(v, "vfoadr_signal", None) for name, v in f.variables.items()}
        for name, var in f.variables.items():
            assert var.dimensions == ("time",), name
            assert var.data.dtype == np.dtype(">f8")
    assert units["time"] == b"s"
    assert units["eta_x"] == b"m" and units["eta_phi"] == b"rad"
    assert units["e_p_s1"] == b"1" and units["e_p_s2"] == b"1"
    assert units["d_hat_x"] == b"m/s2" and units["d_hat_psi"] == b"rad/s2"
    assert units["raw_a_b"] is None  # unknown unit: no attribute, not a wrong one
    assert units["raw_1st"] == b"N m"
    assert all(u is None or b"," not in u for u in units.values())
    # the three names that collide once made safe stay apart
    assert signals["raw_a_b"] == b"raw" and signals["raw_a_b_1"] == b"raw"
    assert signals["raw_a_b_2"] == b"raw_a"


def test_xarray_reads_the_cf_file(tmp_path):
    xr = pytest.importorskip("xarray")
    res = odd_result()
    res.to_netcdf(tmp_path / "r.nc")
    with xr.open_dataset(tmp_path / "r.nc") as ds:
        assert ds["time"].dtype == np.float64  # "s" is not decoded into timedeltas
        assert ds["e_p_s2"].attrs["units"] == "1"
        assert ds["eta_x"].attrs["long_name"] == "configuration η: x"
        assert ds.attrs["vehicle"] == "paper-airship"
        assert_same(SimulationResult.from_xarray(ds.load()), res)
    cf = res.to_xarray(layout="cf")
    assert set(cf.data_vars) == set(ds.data_vars)
    assert_same(SimulationResult.from_xarray(cf), res)
    with pytest.raises(ValueError, match="layout"):
        res.to_xarray(layout="wide")


# --------------------------------------------------------------------------------------------
# round trip


def test_netcdf_round_trip_is_exact(tmp_path):
    res = odd_result()
    res.to_netcdf(tmp_path / "r.nc")
    back = SimulationResult.from_netcdf(tmp_path / "r.nc")
    assert_same(back, res)
    a = back.attrs
    assert a["vehicle"] == "paper-airship" and a["h"] == 0.001 and a["steps"] == 100_000
    assert a["count"] == 3 and a["ratio"] == 0.25 and a["ok"] == 1 and a["empty"] == ""
    assert json.loads(a["metrics"]) == res.attrs["metrics"]  # as before: JSON text
    assert json.loads(a["big"]) == 2**40  # beyond NetCDF-3's 32-bit integers
    assert a["not a name"] == "kept"
    assert "Conventions" not in a and "vfoadr_layout" not in a
    assert set(a) == set(res.attrs)


def test_round_trip_of_an_empty_and_a_real_result(tmp_path):
    empty = SimulationResult(
        np.zeros(0), {"eta": np.zeros((0, 2))}, {"eta": ODD[0]}, {"status": "stopped"}
    )
    empty.to_netcdf(tmp_path / "e.nc")
    assert_same(SimulationResult.from_netcdf(tmp_path / "e.nc"), empty)

    from vfoadr.simulation import simulate
    from vfoadr.vehicles import paper_ellipsoid

    r = simulate(paper_ellipsoid(), np.zeros(6), t_final=1.0, h=0.01, tau=[0.3, 0, 0, 0, 0, 0.05])
    r.to_netcdf(tmp_path / "r.nc")
    assert_same(SimulationResult.from_netcdf(tmp_path / "r.nc"), r)


def test_files_of_the_earlier_layout_are_still_read(tmp_path):
    pytest.importorskip("xarray")
    res = odd_result()
    del res.attrs["big"]  # the earlier writer (xarray, NetCDF-3) could not store it
    # earlier versions wrote the "signals" layout through xarray
    res.to_xarray().to_netcdf(tmp_path / "old.nc", engine="scipy")
    back = SimulationResult.from_netcdf(tmp_path / "old.nc")
    np.testing.assert_array_equal(back["eta"], res["eta"])
    assert back.specs["d_hat"].units == ("m/s²", "rad/s²")


def test_64_bit_offsets_above_the_classic_limit(tmp_path, monkeypatch):
    assert R._nc_header(200, ["time", "a"], [{}, {}], {})[1] == 1
    # 300 variables of 2**20 doubles end beyond 2 GiB: the 64-bit offset format
    assert R._nc_header(2**20, ["v"] * 300, [{}] * 300, {})[1] == 2
    with pytest.raises(ValueError, match="samples"):
        R._nc_header(2**28, ["v"], [{}], {})
    res = odd_result(200)
    monkeypatch.setattr(R, "_CLASSIC_LIMIT", 0)  # as if the file were beyond 2 GiB
    res.to_netcdf(tmp_path / "v2.nc")
    with netcdf_file(tmp_path / "v2.nc", "r", mmap=False) as f:
        assert f.version_byte == 2
    assert_same(SimulationResult.from_netcdf(tmp_path / "v2.nc"), res)


def test_bad_signal_shape_is_refused_and_nothing_is_left(tmp_path):
    res = odd_result()
    res.signals["eta"] = res["eta"][:, :1]
    with pytest.raises(ValueError, match="eta"):
        res.to_netcdf(tmp_path / "r.nc")
    assert list(tmp_path.iterdir()) == []


NO_DASK = """
import sys
import numpy as np
from vfoadr.simulation.results import SimulationResult, Signal
s = Signal("eta", ("x",), ("m",), "")
r = SimulationResult(np.arange(3.0), {"eta": np.ones((3, 1))}, {"eta": s})
r.to_netcdf(sys.argv[1])
back = SimulationResult.from_netcdf(sys.argv[1])
bad = sorted(m for m in ("xarray", "dask", "distributed", "pandas") if m in sys.modules)
assert not bad, bad
"""


def test_netcdf_write_and_read_import_neither_xarray_nor_dask(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-c", NO_DASK, str(tmp_path / "r.nc")], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr


# --------------------------------------------------------------------------------------------
# modes


@contextmanager
def umask(mask: int):
    old = os.umask(mask)
    try:
        yield
    finally:
        os.umask(old)


def mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.mark.parametrize("mask", [0o022, 0o027, 0o002])
def test_files_and_folders_get_the_umask_mode(tmp_path, mask):
    res = odd_result()
    with umask(mask):
        res.to_netcdf(tmp_path / "r.nc")
        res.to_csv(tmp_path / "r.csv")
        with atomic_write(tmp_path / "x.txt") as tmp:
            with open(tmp, "w") as f:
                f.write("x")
        folder = R.make_temp_dir(prefix=".run.", dir=tmp_path)
    for name in ("r.nc", "r.csv", "x.txt"):
        assert mode(tmp_path / name) == 0o666 & ~mask, name
    assert mode(folder) == 0o777 & ~mask
    assert os.path.basename(folder).startswith(".run.")
    assert sorted(p.name for p in tmp_path.iterdir() if p.is_file()) == ["r.csv", "r.nc", "x.txt"]


def test_atomic_write_leaves_the_old_file_on_failure(tmp_path):
    target = tmp_path / "f.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_write(target) as tmp:
        with open(tmp, "w") as f:
            f.write("half")
        raise RuntimeError("disk full")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["f.txt"]


# --------------------------------------------------------------------------------------------
# copies


def test_recorder_hands_its_buffers_over_without_copying():
    specs = (Signal("a", ("u", "v"), ("m", "m"), ""), Signal("b", ("w",), ("s",), ""))
    rec = Recorder(specs, n_steps=10)
    for k in range(10):
        rec.record(0.1 * k, {"a": [k, -k], "b": [2 * k]})
    res = rec.result({"x": 1})
    assert np.shares_memory(res.t, rec.t)
    assert np.shares_memory(res["a"], rec.data["a"]) and np.shares_memory(res["b"], rec.data["b"])
    np.testing.assert_array_equal(res["a"][:, 1], -np.arange(10.0))
    np.testing.assert_array_equal(res.t, 0.1 * np.arange(10))


def test_recorder_result_is_not_changed_by_later_records_and_short_logs_are_copied():
    specs = (Signal("a", ("u",), ("m",), ""),)
    rec = Recorder(specs, n_steps=100)
    for k in range(60):
        rec.record(float(k), {"a": [k]})
    res = rec.result()
    assert np.shares_memory(res["a"], rec.data["a"])  # most of the buffer is used
    rec.record(60.0, {"a": [-1]})
    assert len(res.t) == 60 and res["a"][-1, 0] == 59.0

    short = Recorder(specs, n_steps=100)
    for k in range(3):
        short.record(float(k), {"a": [k]})
    small = short.result()
    assert not np.shares_memory(small["a"], short.data["a"])  # keeps no big buffer alive
    assert small["a"].base is None or small["a"].base.size == 3
    np.testing.assert_array_equal(small["a"][:, 0], [0.0, 1.0, 2.0])


def test_netcdf_write_needs_no_copy_of_the_log(tmp_path):
    import tracemalloc

    n = 200_000
    spec = Signal("big", tuple(f"c{i}" for i in range(8)), ("m",) * 8, "")
    res = SimulationResult(np.arange(n, dtype=float), {"big": np.ones((n, 8))}, {"big": spec})
    size = res["big"].nbytes
    tracemalloc.start()
    try:
        res.to_netcdf(tmp_path / "big.nc")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 0.3 * size  # one column at a time, not the whole (big-endian) log
