"""Layout of the flat per-run parameter row the compiled kernel reads (one row per batch run).

Every offset is a module-level integer so numba freezes it into the compiled code. :func:`pack`
in :mod:`vfoadr.engine._pack` fills a row from the reference objects; the kernel never sees
Python objects.
"""

from __future__ import annotations

_fields: list[tuple[str, int]] = [
    # vehicle (all at the body origin, row-major 6x6 matrices)
    ("M_INV", 36),
    ("M_RB", 36),
    ("M_A", 36),
    ("D_L", 36),
    ("D_Q", 6),
    ("W", 1),
    ("B", 1),
    ("R_G", 3),
    ("R_B", 3),
    ("GAMMA", 6),
    ("CF_ON", 1),
    ("CF_L", 1),
    ("CF_K", 1),
    ("CF_N", 1),
    # controller
    ("H", 1),
    ("K", 6),
    ("B_HAT", 6),
    ("L1", 6),
    ("L2", 6),
    ("L3", 6),
    ("K_PHI", 1),
    ("K_P", 1),
    ("K_THETA", 1),
    ("K_PSI", 1),
    ("XI_D", 1),
    ("U_D", 1),
    ("SIGMA", 1),
    ("DELTA_P", 1),
    ("DELTA_O", 1),
    ("T_SWITCH", 1),
    ("T_DELTA", 1),
    ("T_OFF", 1),
    ("EPS_FREEZE", 1),
    ("SC_ON", 1),
    ("NU_MAX", 3),
    ("SC_ACC", 1),
    ("A_MAX", 3),
    ("T_F", 1),
    # initial condition and horizon
    ("ETA0", 6),
    ("NU0", 6),
    ("N_STEPS", 1),
    # environment: current 0 none / 1 constant / 2 grid (Gauss-Markov samples), wrench
    ("CUR_TYPE", 1),
    ("CUR_V", 3),
    ("CUR_DT", 1),
    ("WRENCH_ON", 1),
    ("WRENCH", 6),
    # measurement model of η (counter-based noise, see vfoadr.measurement)
    ("NOISE_ON", 1),
    ("NOISE_STD", 6),
    ("NOISE_BIAS", 6),
    ("NOISE_SEED", 1),
    ("WRAP_YAW", 1),
    # metrics: two averaging windows, one sup window
    ("WIN", 4),
    ("SUP", 2),
]

_offsets: dict[str, tuple[int, int]] = {}
_o = 0
for _name, _size in _fields:
    _offsets[_name] = (_o, _size)
    _o += _size
N_PARAMS = _o

M_INV = _offsets["M_INV"][0]
M_RB = _offsets["M_RB"][0]
M_A = _offsets["M_A"][0]
D_L = _offsets["D_L"][0]
D_Q = _offsets["D_Q"][0]
W = _offsets["W"][0]
B = _offsets["B"][0]
R_G = _offsets["R_G"][0]
R_B = _offsets["R_B"][0]
GAMMA = _offsets["GAMMA"][0]
CF_ON = _offsets["CF_ON"][0]
CF_L = _offsets["CF_L"][0]
CF_K = _offsets["CF_K"][0]
CF_N = _offsets["CF_N"][0]
H = _offsets["H"][0]
K = _offsets["K"][0]
B_HAT = _offsets["B_HAT"][0]
L1 = _offsets["L1"][0]
L2 = _offsets["L2"][0]
L3 = _offsets["L3"][0]
K_PHI = _offsets["K_PHI"][0]
K_P = _offsets["K_P"][0]
K_THETA = _offsets["K_THETA"][0]
K_PSI = _offsets["K_PSI"][0]
XI_D = _offsets["XI_D"][0]
U_D = _offsets["U_D"][0]
SIGMA = _offsets["SIGMA"][0]
DELTA_P = _offsets["DELTA_P"][0]
DELTA_O = _offsets["DELTA_O"][0]
T_SWITCH = _offsets["T_SWITCH"][0]
T_DELTA = _offsets["T_DELTA"][0]
T_OFF = _offsets["T_OFF"][0]
EPS_FREEZE = _offsets["EPS_FREEZE"][0]
SC_ON = _offsets["SC_ON"][0]
NU_MAX = _offsets["NU_MAX"][0]
SC_ACC = _offsets["SC_ACC"][0]
A_MAX = _offsets["A_MAX"][0]
T_F = _offsets["T_F"][0]
ETA0 = _offsets["ETA0"][0]
NU0 = _offsets["NU0"][0]
N_STEPS = _offsets["N_STEPS"][0]
CUR_TYPE = _offsets["CUR_TYPE"][0]
CUR_V = _offsets["CUR_V"][0]
CUR_DT = _offsets["CUR_DT"][0]
WRENCH_ON = _offsets["WRENCH_ON"][0]
WRENCH = _offsets["WRENCH"][0]
NOISE_ON = _offsets["NOISE_ON"][0]
NOISE_STD = _offsets["NOISE_STD"][0]
NOISE_BIAS = _offsets["NOISE_BIAS"][0]
NOISE_SEED = _offsets["NOISE_SEED"][0]
WRAP_YAW = _offsets["WRAP_YAW"][0]
WIN = _offsets["WIN"][0]
SUP = _offsets["SUP"][0]

#: Logged columns: the 47 of :data:`vfoadr.simulation.closed_loop.CLOSED_LOOP_SIGNALS`, then t.
N_LOG = 6 + 6 + 6 + 6 + 2 + 3 + 2 + 6 + 6 + 2 + 2 + 1
#: Metric outputs: 2 windows x 7 means, 2 counts, 2 sups, 2 freeze counts.
N_METRICS = 14 + 2 + 2 + 2
#: Status codes of a run.
STATUS_OK, STATUS_SINGULAR, STATUS_NONFINITE = 0, 1, 2


def offsets() -> dict[str, tuple[int, int]]:
    """Name → (offset, size) of every field of the parameter row."""
    return dict(_offsets)
