#!/usr/bin/env python3
"""Largest fluid speed per PART and hydrostatic pressure sections of a still basin, from the
CSVs of `surge partvtk -savecsv <dir>/p -onlytype:-all,+fluid -vars:idp,vel,rhop,press,mass,h`
(docs/vr.md section 7).

    basin_probe.py speed <dir>
    basin_probe.py sections <dir> <y> <t0> <t1> <B> [2d]

`sections`: Shepard interpolation of p = B((rho/1000)^7 - 1) with each particle's Mass/rho and
Hvar (Wendland) at x = 7.5, 18.6, 25 m and z = 2, 5, 8, 11 m (y = <y>), averaged over the PARTs
with t0 <= t <= t1; error |p - rho0 g (H - z)| / (rho0 g H), H = 15 m, as tests/vr_run.rs.
"""
import glob
import math
import sys


def parts(d):
    for f in sorted(glob.glob(d + "/p_0*.csv")):
        lines = open(f).read().splitlines()
        t = float(lines[1].split(";")[0])
        hi = next(i for i, l in enumerate(lines) if l.startswith("Pos.x"))
        col = {h.split(" ")[0]: k for k, h in enumerate(lines[hi].split(";"))}
        rows = [l.split(";") for l in lines[hi + 1:] if l.count(";") > 5]
        yield f, t, col, rows


def speed(d):
    for f, t, col, rows in parts(d):
        vmax, where = 0.0, None
        for c in rows:
            v = math.sqrt(sum(float(c[col[k]]) ** 2 for k in ("Vel.x", "Vel.y", "Vel.z")))
            if v > vmax:
                vmax, where = v, [round(float(c[col[k]]), 2) for k in ("Pos.x", "Pos.y", "Pos.z")]
        print(f"t {t:.3f} n {len(rows)} vmax {vmax:.3f} at {where}")


def sections(d, y0, t0, t1, b, two_d):
    def w(r, h):
        q = r / h
        if q >= 2:
            return 0.0
        a = 7 / (4 * math.pi * h * h) if two_d else 21 / (16 * math.pi * h ** 3)
        return a * (1 - q / 2) ** 4 * (2 * q + 1)

    xs, zs = [7.5, 18.6, 25.0], [2.0, 5.0, 8.0, 11.0]
    acc, n = {}, 0
    for _, t, col, rows in parts(d):
        if t < t0 - 1e-3 or t > t1 + 1e-3:
            continue
        p = [tuple(float(c[col[k]]) for k in ("Pos.x", "Pos.y", "Pos.z", "Rhop", "Mass", "Hvar"))
             for c in rows]
        for x in xs:
            for z in zs:
                num = den = 0.0
                for (px, py, pz, r, m, h) in p:
                    if abs(px - x) > 2 * h or abs(pz - z) > 2 * h:
                        continue
                    wt = w(math.sqrt((px - x) ** 2 + (py - y0) ** 2 + (pz - z) ** 2), h) * m / r
                    num += wt * b * ((r / 1000) ** 7 - 1)
                    den += wt
                acc[(x, z)] = acc.get((x, z), 0.0) + num / den
        n += 1
    worst = {}
    for x in xs:
        for z in zs:
            e = abs(acc[(x, z)] / n - 1000 * 9.81 * (15 - z)) / (1000 * 9.81 * 15)
            worst[x] = max(worst.get(x, 0.0), e)
    print("PARTs", n, "worst error coarse/transition/fine",
          " / ".join(f"{worst[x]:.4f}" for x in xs))


if __name__ == "__main__":
    a = sys.argv
    if len(a) >= 3 and a[1] == "speed":
        speed(a[2])
    elif len(a) >= 7 and a[1] == "sections":
        sections(a[2], float(a[3]), float(a[4]), float(a[5]), float(a[6]), len(a) > 7)
    else:
        sys.exit(__doc__)
