"""Whole-array functions: shapes, dtypes, array-likes, time and frame options."""

from __future__ import annotations

import numpy as np
import pytest

import drift
from conftest import FS, same_rotation

FILTERS = [
    ("integrate", lambda d, **k: drift.integrate(d["gyr"], d["acc"], d["mag"], **k)),
    ("madgwick", lambda d, **k: drift.madgwick(d["gyr"], d["acc"], d["mag"], **k)),
    ("mahony", lambda d, **k: drift.mahony(d["gyr"], d["acc"], d["mag"], **k)),
]


@pytest.mark.parametrize("name,run", FILTERS, ids=[f[0] for f in FILTERS])
def test_output_is_n_by_4_float64_unit_quaternions(fast_short, name, run):
    q = run(fast_short, fs=FS)
    assert q.shape == (5000, 4) and q.dtype == np.float64
    assert q.flags["C_CONTIGUOUS"] and q.flags["WRITEABLE"]
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)


@pytest.mark.parametrize("name,run", FILTERS, ids=[f[0] for f in FILTERS])
def test_array_likes_give_identical_results(fast_short, name, run):
    d = {k: fast_short[k][:300] for k in ("gyr", "acc", "mag")}
    want = run(d, fs=FS)
    # Lists of lists (exact f64), Fortran order, non-contiguous views: bit-identical.
    as_list = {k: v.tolist() for k, v in d.items()}
    fortran = {k: np.asfortranarray(v) for k, v in d.items()}
    strided = {k: np.repeat(v, 2, axis=0)[::2] for k, v in d.items()}
    assert not strided["gyr"].flags["C_CONTIGUOUS"] or strided["gyr"].base is not None
    transposed = {k: np.ascontiguousarray(v.T).T for k, v in d.items()}
    for variant in (as_list, fortran, strided, transposed):
        np.testing.assert_array_equal(run(variant, fs=FS), want)
    # float32 input is converted to float64 first: same as converting it ourselves.
    f32 = {k: v.astype(np.float32) for k, v in d.items()}
    f32_as_64 = {k: v.astype(np.float32).astype(np.float64) for k, v in d.items()}
    np.testing.assert_array_equal(run(f32, fs=FS), run(f32_as_64, fs=FS))
    ints = {k: np.round(v).astype(np.int64) for k, v in d.items()}
    assert run(ints, fs=FS).shape == (300, 4)


def test_timestamps_equal_fixed_rate_when_uniform(fast_short):
    d = fast_short
    n = 1000
    t = np.arange(n) / FS
    a = drift.madgwick(d["gyr"][:n], d["acc"][:n], d["mag"][:n], fs=FS)
    b = drift.madgwick(d["gyr"][:n], d["acc"][:n], d["mag"][:n], t=t)
    np.testing.assert_allclose(a, b, atol=1e-12)


def test_timestamps_are_used(fast_short):
    d = fast_short
    g = np.tile([0.0, 0.0, 1.0], (11, 1))
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 1.0, 1.1, 1.2, 1.3])
    q = drift.integrate(g, t=t, init="identity", integrator="exact")
    # Sample 0 takes dt = t[1] - t[0]; the total angle is 1.4 rad about z.
    np.testing.assert_allclose(q[-1], [np.cos(0.7), 0, 0, np.sin(0.7)], atol=1e-12)


def test_integrate_closed_form():
    w = np.array([0.3, -0.5, 0.8])
    g = np.tile(w, (1000, 1))
    q = drift.integrate(g, fs=500.0, integrator="exact")  # identity start without acc
    angle = np.linalg.norm(w) * 2.0
    axis = w / np.linalg.norm(w)
    want = np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])
    np.testing.assert_allclose(q[-1], want, atol=1e-10)


@pytest.mark.parametrize("name,run", FILTERS, ids=[f[0] for f in FILTERS])
def test_ned_is_the_enu_result_rotated(fast_short, name, run):
    enu = run(fast_short, fs=FS)
    ned = run(fast_short, fs=FS, frame="ned")
    r = np.array([0.0, np.sqrt(0.5), np.sqrt(0.5), 0.0])  # ENU -> NED
    w0, x0, y0, z0 = r
    w1, x1, y1, z1 = enu.T
    rq = np.stack([
        w0 * w1 - x0 * x1 - y0 * y1 - z0 * z1,
        w0 * x1 + x0 * w1 + y0 * z1 - z0 * y1,
        w0 * y1 - x0 * z1 + y0 * w1 + z0 * x1,
        w0 * z1 + x0 * y1 - y0 * x1 + z0 * w1,
    ], axis=1)
    assert same_rotation(rq, ned).max() < 1e-12


def test_init_given_is_in_the_output_frame(fast_short):
    d = fast_short
    q0 = d["gt"][0] / np.linalg.norm(d["gt"][0])
    zero = np.zeros((1, 3))
    acc = d["acc"][:1]
    enu = drift.madgwick(zero, acc, fs=FS, beta=0.0, init=q0)
    np.testing.assert_allclose(enu[0], q0, atol=1e-12)
    ned = drift.madgwick(zero, acc, fs=FS, beta=0.0, init=q0, frame="ned")
    np.testing.assert_allclose(ned[0], q0, atol=1e-12)
    # Not normalised in, normalised out.
    np.testing.assert_allclose(drift.madgwick(zero, acc, fs=FS, beta=0.0, init=3 * q0)[0], q0, atol=1e-12)
    ident = drift.madgwick(zero, acc, fs=FS, beta=0.0, init="identity")
    np.testing.assert_array_equal(ident[0], [1.0, 0.0, 0.0, 0.0])


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """v rotated by unit quaternion q [w, x, y, z] (sensor -> earth)."""
    w, u = q[0], q[1:]
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def test_fqa_start_levels_the_sensor(fast_short):
    d = fast_short
    q = drift.madgwick(d["gyr"][:1], d["acc"][:1], d["mag"][:1], fs=FS)
    a = d["acc"][0]
    up = rotate(q[0], a)
    np.testing.assert_allclose(up, [0.0, 0.0, np.linalg.norm(a)], atol=1e-9)
    # Heading from the magnetometer: the horizontal field points North (+y in ENU).
    m = rotate(q[0], d["mag"][0])
    assert abs(m[0]) < 1e-9 and m[1] > 0
    # In NED the field points North = +x, and gravity is read on -z (up).
    qn = drift.madgwick(d["gyr"][:1], d["acc"][:1], d["mag"][:1], fs=FS, frame="ned")
    mn = rotate(qn[0], d["mag"][0])
    assert abs(mn[1]) < 1e-9 and mn[0] > 0
    np.testing.assert_allclose(rotate(qn[0], a), [0.0, 0.0, -np.linalg.norm(a)], atol=1e-9)


def test_presets_and_gain_overrides(fast_short):
    d = {k: fast_short[k][3700:4200] for k in ("gyr", "acc", "mag")}
    run = lambda **k: drift.madgwick(d["gyr"], d["acc"], d["mag"], fs=FS, **k)  # noqa: E731
    np.testing.assert_array_equal(run(), run(preset="weak"))
    np.testing.assert_array_equal(run(preset="strong"), run(beta=0.4))
    np.testing.assert_array_equal(run(preset="strong", beta=0.05), run())
    assert not np.array_equal(run(preset="strong"), run())
    m = lambda **k: drift.mahony(d["gyr"], d["acc"], d["mag"], fs=FS, **k)  # noqa: E731
    np.testing.assert_array_equal(m(preset="medium"), m(kp=0.6, ki=0.01))
    np.testing.assert_array_equal(m(), m(kp=0.2, ki=0.01))


def test_beta_zero_is_gyro_integration(fast_short):
    d = fast_short
    a = drift.madgwick(d["gyr"], d["acc"], d["mag"], fs=FS, beta=0.0, init="identity")
    b = drift.integrate(d["gyr"], fs=FS, init="identity")
    np.testing.assert_array_equal(a, b)


def test_nonfinite_and_missing_rows_never_give_nan(fast_short):
    d = {k: fast_short[k][:2000].copy() for k in ("gyr", "acc", "mag")}
    d["gyr"][100] = np.nan
    d["acc"][200] = 0.0
    d["acc"][201] = np.inf
    d["mag"][300:400] = np.nan
    d["gyr"][500] = 1e300
    for name, run in FILTERS:
        q = run(d, fs=FS)
        assert np.all(np.isfinite(q)), name
        np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)


def test_empty_input_gives_empty_output():
    q = drift.madgwick(np.zeros((0, 3)), np.zeros((0, 3)), fs=100.0)
    assert q.shape == (0, 4) and q.dtype == np.float64


def test_kalman_runs_and_follows_the_truth(fast):
    d = fast
    q = drift.kalman(d["gyr"], d["acc"], d["mag"], fs=FS)
    assert q.shape == (len(d["gyr"]), 4) and q.dtype == np.float64
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-9)
    e = drift.broad_errors(q, d["gt"], d["movement"])
    assert e is not None and e["inclination_deg"] < 10.0
    np.testing.assert_array_equal(q, drift.kalman(d["gyr"], d["acc"], d["mag"], fs=FS, preset="weak", wk=0.01))
    assert not np.array_equal(q, drift.kalman(d["gyr"], d["acc"], d["mag"], fs=FS, preset="strong"))
    assert not np.array_equal(q, drift.kalman(d["gyr"], d["acc"], d["mag"], fs=FS, quat_var=1e-3))
    with pytest.raises(ValueError, match=r"quat_var: expected a finite gain >= 0"):
        drift.kalman(d["gyr"], d["acc"], fs=FS, quat_var=-1.0)


def test_fqa_per_sample(fast_short):
    d = fast_short
    q = drift.fqa(d["acc"][:100], d["mag"][:100])
    for i in (0, 50, 99):
        a = d["acc"][i]
        np.testing.assert_allclose(rotate(q[i], a), [0, 0, np.linalg.norm(a)], atol=1e-9)
        m = rotate(q[i], d["mag"][i])
        assert abs(m[0]) < 1e-9 and m[1] > 0  # horizontal field on North (+y)
    # The filters' FQA start is this.
    np.testing.assert_allclose(drift.madgwick(d["gyr"][:1], d["acc"][:1], d["mag"][:1], fs=FS)[0], q[0], atol=1e-15)
    acc = d["acc"][:3].copy()
    acc[1] = 0.0
    q = drift.fqa(acc)
    assert np.all(np.isnan(q[1])) and np.all(np.isfinite(q[[0, 2]]))
    qn = drift.fqa(d["acc"][:5], d["mag"][:5], frame="ned")
    np.testing.assert_allclose(rotate(qn[0], d["acc"][0]), [0, 0, -np.linalg.norm(d["acc"][0])], atol=1e-9)
    with pytest.raises(ValueError, match=r"mag: expected 3 rows like"):
        drift.fqa(acc, d["mag"][:2])


def test_clipping_is_reported():
    """The adaptive filter's saturation stage counts what clipped (the CLI's JSON
    `clipping`): a swing clipped in software at 5 rad/s is found in the data, both in the
    report of estimate() and in a stream's diagnostics; the other filters have no entry."""
    fs, n = 200.0, 1400
    t = np.arange(n) / fs
    w = np.where((t >= 3.0) & (t < 3.5), 12.0 * np.sin(np.pi * (t - 3.0) / 0.5), 0.0)
    angle = np.cumsum(w) / fs
    gyr = np.zeros((n, 3))
    gyr[:, 0] = np.minimum(w, 5.0)
    acc = np.stack([np.zeros(n), 9.81 * np.sin(angle), 9.81 * np.cos(angle)], axis=1)
    _, rep = drift.estimate(gyr, acc, fs=fs, filter="adaptive", report=True)
    c = rep["diagnostics"]["clipping"]
    assert c["gyro_intervals"] == 1 and 50 <= c["gyro_samples"] <= 75, c
    assert c["acc_samples"] == 0
    f = drift.Adaptive(fs=fs)
    f.update_batch(gyr, acc)
    assert f.diagnostics["clipping"] == c
    _, rep = drift.estimate(gyr, acc, fs=fs, filter="madgwick", report=True)
    assert "clipping" not in rep["diagnostics"]
