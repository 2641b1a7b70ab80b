#!/usr/bin/env python3
"""The constants of crates/mbd/src/trig.rs, and the check of its accuracy.

    python3 crates/mbd/tools/trig_coefficients.py          # constants, as f64 bit patterns
    python3 crates/mbd/tools/trig_coefficients.py check    # largest error, in ulp, of the
                                                           # method (IEEE doubles, as Rust)
Needs mpmath (a dependency of sympy). Not run by CI: the Rust tests hold the result to the
C library's values; this script is where the coefficients come from and the sub-ulp
claim is checked against 120-bit references.
"""
import math
import random
import struct
import sys

import mpmath as mp


def bits(x):
    return struct.unpack('<Q', struct.pack('<d', x))[0]


def constants():
    mp.mp.prec = 200
    reach = mp.pi / 4 * (1 + mp.mpf(2) ** -20)  # |r| after rounding n, with a margin
    top = reach * reach

    def s(z):  # sin r = r + r·z·S(z)
        return mp.mpf(-1) / 6 if z == 0 else (mp.sin(mp.sqrt(z)) / mp.sqrt(z) - 1) / z

    def c(z):  # cos r = 1 − z/2 + z²·C(z)
        return mp.mpf(-1) / 24 if z == 0 else (mp.cos(mp.sqrt(z)) - 1 + z / 2) / (z * z)

    out = {}
    for name, f in (('S', s), ('C', c)):
        poly, err = mp.chebyfit(f, [0, top], 6, error=True)
        out[name] = [float(k) for k in reversed(poly)]
        print(f'{name}: error of the fit {mp.nstr(err, 3)}')

    def leading(x, n_bits):
        e = mp.floor(mp.log(abs(x), 2))
        q = mp.mpf(2) ** (e - n_bits + 1)
        return mp.nint(x / q) * q

    half_pi = mp.pi / 2
    p1 = leading(half_pi, 33)
    p2 = leading(half_pi - p1, 33)
    p3 = mp.mpf(float(half_pi - p1 - p2))
    out.update(P1=float(p1), P2=float(p2), P3=float(p3), TWO_OVER_PI=float(2 / mp.pi), ROUND=1.5 * 2.0**52)
    print(f'pi/2 - P1 - P2 - P3 = {mp.nstr(half_pi - p1 - p2 - p3, 3)}')
    return out


K = constants()


def two_diff(a, b):
    d = a - b
    bb = d - a
    return d, (a - (d - bb)) + (-b - bb)


def sin_cos(x):
    """trig.rs's sin_cos, operation by operation (Python floats are IEEE doubles)."""
    a = abs(x)
    big = a * K['TWO_OVER_PI'] + K['ROUND']
    n = big - K['ROUND']
    r1 = a - n * K['P1']
    r2, e2 = two_diff(r1, n * K['P2'])
    r, r_lo = two_diff(r2, n * K['P3'] - e2)
    z = r * r
    hz = 0.5 * z
    S, C = K['S'], K['C']
    ps = S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5]))))
    pc = C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5]))))
    s = r + (r * (z * ps) + r_lo * (1.0 - hz))
    c = 1.0 - (hz - (z * z * pc - r * r_lo))
    s, c = [(s, c), (c, -s), (-s, -c), (-c, s)][bits(big) & 3]
    return (-s if math.copysign(1.0, x) < 0 else s), c


def check():
    mp.mp.prec = 120
    random.seed(1)
    sets = {
        '|x| < 1': [random.uniform(-1, 1) for _ in range(30000)],
        '|x| < 300': [random.uniform(-300, 300) for _ in range(30000)],
        '|x| < 1e6': [random.uniform(-1e6, 1e6) for _ in range(20000)],
        'near k.pi/4': [float(k * mp.pi / 4) for k in range(1, 6000)],
    }
    for name, xs in sets.items():
        worst = 0.0
        for x in xs:
            s, c = sin_cos(x)
            for got, f in ((s, mp.sin), (c, mp.cos)):
                exact = f(mp.mpf(x))
                worst = max(worst, float(abs(mp.mpf(got) - exact) / math.ulp(float(exact))))
        print(f'{name:12} largest error {worst:.3f} ulp')


if __name__ == '__main__':
    if sys.argv[1:] == ['check']:
        check()
    else:
        for k, v in K.items():
            for x in v if isinstance(v, list) else [v]:
                print(f'{k:12} 0x{bits(x):016x}  {x!r}')
