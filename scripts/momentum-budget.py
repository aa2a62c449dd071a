#!/usr/bin/env python3
"""The sample's momentum budget in one drop of examples/paper/transmitted_force.impact.

Reads the hammer force (/histories/impact_force) and the forces the grains put on the layers'
top face and on the membrane (/histories/base_force, /histories/membrane_force), and prints, per
time window after the hammer meets the plate, the impulse [N s] each passes beyond its level
before the impact. Plate and grains start and end at rest, so what the hammer gives and neither
the layers nor the membrane take is the sample's momentum in transit plus what local damping
(a force against the absolute frame, not through any contact) takes out of it.

    python3 scripts/momentum-budget.py RESULTS.h5 [MORE.h5 ...]

The hammer (590 kg, HAMMER_KG to change it) rests on the plate before its release, so its
weight is its force's level before the impact.

Needs h5py and numpy (Debian's python3-h5py, or `pip install h5py`); the two README commands
do not.
"""

import os
import sys

import h5py
import numpy as np

WINDOWS_MS = [(0, 1), (1, 2), (2, 3), (3, 5), (5, 10), (10, 20), (20, None)]


def history(h, name):
    return h[f"histories/{name}/time"][:], h[f"histories/{name}/value"][:]


def impulse(t, f, a, b):
    m = (t >= a) & (t < b)
    return np.trapezoid(f[m], t[m]) if m.sum() > 1 else 0.0


def budget(path):
    with h5py.File(path, "r", locking=False) as h:
        ft, fh = history(h, "impact_force")
        bt, fb = history(h, "base_force")
        _, fm = history(h, "membrane_force")
        start = h["drops/start_time"][0]
        duration = h["drops/duration"][0]
    fb, fm = -fb, -fm  # the grains push the walls down: the load they carry is -z
    t0 = ft[np.argmax(fh > 100.0)]  # the hammer meets the plate
    before = (bt > t0 - 3e-3) & (bt < t0)
    b0, m0 = fb[before].mean(), fm[before].mean()
    h0 = float(os.environ.get("HAMMER_KG", "590")) * 9.81  # the hammer at rest on the plate
    end = start + duration
    print(f"{path}: hammer meets the plate at {t0:.6f} s; before it the layers carry {b0 / 1e3:.2f} kN, "
          f"the membrane {m0 / 1e3:.2f} kN, the hammer its weight, {h0 / 1e3:.2f} kN")
    k = np.argmax(fh)
    print(f"  peak hammer force {fh[k] / 1e3:.1f} kN at {1e3 * (ft[k] - t0):.2f} ms; "
          f"the layers then carry {np.interp(ft[k], bt, fb) / 1e3:.1f} kN, "
          f"at most {fb[bt >= t0].max() / 1e3:.1f} kN at {1e3 * (bt[bt >= t0][np.argmax(fb[bt >= t0])] - t0):.2f} ms")
    print("  window [ms] | hammer | layers | membrane | momentum + local damping  [N s]")
    total = np.zeros(4)
    for a, b in WINDOWS_MS:
        lo, hi = t0 + a * 1e-3, (t0 + b * 1e-3) if b is not None else end
        row = np.array([impulse(ft, fh - h0, lo, hi), impulse(bt, fb - b0, lo, hi), impulse(bt, fm - m0, lo, hi), 0.0])
        row[3] = row[0] - row[1] - row[2]
        total += row
        label = f"{a}-{b}" if b is not None else f"{a}-end"
        print(f"  {label:>10} | {row[0]:6.0f} | {row[1]:6.0f} | {row[2]:8.0f} | {row[3]:6.0f}")
    print(f"  {'whole drop':>10} | {total[0]:6.0f} | {total[1]:6.0f} | {total[2]:8.0f} | {total[3]:6.0f}"
          f"  ({100 * total[3] / total[0]:.0f}% of the hammer's)")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for p in sys.argv[1:]:
        budget(p)
