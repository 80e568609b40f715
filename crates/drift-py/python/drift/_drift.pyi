"""Type stubs of the compiled module drift._drift (see the drift package docstring).

Quaternions are [w, x, y, z] rotating the sensor frame into the earth frame (ENU unless
frame="ned"). Arrays in are any (N, 3) array-like; arrays out are float64.
"""

import os
from typing import Any, Dict, Literal, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
F64Array = npt.NDArray[np.float64]
Frame = Literal["enu", "ned"]
PresetName = Literal["strong", "medium", "weak"]
Init = Union[Literal["fqa", "identity"], Sequence[float], npt.NDArray[np.floating]]
FilterName = Literal["gi", "madgwick", "mahony", "kalman", "adaptive"]
ModeName = Literal["none", "fixed", "category", "auto", "online", "rest"]
CategoryName = Literal["L1", "M1", "H1", "L2", "M2", "H2"]

__version__: str

def integrate(
    gyr: ArrayLike,
    acc: Optional[ArrayLike] = None,
    mag: Optional[ArrayLike] = None,
    *,
    fs: Optional[float] = None,
    t: Optional[ArrayLike] = None,
    init: Optional[Init] = None,
    frame: Frame = "enu",
    integrator: Literal["euler", "exact"] = "euler",
    use_mag: bool = True,
) -> F64Array:
    """GI: gyroscope integration (Brock & Ohgi 2016, eq. 1-2). Returns (N, 4) float64
    quaternions [w, x, y, z], sensor -> earth frame. init defaults to "fqa" when acc is
    given, "identity" otherwise. use_mag=False ignores mag (6D)."""

def madgwick(
    gyr: ArrayLike,
    acc: ArrayLike,
    mag: Optional[ArrayLike] = None,
    *,
    fs: Optional[float] = None,
    t: Optional[ArrayLike] = None,
    beta: Optional[float] = None,
    preset: Optional[PresetName] = None,
    init: Optional[Init] = None,
    frame: Frame = "enu",
    use_mag: bool = True,
) -> F64Array:
    """CF1, Madgwick's filter (MARG with mag, IMU-only without or with use_mag=False). beta
    in rad/s overrides the preset (strong 0.4, medium 0.15, weak 0.05 = default). Returns
    (N, 4) float64 quaternions [w, x, y, z], sensor -> earth frame."""

def mahony(
    gyr: ArrayLike,
    acc: ArrayLike,
    mag: Optional[ArrayLike] = None,
    *,
    fs: Optional[float] = None,
    t: Optional[ArrayLike] = None,
    kp: Optional[float] = None,
    ki: Optional[float] = None,
    preset: Optional[PresetName] = None,
    init: Optional[Init] = None,
    frame: Frame = "enu",
    use_mag: bool = True,
) -> F64Array:
    """CF2, Mahony's complementary filter. kp (1/s), ki (1/s^2) override the preset (strong
    1.0/0.01, medium 0.6/0.01, weak 0.2/0.01 = default); use_mag=False ignores mag (6D).
    Returns (N, 4) float64 quaternions [w, x, y, z], sensor -> earth frame."""

def kalman(
    gyr: ArrayLike,
    acc: ArrayLike,
    mag: Optional[ArrayLike] = None,
    *,
    fs: Optional[float] = None,
    t: Optional[ArrayLike] = None,
    wk: Optional[float] = None,
    preset: Optional[PresetName] = None,
    tau: Optional[float] = None,
    gyro_var: Optional[float] = None,
    quat_var: Optional[float] = None,
    init_var: Optional[float] = None,
    gn_iters: Optional[int] = None,
    init: Optional[Init] = None,
    frame: Frame = "enu",
    use_mag: bool = True,
) -> F64Array:
    """KF, Yun & Bachmann's quaternion Kalman filter. wk overrides the preset (strong 0.07,
    medium 0.04, weak 0.01 = default); use_mag=False ignores mag (6D). Returns (N, 4)
    float64 quaternions [w, x, y, z], sensor -> earth frame."""

def fqa(acc: ArrayLike, mag: Optional[ArrayLike] = None, *, frame: Frame = "enu", use_mag: bool = True) -> F64Array:
    """Static attitude per sample (Factored Quaternion Algorithm): (N, 4) float64
    quaternions [w, x, y, z], sensor -> earth frame; NaN where acc is unusable; heading 0
    without mag or with use_mag=False."""

@overload
def estimate(
    gyr: ArrayLike,
    acc: ArrayLike,
    mag: Optional[ArrayLike] = None,
    *,
    fs: Optional[float] = None,
    t: Optional[ArrayLike] = None,
    filter: FilterName = "madgwick",
    compensation: ModeName = "none",
    preset: Optional[PresetName] = None,
    beta: Optional[float] = None,
    kp: Optional[float] = None,
    ki: Optional[float] = None,
    wk: Optional[float] = None,
    b: Optional[float] = None,
    category: Optional[CategoryName] = None,
    init: Optional[Init] = None,
    frame: Frame = "enu",
    report: Literal[False] = False,
    offline: bool = False,
    use_mag: bool = True,
    gyro_range: Optional[float] = None,
    acc_range: Optional[float] = None,
) -> F64Array: ...
@overload
def estimate(
    gyr: ArrayLike,
    acc: ArrayLike,
    mag: Optional[ArrayLike] = None,
    *,
    fs: Optional[float] = None,
    t: Optional[ArrayLike] = None,
    filter: FilterName = "madgwick",
    compensation: ModeName = "none",
    preset: Optional[PresetName] = None,
    beta: Optional[float] = None,
    kp: Optional[float] = None,
    ki: Optional[float] = None,
    wk: Optional[float] = None,
    b: Optional[float] = None,
    category: Optional[CategoryName] = None,
    init: Optional[Init] = None,
    frame: Frame = "enu",
    report: Literal[True],
    offline: bool = False,
    use_mag: bool = True,
    gyro_range: Optional[float] = None,
    acc_range: Optional[float] = None,
) -> Tuple[F64Array, Dict[str, Any]]:
    """Drift compensation + fusion filter (Brock & Ohgi 2016 §6.2) with the CLI's names;
    b with compensation="category" replaces the category's bias rate, in H2 too.
    offline=True: the adaptive filter's whole-take entry point (the CLI's --offline;
    filter="adaptive", compensation="none"). use_mag=False: mag is ignored, a 6D run (the
    CLI's --no-mag). gyro_range (°/s), acc_range (g): full scales for the adaptive filter's
    saturation stage (--gyro-range / --acc-range; None: learned). Returns (N, 4) float64 quaternions [w, x, y, z], sensor -> earth
    frame; with report=True also a dict (n, filter, compensation, category, rest_found,
    mag_used, diagnostics, survey, bias: the adaptive filter's (N, 3) gyro-offset estimate
    in rad/s, else None)."""

def classify(gyr: ArrayLike, fs: Optional[float] = None) -> Dict[str, Any]:
    """Motion category ("L1" ... "H2") and Table 2 statistics of a take's gyro (rad/s)."""

def compensate(
    gyr: ArrayLike,
    acc: Optional[ArrayLike] = None,
    *,
    fs: Optional[float] = None,
    t: Optional[ArrayLike] = None,
    compensation: ModeName = "auto",
    b: Optional[float] = None,
    category: Optional[CategoryName] = None,
) -> F64Array:
    """The compensation stage alone: corrected gyro, (N, 3) float64 rad/s."""

def e_ip(est: ArrayLike, gt: ArrayLike) -> F64Array:
    """E_IP per sample (eq. 7), (N,) float64; est, gt (N, 4) quaternions [w, x, y, z]."""

def e_rms(est: ArrayLike, gt: ArrayLike, mask: Optional[ArrayLike] = None) -> Optional[Dict[str, Any]]:
    """E_RMS (eq. 8): e_rms, e_ip_mean, n, est_missing; None when nothing is scored."""

def e_rms_euler(est: ArrayLike, gt: ArrayLike, mask: Optional[ArrayLike] = None) -> Optional[Dict[str, Any]]:
    """E_RMS per ZYX Euler angle (eq. 9), rad: yaw, pitch, roll, n, est_missing."""

def relative_change(e_filter: float, e_gi: float) -> Optional[float]:
    """RC (eq. 10): (e_filter - e_gi) / e_gi, or None."""

def broad_errors(est: ArrayLike, gt: ArrayLike, mask: Optional[ArrayLike] = None) -> Optional[Dict[str, Any]]:
    """The BROAD metric, degrees: total_deg, heading_deg, inclination_deg, n, est_missing."""

def truth_from_markers(a: ArrayLike, b: ArrayLike, c: ArrayLike, d: Optional[ArrayLike] = None) -> F64Array:
    """Marker body -> lab quaternions [w, x, y, z] (F, 4) from four (F, 3) markers (§3.2)."""

def read_take(path: Union[str, "os.PathLike[str]"]) -> Dict[str, Any]:
    """A take CSV as numpy arrays: t, gyr, acc, mag, gt ([w, x, y, z]), movement, fs."""

def read_mcap(path: Union[str, "os.PathLike[str]"]) -> Dict[str, Dict[str, Any]]:
    """An MCAP log: location -> take dict (as read_take)."""

class FilterState:
    """A saved filter state; assign it to Filter.state to resume."""

    @property
    def filter(self) -> str:
        """The class name of the filter it belongs to."""
    @property
    def quaternion(self) -> F64Array:
        """(4,) float64 [w, x, y, z], sensor -> earth frame."""

class Filter:
    """Base of the streaming filters. Quaternions [w, x, y, z], sensor -> earth frame.
    Built with use_mag=False, a filter ignores the mag given to update / update_batch."""

    def update(
        self,
        gyr: ArrayLike,
        acc: Optional[ArrayLike] = None,
        mag: Optional[ArrayLike] = None,
        dt: Optional[float] = None,
    ) -> F64Array:
        """One sample ((3,) each); dt in s, default 1/fs. Returns (4,) float64 [w, x, y, z]."""
    def update_batch(
        self,
        gyr: ArrayLike,
        acc: Optional[ArrayLike] = None,
        mag: Optional[ArrayLike] = None,
        *,
        fs: Optional[float] = None,
        t: Optional[ArrayLike] = None,
    ) -> F64Array:
        """(N, 3) blocks; returns (N, 4) float64 quaternions [w, x, y, z]."""
    @property
    def quaternion(self) -> F64Array:
        """The current orientation, (4,) float64 [w, x, y, z]."""
    @property
    def state(self) -> FilterState: ...
    @state.setter
    def state(self, state: FilterState) -> None: ...
    def reset(self) -> None: ...
    @property
    def diagnostics(self) -> Dict[str, Any]:
        """updates, skipped, gyro_only, mag_degraded (+ clipping for Adaptive: gyro_samples,
        gyro_intervals, acc_samples, acc_intervals, bridge_switches; + stage flags with
        compensation)."""
    @property
    def params(self) -> Dict[str, float]: ...

class Integrator(Filter):
    def __init__(
        self,
        *,
        fs: Optional[float] = None,
        init: Optional[Init] = None,
        frame: Frame = "enu",
        integrator: Literal["euler", "exact"] = "euler",
        use_mag: bool = True,
    ) -> None: ...

class Madgwick(Filter):
    def __init__(
        self,
        *,
        beta: Optional[float] = None,
        preset: Optional[PresetName] = None,
        fs: Optional[float] = None,
        init: Optional[Init] = None,
        frame: Frame = "enu",
        use_mag: bool = True,
    ) -> None: ...

class Mahony(Filter):
    def __init__(
        self,
        *,
        kp: Optional[float] = None,
        ki: Optional[float] = None,
        preset: Optional[PresetName] = None,
        fs: Optional[float] = None,
        init: Optional[Init] = None,
        frame: Frame = "enu",
        use_mag: bool = True,
    ) -> None: ...

class Pipeline(Filter):
    """Streaming compensation stage + filter, configured like drift.estimate."""

    def __init__(
        self,
        filter: FilterName = "madgwick",
        compensation: ModeName = "none",
        *,
        fs: Optional[float] = None,
        preset: Optional[PresetName] = None,
        beta: Optional[float] = None,
        kp: Optional[float] = None,
        ki: Optional[float] = None,
        wk: Optional[float] = None,
        b: Optional[float] = None,
        category: Optional[CategoryName] = None,
        init: Optional[Init] = None,
        frame: Frame = "enu",
        use_mag: bool = True,
    ) -> None: ...

class Kalman(Filter):
    def __init__(
        self,
        *,
        wk: Optional[float] = None,
        preset: Optional[PresetName] = None,
        tau: Optional[float] = None,
        gyro_var: Optional[float] = None,
        quat_var: Optional[float] = None,
        init_var: Optional[float] = None,
        gn_iters: Optional[int] = None,
        fs: Optional[float] = None,
        init: Optional[Init] = None,
        frame: Frame = "enu",
        use_mag: bool = True,
    ) -> None: ...

class Adaptive(Filter):
    def __init__(
        self,
        *,
        fs: Optional[float] = None,
        init: Optional[Init] = None,
        frame: Frame = "enu",
        use_mag: bool = True,
    ) -> None: ...
