#!/usr/bin/env python3
"""Writes the seed corpus of the engine harness, tests/fuzz/corpus/engine/.

Each seed is one meaningful case in the byte encoding of fuzz_input.h and
the field order of fuzz_engine.c (decode_problem, then the mode's own
fields).  Numbers are written as raw doubles (selector 255), so a seed
holds the exact value; a 0 selector takes the field's default.  Run from
anywhere:

    python3 tests/fuzz/gen_seeds.py        # rewrites the corpus
    AVA_FUZZ_VERBOSE=1 build/tests/fuzz/fuzz_engine_replay tests/fuzz/corpus/engine

(the second line shows each seed decoded and the status of every call).
Keep the seeds in step with the decoder when its field order changes."""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "corpus", "engine")

# mode byte (mod 8), rheology kinds (mod 5), R kinds (mod 11): fuzz_engine.c
SOLVE, CALIBRATE, FIT, COLUMN = 0, 5, 6, 7
NOREM_Q, NOREM_AB, MU_I, CUSTOM, PRESET = range(5)
(R_NULL, R_NONE, R_CONSTANT, R_EXP_BASE, R_EXP_MEAN, R_EXP_BAD, R_LINEAR,
 R_TABLE, R_CALLBACK, R_BALANCE, R_DIFFUSIVE) = range(11)
NAN_SELECTOR = 224        # the first special value, NaN


class Seed:
    def __init__(self):
        self.b = bytearray()

    def u8(self, v):
        self.b.append(v & 0xFF)
        return self

    def u16(self, v):
        self.b += struct.pack("<H", v)
        return self

    def unit(self, x):           # fz_unit: x in [0, 1]
        return self.u16(round(x * 65535))

    def num(self, v):            # any real field, the exact double
        self.b.append(255)
        self.b += struct.pack("<d", v)
        return self

    def default(self):           # a *_d field: its default
        return self.u8(0)

    def nan(self):
        return self.u8(NAN_SELECTOR)

    def points(self, n):         # 2 + u16 % (max - 1); n <= 24 fits every mode
        return self.u16(n - 2)


def problem_tail(s, slip=None, points=201, heights=0, policy=0, tol=None):
    """slip, points, heights, policy, tolerance, flags."""
    s.num(slip) if slip is not None else s.default()
    s.points(points)
    s.u8(heights)
    s.u8(policy)
    s.num(tol) if tol is not None else s.default()
    s.u8(0)                       # flags: err given, no interrupt


def slope(s, angle, height, density=None, gravity=None):
    s.num(angle).num(height)
    s.num(density) if density is not None else s.default()
    s.num(gravity) if gravity is not None else s.default()


def norem_q(s, friction, q, viscosity=200.0, cohesion=None, k=None, n=None):
    s.u8(NOREM_Q)
    s.num(cohesion) if cohesion is not None else s.default()
    s.num(friction)
    s.num(k) if k is not None else s.default()
    s.num(viscosity)
    s.num(n) if n is not None else s.default()
    s.num(q)


def rke_tail(s):
    s.u8(0)                       # parameters given (255: NULL)


seeds = {}

# 1. The paper's law with exponential R from a mean, Table 1 style.
s = Seed().u8(SOLVE)
norem_q(s, 0.2554, 1.0737)
slope(s, 18.0, 2.4)
s.u8(R_EXP_MEAN).num(700.0).num(0.24)
rke_tail(s)
problem_tail(s, points=201)
s.u8(100)                          # profile capacity = points
s.u8(64)                           # describe into 64 bytes
s.num(1.2)                         # interpolate at z = 1.2 m
seeds["01-buser-bartelt-exponential"] = s

# 2. Bingham preset with slip: a plug below the surface.
s = Seed().u8(SOLVE).u8(PRESET).u8(2)
slope(s, 30.0, 2.0)
s.u8(R_NULL)
problem_tail(s, slip=0.7, points=51)
s.u8(100).u8(32).num(0.5)
seeds["02-bingham-slip"] = s

# 3. mu(I) with its defaults on a 25 degree slope.
s = Seed().u8(1).u8(MU_I)
for _ in range(5):
    s.default()
slope(s, 25.0, 2.0)
s.u8(R_NONE)
problem_tail(s, points=101)
s.u8(100).u8(80).num(1.0)
seeds["03-mu-i"] = s

# 4. Herschel-Bulkley written in C, constant R, policy ALLOW.
s = Seed().u8(2).u8(CUSTOM)
s.num(500.0).num(0.1).num(50.0).num(0.5).num(0.3)
s.u8(0)                            # no fault
s.u8(0)                            # stress function given
s.u8(1)                            # with a label
s.default()                        # shear_rate_scale
slope(s, 35.0, 1.5)
s.u8(R_CONSTANT).num(300.0)
rke_tail(s)
problem_tail(s, points=33, policy=1)
s.u8(100).u8(20).num(0.75)
seeds["04-custom-herschel-bulkley"] = s

# 5. Local production-decay balance below the yield angle, ALLOW: branches.
s = Seed().u8(3)
norem_q(s, 0.6, 0.9)
slope(s, 30.0, 2.0)
s.u8(R_BALANCE).num(0.3).num(0.5)
rke_tail(s)
problem_tail(s, points=41, policy=1)
s.u8(100).u8(50).num(1.0).num(1.5).num(0.2)
seeds["05-balance-branches"] = s

# 6. Norem with alpha and beta, diffusive R with a value at the top.
s = Seed().u8(4).u8(NOREM_AB)
s.default().num(0.25).default().num(200.0).default()
s.num(0.4).num(0.8).u8(0)          # alpha, beta, production_decay NaN
slope(s, 30.0, 2.0)
s.u8(R_DIFFUSIVE).num(0.4).num(0.8).num(0.02)
s.u8(0).default()                  # base: zero flux
s.u8(130).num(100.0)               # top: R = 100 J/m^3
s.u8(16)                           # 24 cells
rke_tail(s)
problem_tail(s, points=21)
s.u8(100).u8(90).num(0.3)
seeds["06-diffusive"] = s

# 7. Tabulated R (4 nodes) and given output heights.
s = Seed().u8(SOLVE).u8(PRESET).u8(5)
slope(s, 27.0, 2.0)
s.u8(R_TABLE).u8(2).u8(0)          # n = 4, covering [0, h] in order
s.num(3000.0)                      # node 0: z = 0
s.unit(0.3).num(1500.0)            # node 1: jitter, value
s.unit(0.6).num(0.0)               # node 2
s.num(0.0)                         # node 3: z = h
rke_tail(s)
s.default()                        # slip
s.points(11)
s.u8(224)                          # given heights, valid
for i in range(9):
    s.unit((i * 37 % 10) / 10)
s.u8(0).default().u8(0)
s.u8(100).u8(40).num(1.9)
seeds["07-table-heights"] = s

# 8. R(z) from a C callback that raises the interrupt flag after 500 calls.
s = Seed().u8(SOLVE)
norem_q(s, 0.2, 1.0)
slope(s, 32.0, 1.8)
s.u8(R_CALLBACK).u8(200).num(1500.0).num(0.2).u16(499)
rke_tail(s)
problem_tail(s, points=64)
s.u8(100).u8(10).num(0.9)
seeds["08-callback-interrupt"] = s

# 9. Angle calibration to U_m = 5.4 m/s.
s = Seed().u8(CALIBRATE)
norem_q(s, 0.2554, 1.0737)
slope(s, 20.0, 2.4)
s.u8(R_EXP_MEAN).num(700.0).num(0.24)
rke_tail(s)
problem_tail(s, points=11)
s.num(5.4).default().u8(0)         # target, default tolerance, work given
seeds["09-calibrate-angle"] = s

# 10. Fit of friction and production_decay to noisy synthetic data.
s = Seed().u8(FIT)
norem_q(s, 0.25, 1.0)
slope(s, 30.0, 2.0)
s.u8(R_EXP_BASE).num(2000.0).num(0.3)
rke_tail(s)
problem_tail(s, points=11)
s.u8(8)                            # 10 data points
s.u8(0)                            # with sigma
s.num(0.01)                        # noise
for i in range(10):
    s.unit((i + 0.5) / 10).u8(0).unit((i * 7 % 10) / 10).num(0.05)
s.u8(0)                            # all points
s.u8(1)                            # two free parameters
s.u8(0).u8(0)                      # friction, start from the problem
s.u8(1).u8(3).default().default()  # production_decay in [0, 2 (1 + q)]
s.num(1.15)                        # the start moves friction by 15 %
s.u8(19)                           # 20 iterations
s.default().default().default()
s.u8(3)                            # residuals and fitted arrays
seeds["10-fit"] = s


def column(s, basal, init, cells_byte=4, duration=0.05):
    s.num(0.3).num(1.0).num(0.01).default().default()   # alpha beta k_R k_T c
    for _ in range(4):
        s.u8(0).default()          # zero flux at both ends, R and heat
    s.u8(basal)                    # basal law: < 160 slip, else friction
    s.default().num(0.3).num(2000.0)   # slip, basal friction, viscosity
    s.u8(cells_byte)
    s.num(duration)
    s.u8(4)                        # output every duration / 5
    s.num(1e-3)                    # tolerance
    s.u8(0)                        # no max_step
    s.u16(0)                       # 200 steps at most
    s.u8(0)                        # policy CLIP
    s.u8(init)


# 11. The column: Buser-Bartelt from rest, R produced and diffused.
s = Seed().u8(COLUMN).u8(PRESET).u8(5)
slope(s, 30.0, 1.0)
s.u8(R_NULL)
problem_tail(s, points=2)
column(s, basal=0, init=0)
seeds["11-column"] = s

# 12. The column on a Coulomb-viscous base, interrupted after 2 samples.
s = Seed().u8(COLUMN)
norem_q(s, 0.3, 0.5)
slope(s, 35.0, 1.2)
s.u8(R_NULL)
problem_tail(s, points=2)
column(s, basal=200, init=4 | 8, cells_byte=2)
s.u8(1)                            # stop after 2 samples
seeds["12-column-basal-interrupt"] = s

# 13. An invalid slope (angle NaN): a status with a message.
s = Seed().u8(SOLVE).u8(PRESET).u8(0)
s.nan().num(2.0).default().default()
s.u8(R_NONE)
problem_tail(s, points=11)
s.u8(100).u8(0)
seeds["13-invalid-angle"] = s

os.makedirs(OUT, exist_ok=True)
for name in os.listdir(OUT):
    if name.endswith(".bin"):
        os.remove(os.path.join(OUT, name))
for name, s in sorted(seeds.items()):
    with open(os.path.join(OUT, name + ".bin"), "wb") as f:
        f.write(bytes(s.b))
print("wrote %d seeds to %s" % (len(seeds), OUT))
