#!/usr/bin/env python3
"""Independent reference for the pinned eval vectors (tools/eval/tests/vectors).

Writes gt.txt / est.txt (a helix ground truth at 100 Hz, a 30 Hz estimate with clock
jitter, a rigid + scale misalignment and smooth perturbations) and prints the ATE / RPE
figures that tools/eval/tests/eval_test.cpp pins. Pure Python (no numpy), written from the TUM
RGB-D benchmark definitions, with a different algorithm than the C++ code where one
exists: the rotation of the alignment by Horn's quaternion method (largest eigenvector
of the 4x4 matrix N, Jacobi eigen-solver) instead of an SVD; Umeyama's scale as
sum(d_c . R m_c) / sum(|m_c|^2). Not run by ctest; rerun by hand:
    python3 tools/eval/tests/vectors/reference.py tools/eval/tests/vectors
"""
import math
import sys


def quat_to_R(qx, qy, qz, qw):
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    x, y, z, w = qx / n, qy / n, qz / n, qw / n
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]


def R_to_quat(R):
    t = R[0][0] + R[1][1] + R[2][2]
    if t > 0:
        s = math.sqrt(t + 1) * 2
        return ((R[2][1] - R[1][2]) / s, (R[0][2] - R[2][0]) / s, (R[1][0] - R[0][1]) / s, 0.25 * s)
    raise ValueError("trace <= 0 not needed here")


def axis_angle(ax, ay, az, angle):
    n = math.sqrt(ax * ax + ay * ay + az * az)
    s = math.sin(angle / 2)
    return (ax / n * s, ay / n * s, az / n * s, math.cos(angle / 2))


def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def matvec(R, v):
    return [sum(R[i][k] * v[k] for k in range(3)) for i in range(3)]


def matmul(A, B):
    n, m, p = len(A), len(B), len(B[0])
    return [[sum(A[i][k] * B[k][j] for k in range(m)) for j in range(p)] for i in range(n)]


def T44(t, q):
    R = quat_to_R(*q)
    return [R[0] + [t[0]], R[1] + [t[1]], R[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]


def inv44(T):
    R = [row[:3] for row in T[:3]]
    Rt = [[R[j][i] for j in range(3)] for i in range(3)]
    t = [-x for x in matvec(Rt, [T[0][3], T[1][3], T[2][3]])]
    return [Rt[0] + [t[0]], Rt[1] + [t[1]], Rt[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]]


def jacobi_eig(A, sweeps=100):
    """Eigen-decomposition of a symmetric matrix by cyclic Jacobi rotations."""
    n = len(A)
    A = [row[:] for row in A]
    V = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    for _ in range(sweeps):
        off = sum(A[i][j] ** 2 for i in range(n) for j in range(n) if i != j)
        if off < 1e-30:
            break
        for p in range(n):
            for q in range(p + 1, n):
                if abs(A[p][q]) < 1e-300:
                    continue
                theta = (A[q][q] - A[p][p]) / (2 * A[p][q])
                t = (1.0 if theta >= 0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1))
                c = 1 / math.sqrt(t * t + 1)
                s = t * c
                for k in range(n):
                    akp, akq = A[k][p], A[k][q]
                    A[k][p], A[k][q] = c * akp - s * akq, s * akp + c * akq
                for k in range(n):
                    apk, aqk = A[p][k], A[q][k]
                    A[p][k], A[q][k] = c * apk - s * aqk, s * apk + c * aqk
                for k in range(n):
                    vkp, vkq = V[k][p], V[k][q]
                    V[k][p], V[k][q] = c * vkp - s * vkq, s * vkp + c * vkq
    return [A[i][i] for i in range(n)], V


def horn_align(model, data, with_scale):
    """data ~ s R model + t (Horn 1987, quaternion form)."""
    n = len(model)
    mm = [sum(p[k] for p in model) / n for k in range(3)]
    md = [sum(p[k] for p in data) / n for k in range(3)]
    mc = [[p[k] - mm[k] for k in range(3)] for p in model]
    dc = [[p[k] - md[k] for k in range(3)] for p in data]
    S = [[sum(mc[i][a] * dc[i][b] for i in range(n)) for b in range(3)] for a in range(3)]
    Sxx, Sxy, Sxz = S[0]
    Syx, Syy, Syz = S[1]
    Szx, Szy, Szz = S[2]
    N = [[Sxx + Syy + Szz, Syz - Szy, Szx - Sxz, Sxy - Syx],
         [Syz - Szy, Sxx - Syy - Szz, Sxy + Syx, Szx + Sxz],
         [Szx - Sxz, Sxy + Syx, -Sxx + Syy - Szz, Syz + Szy],
         [Sxy - Syx, Szx + Sxz, Syz + Szy, -Sxx - Syy + Szz]]
    w, V = jacobi_eig(N)
    k = max(range(4), key=lambda i: w[i])
    q0, qx, qy, qz = (V[0][k], V[1][k], V[2][k], V[3][k])
    R = quat_to_R(qx, qy, qz, q0)
    s = 1.0
    if with_scale:
        s = sum(sum(d[a] * r[a] for a in range(3)) for d, r in zip(dc, (matvec(R, m) for m in mc))) / \
            sum(sum(x * x for x in m) for m in mc)
    Rm = matvec(R, mm)
    t = [md[a] - s * Rm[a] for a in range(3)]
    return R, t, s


def stats(e):
    n = len(e)
    s = sorted(e)
    mean = sum(e) / n
    med = s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])
    return {"rmse": math.sqrt(sum(x * x for x in e) / n), "mean": mean, "median": med,
            "std": math.sqrt(sum((x - mean) ** 2 for x in e) / n), "min": s[0], "max": s[-1], "n": n}


def read(path):
    out = {}
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        v = [float(x) for x in line.split()]
        out[v[0]] = v[1:]
    return out


def associate(a_keys, b_keys, offset, max_diff):
    cand = sorted((abs(a - (b + offset)), a, b) for a in a_keys for b in b_keys if abs(a - (b + offset)) < max_diff)
    ua, ub, m = set(), set(), []
    for _, a, b in cand:
        if a not in ua and b not in ub:
            ua.add(a)
            ub.add(b)
            m.append((a, b))
    return sorted(m)


def closest(L, t):
    # Nearest element of a sorted list; ties to the lower index (no ties occur in these vectors).
    best = min(range(len(L)), key=lambda i: (abs(L[i] - t), i))
    return best


def rpe(gt, est, delta, unit):
    sg, se = sorted(gt), sorted(est)
    idx = list(range(len(se))) if unit == "frames" else se
    pairs = []
    for i in range(len(se)):
        j = closest(idx, idx[i] + delta)
        if j != len(se) - 1:
            pairs.append((i, j))
    dts = sorted(b - a for a, b in zip(sg[:-1], sg[1:]))
    n = len(dts)
    med = dts[n // 2] if n % 2 else 0.5 * (dts[n // 2 - 1] + dts[n // 2])
    tr, rot = [], []
    for i, j in pairs:
        g0, g1 = sg[closest(sg, se[i])], sg[closest(sg, se[j])]
        if abs(g0 - se[i]) > 2 * med or abs(g1 - se[j]) > 2 * med:
            continue
        E = lambda k: T44(est[k][0:3], est[k][3:7])
        G = lambda k: T44(gt[k][0:3], gt[k][3:7])
        de = matmul(inv44(E(se[j])), E(se[i]))
        dg = matmul(inv44(G(g1)), G(g0))
        err = matmul(inv44(de), dg)
        tr.append(math.sqrt(err[0][3] ** 2 + err[1][3] ** 2 + err[2][3] ** 2))
        c = (err[0][0] + err[1][1] + err[2][2] - 1) / 2
        rot.append(math.acos(max(-1.0, min(1.0, c))))
    return stats(tr), stats([r * 180 / math.pi for r in rot])


def generate(folder):
    gt_lines, est_lines = [], []
    q_mis = axis_angle(0.3, -1.0, 0.5, 0.8)
    t_mis = [0.7, -1.2, 0.4]
    scale = 0.8
    R_mis = quat_to_R(*q_mis)
    for k in range(300):  # 3 s at 100 Hz
        t = 1000.0 + 0.01 * k
        p = [1.5 * math.cos(0.9 * (t - 1000)), 1.5 * math.sin(0.9 * (t - 1000)), 0.3 * (t - 1000)]
        q = axis_angle(0.1, 1.0, 0.2, 0.6 * (t - 1000))
        gt_lines.append("%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f" % ((t,) + tuple(p) + q))
    for j in range(88):  # 30 Hz, +3 ms offset, 2 ms jitter
        t = 1000.003 + j / 30.0 + 0.002 * math.sin(1.7 * j)
        tt = t - 1000
        p = [1.5 * math.cos(0.9 * tt), 1.5 * math.sin(0.9 * tt), 0.3 * tt]
        p = [p[0] + 0.01 * math.sin(3.1 * j), p[1] + 0.008 * math.cos(2.3 * j), p[2] + 0.0005 * j]
        # est = (scale R_mis)^-1 (p - t_mis): aligning est onto gt has to find s = 1/0.8.
        v = [p[a] - t_mis[a] for a in range(3)]
        Rt = [[R_mis[b][a] for b in range(3)] for a in range(3)]
        e = [x * scale for x in matvec(Rt, v)]
        q = qmul(axis_angle(0.1, 1.0, 0.2, 0.6 * tt + 0.01 * math.sin(j)), (0.0, 0.0, 0.0, 1.0))
        q = qmul((-q_mis[0], -q_mis[1], -q_mis[2], q_mis[3]), q)
        est_lines.append("%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f" % ((t,) + tuple(e) + q))
    open(folder + "/gt.txt", "w").write("# pinned eval vector: ground truth (see reference.py)\n" + "\n".join(gt_lines) + "\n")
    open(folder + "/est.txt", "w").write("# pinned eval vector: estimate (see reference.py)\n" + "\n".join(est_lines) + "\n")


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "."
    generate(folder)
    gt, est = read(folder + "/gt.txt"), read(folder + "/est.txt")
    m = associate(list(gt), list(est), 0.0, 0.02)
    data = [gt[a][0:3] for a, b in m]
    model = [est[b][0:3] for a, b in m]
    print("pairs", len(m))
    for name, ws in (("rigid", False), ("sim", True)):
        R, t, s = horn_align(model, data, ws)
        err = []
        for mp, dp in zip(model, data):
            a = matvec(R, mp)
            err.append(math.sqrt(sum((s * a[k] + t[k] - dp[k]) ** 2 for k in range(3))))
        st = stats(err)
        print(name, "scale %.12f" % s, " ".join("%s %.12f" % (k, st[k]) for k in ("rmse", "mean", "median", "std", "min", "max")))
    raw = [math.sqrt(sum((mp[k] - dp[k]) ** 2 for k in range(3))) for mp, dp in zip(model, data)]
    print("none", " ".join("%s %.12f" % (k, v) for k, v in stats(raw).items()))
    for delta, unit in ((1, "frames"), (1.0, "s")):
        tr, rot = rpe(gt, est, delta, unit)
        print("rpe", unit, "n", tr["n"], "trans_rmse %.12f mean %.12f median %.12f max %.12f" % (tr["rmse"], tr["mean"], tr["median"], tr["max"]),
              "rot_rmse_deg %.12f mean %.12f max %.12f" % (rot["rmse"], rot["mean"], rot["max"]))


if __name__ == "__main__":
    main()
