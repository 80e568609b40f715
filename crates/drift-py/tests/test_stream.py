"""Streaming classes: per-sample == batch, resume from a saved state, reset, counters."""

from __future__ import annotations

import numpy as np
import pytest

import drift
from conftest import FS

CLASSES = [
    ("Integrator", lambda **k: drift.Integrator(**k), lambda d, **k: drift.integrate(d["gyr"], d["acc"], d["mag"], init="identity", **k)),
    ("Madgwick", lambda **k: drift.Madgwick(**k), lambda d, **k: drift.madgwick(d["gyr"], d["acc"], d["mag"], **k)),
    ("Mahony", lambda **k: drift.Mahony(**k), lambda d, **k: drift.mahony(d["gyr"], d["acc"], d["mag"], **k)),
    ("Kalman", lambda **k: drift.Kalman(**k), lambda d, **k: drift.kalman(d["gyr"], d["acc"], d["mag"], **k)),
    ("Adaptive", lambda **k: drift.Adaptive(**k), lambda d, **k: drift.estimate(d["gyr"], d["acc"], d["mag"], filter="adaptive", **k)),
]
IDS = [c[0] for c in CLASSES]


@pytest.mark.parametrize("name,make,batch", CLASSES, ids=IDS)
def test_update_equals_batch(fast_short, name, make, batch):
    d = {k: fast_short[k][3600:4400] for k in ("gyr", "acc", "mag")}
    want = batch(d, fs=FS)
    f = make(fs=FS)
    got = np.array([f.update(g, a, m) for g, a, m in zip(d["gyr"], d["acc"], d["mag"])])
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(f.quaternion, want[-1])
    f2 = make()
    got2 = np.array([f2.update(g, a, m, 1.0 / FS) for g, a, m in zip(d["gyr"], d["acc"], d["mag"])])
    np.testing.assert_array_equal(got2, want)
    f3 = make(fs=FS)
    np.testing.assert_array_equal(f3.update_batch(d["gyr"], d["acc"], d["mag"]), want)


@pytest.mark.parametrize("name,make,batch", CLASSES, ids=IDS)
def test_resume_from_state(fast_short, name, make, batch):
    d = fast_short
    want = batch(d, fs=FS)
    half = len(want) // 2
    f = make(fs=FS)
    f.update_batch(d["gyr"][:half], d["acc"][:half], d["mag"][:half])
    saved = f.state
    assert saved.filter == name
    np.testing.assert_array_equal(saved.quaternion, want[half - 1])
    rest = f.update_batch(d["gyr"][half:], d["acc"][half:], d["mag"][half:])
    np.testing.assert_array_equal(rest, want[half:])
    g = make(fs=FS)
    g.state = saved
    np.testing.assert_array_equal(g.update_batch(d["gyr"][half:], d["acc"][half:], d["mag"][half:]), want[half:])
    # The saved state is a copy: running on does not change it.
    np.testing.assert_array_equal(saved.quaternion, want[half - 1])


@pytest.mark.parametrize("name,make,batch", CLASSES, ids=IDS)
def test_reset_and_diagnostics(fast_short, name, make, batch):
    d = {k: fast_short[k][:500].copy() for k in ("gyr", "acc", "mag")}
    d["gyr"][10] = np.nan
    d["acc"][20] = 0.0
    d["mag"][30] = np.nan
    f = make(fs=FS)
    first = f.update_batch(d["gyr"], d["acc"], d["mag"])
    diag = f.diagnostics
    counters = {"updates", "skipped", "gyro_only", "mag_degraded"}
    assert set(diag) == (counters | {"clipping"} if name == "Adaptive" else counters)
    assert diag["updates"] + diag["skipped"] == 500
    assert diag["skipped"] >= 1  # the NaN gyro
    if name in ("Madgwick", "Mahony"):
        assert diag["gyro_only"] == 1 and diag["mag_degraded"] == 1
    f.reset()
    zero = {"updates": 0, "skipped": 0, "gyro_only": 0, "mag_degraded": 0}
    if name == "Adaptive":
        zero["clipping"] = dict.fromkeys(diag["clipping"], 0)
    assert f.diagnostics == zero
    np.testing.assert_array_equal(f.update_batch(d["gyr"], d["acc"], d["mag"]), first)


def test_params_and_repr():
    f = drift.Madgwick(preset="strong")
    assert f.params == {"beta": 0.4}
    assert repr(f) == "Madgwick(beta=0.4)"
    m = drift.Mahony(kp=0.5)
    assert m.params == {"kp": 0.5, "ki": 0.01}
    assert isinstance(m, drift.Filter) and isinstance(m.state, drift.FilterState)
    assert "Mahony" in repr(m.state)


def test_ned_stream_matches_ned_batch(fast_short):
    d = {k: fast_short[k][:300] for k in ("gyr", "acc", "mag")}
    f = drift.Madgwick(fs=FS, frame="ned")
    np.testing.assert_array_equal(
        f.update_batch(d["gyr"], d["acc"], d["mag"]),
        drift.madgwick(d["gyr"], d["acc"], d["mag"], fs=FS, frame="ned"),
    )
    np.testing.assert_array_equal(f.state.quaternion, f.quaternion)
