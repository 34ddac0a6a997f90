#!/usr/bin/env python3
"""Independent reference for fibrilnet's network energy and gradient.

Pure Python (standard library only). Written from the model specification
(doc/model.md) and the network file format in doc/files.md alone, not from the C
sources, so that the two can be compared.

Usage:
  python3 tests/reference/energy_ref.py NETFILE [options]

Options (scaled units: um, uN, pJ, N/m = uN/um):
  -terms LIST            comma-separated subset of stretch,bend,repulsion,link
  -fibril_modulus E      MPa (default 1e4)
  -fibril_diameter d     um (default 0.075)
  -segment_length a      um (default 0.15)
  -k_stretch k           overrides k_f = pi E d^2 / (4 a)
  -k_bend K              overrides K = 3 pi E d^4 / (64 a)
  -repulsion wca|cut|wca_c2  default wca
  -lj_epsilon eps        pJ (default 0.165)
  -lj_sigma sigma        um (default 0.075)
  -link_law linear|bilinear   default linear
  -link_k k1             default 13.3
  -link_k2 k2            default 1330
  -link_strain1 e1       default 0.1
  -gradient_out FILE     one line "gx gy gz" per node (%.17g)

Prints
  energy stretch|bend|repulsion|link|total <value>
  gradient_norm all|free <value>
"""

import math
import sys

TERMS = ("stretch", "bend", "repulsion", "link")


class InputError(Exception):
    pass


# --------------------------------------------------------------------------
# network file
# --------------------------------------------------------------------------


def read_network(path):
    """Return dict with box, nfib, x (list of [x,y,z]), fibril, grip,
    segments [(p,q,rest)], links [(i,j,[(p,q,r)*4])]."""
    with open(path) as f:
        raw = f.readlines()
    lines = []  # (lineno, tokens)
    for n, line in enumerate(raw, 1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        lines.append((n, s.split()))
    pos = 0

    def take(keyword):
        nonlocal pos
        if pos >= len(lines):
            raise InputError("%s: unexpected end of file, expected '%s'" % (path, keyword))
        n, tok = lines[pos]
        if tok[0] != keyword:
            raise InputError("%s:%d: expected '%s', got '%s'" % (path, n, keyword, tok[0]))
        pos += 1
        return n, tok[1:]

    def record(ncols):
        nonlocal pos
        if pos >= len(lines):
            raise InputError("%s: unexpected end of file" % path)
        n, tok = lines[pos]
        if len(tok) != ncols:
            raise InputError("%s:%d: expected %d fields, got %d" % (path, n, ncols, len(tok)))
        pos += 1
        return n, tok

    net = {}
    n, t = take("box")
    net["box"] = [float(v) for v in t]
    n, t = take("fibrils")
    net["nfib"] = int(t[0])
    n, t = take("nodes")
    nn = int(t[0])
    x, fib, grip = [], [], []
    for _ in range(nn):
        n, t = record(5)
        x.append([float(t[0]), float(t[1]), float(t[2])])
        fib.append(int(t[3]))
        grip.append(int(t[4]))
    n, t = take("segments")
    ns = int(t[0])
    segs = []
    for _ in range(ns):
        n, t = record(3)
        p, q = int(t[0]), int(t[1])
        if not (0 <= p < nn and 0 <= q < nn):
            raise InputError("%s:%d: segment node out of range" % (path, n))
        segs.append((p, q, float(t[2])))
    n, t = take("links")
    nl = int(t[0])
    links = []
    for _ in range(nl):
        n, t = record(14)
        i, j = int(t[0]), int(t[1])
        springs = []
        for k in range(4):
            p, q, r = int(t[2 + 3 * k]), int(t[3 + 3 * k]), float(t[4 + 3 * k])
            if not (0 <= p < nn and 0 <= q < nn):
                raise InputError("%s:%d: link spring node out of range" % (path, n))
            springs.append((p, q, r))
        links.append((i, j, springs))
    if pos != len(lines):
        raise InputError("%s:%d: trailing data" % (path, lines[pos][0]))
    net.update(x=x, fibril=fib, grip=grip, segments=segs, links=links)
    return net


# --------------------------------------------------------------------------
# parameters
# --------------------------------------------------------------------------


def parse_args(argv):
    if not argv or argv[0].startswith("-"):
        raise InputError("usage: energy_ref.py NETFILE [options]")
    netfile = argv[0]
    opt = {
        "terms": ",".join(TERMS),
        "fibril_modulus": 1e4,
        "fibril_diameter": 0.075,
        "segment_length": 0.15,
        "k_stretch": None,
        "k_bend": None,
        "repulsion": "wca",
        "lj_epsilon": 0.165,
        "lj_sigma": 0.075,
        "link_law": "linear",
        "link_k": 13.3,
        "link_k2": 1330.0,
        "link_strain1": 0.1,
        "gradient_out": None,
    }
    strings = {"terms", "repulsion", "link_law", "gradient_out"}
    i = 1
    while i < len(argv):
        a = argv[i]
        if not a.startswith("-") or a[1:] not in opt:
            raise InputError("unknown option %s" % a)
        if i + 1 >= len(argv):
            raise InputError("option %s needs a value" % a)
        key, val = a[1:], argv[i + 1]
        if key in strings:
            opt[key] = val
        else:
            try:
                opt[key] = float(val)
            except ValueError:
                raise InputError("option %s: not a number: %s" % (a, val))
        i += 2
    terms = [t for t in opt["terms"].split(",") if t]
    for t in terms:
        if t not in TERMS:
            raise InputError("-terms: unknown term %s" % t)
    opt["terms"] = set(terms)
    if opt["repulsion"] not in ("wca", "cut", "wca_c2"):
        raise InputError("-repulsion: expected wca, cut or wca_c2, got %s" % opt["repulsion"])
    if opt["link_law"] not in ("linear", "bilinear"):
        raise InputError("-link_law: expected linear or bilinear, got %s" % opt["link_law"])
    E, d, a = opt["fibril_modulus"], opt["fibril_diameter"], opt["segment_length"]
    if opt["k_stretch"] is None:
        opt["k_stretch"] = math.pi * E * d * d / (4.0 * a)
    if opt["k_bend"] is None:
        opt["k_bend"] = 3.0 * math.pi * E * d ** 4 / (64.0 * a)
    return netfile, opt


# --------------------------------------------------------------------------
# energy terms; each returns (list of element energies) and appends gradient
# contributions to g[node][c] (lists, summed with fsum at the end)
# --------------------------------------------------------------------------


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _norm(v):
    return math.sqrt(math.fsum((v[0] * v[0], v[1] * v[1], v[2] * v[2])))


def _add(g, k, s, v):
    gk = g[k]
    gk[0].append(s * v[0])
    gk[1].append(s * v[1])
    gk[2].append(s * v[2])


def spring(x, g, p, q, rest, law):
    """Central spring between p and q; law(r) -> (energy, dE/dr)."""
    d = _sub(x[q], x[p])
    r = _norm(d)
    e, de = law(r, rest)
    if r > 0.0:
        f = de / r
        _add(g, q, f, d)
        _add(g, p, -f, d)
    return e


def term_stretch(net, opt, g):
    x = net["x"]
    k = opt["k_stretch"]

    def law(r, rest):
        s = r - rest
        return 0.5 * k * s * s, k * s

    return [spring(x, g, p, q, rest, law) for p, q, rest in net["segments"]]


def bend_triples(net):
    """(p, m, q) for every node m joined to exactly two segments of its fibril."""
    fib = net["fibril"]
    nbr = [[] for _ in net["x"]]
    for p, q, _ in net["segments"]:
        if fib[p] != fib[q]:
            continue
        nbr[p].append(q)
        nbr[q].append(p)
    out = []
    for m, nb in enumerate(nbr):
        if len(nb) == 2:
            out.append((nb[0], m, nb[1]))
    return out


def term_bend(net, opt, g):
    x = net["x"]
    K = opt["k_bend"]
    es = []
    for p, m, q in bend_triples(net):
        u = _sub(x[m], x[p])
        v = _sub(x[q], x[m])
        lu, lv = _norm(u), _norm(v)
        uh = (u[0] / lu, u[1] / lu, u[2] / lu)
        vh = (v[0] / lv, v[1] / lv, v[2] / lv)
        c = math.fsum((uh[0] * vh[0], uh[1] * vh[1], uh[2] * vh[2]))
        # 1 - cos(phi) = |uh - vh|^2 / 2, free of cancellation near straight
        w = _sub(uh, vh)
        es.append(K * 0.5 * math.fsum((w[0] * w[0], w[1] * w[1], w[2] * w[2])))
        # dc/du = (vh - c uh)/|u|, dc/dv = (uh - c vh)/|v|; E = K (1 - c)
        dcdu = tuple((vh[t] - c * uh[t]) / lu for t in range(3))
        dcdv = tuple((uh[t] - c * vh[t]) / lv for t in range(3))
        # u = xm - xp, v = xq - xm
        _add(g, p, K, dcdu)            # dE/dxp = -K dc/du * (-1)
        _add(g, m, -K, dcdu)           # dE/dxm = -K (dc/du - dc/dv)
        _add(g, m, K, dcdv)
        _add(g, q, -K, dcdv)           # dE/dxq = -K dc/dv
    return es


def near_pairs(x, fib, rc):
    """Pairs (i, j), i < j, of different fibrils with |x_i - x_j| < rc (cell grid)."""
    h = rc
    cells = {}
    for k, p in enumerate(x):
        key = (math.floor(p[0] / h), math.floor(p[1] / h), math.floor(p[2] / h))
        cells.setdefault(key, []).append(k)
    rc2 = rc * rc
    out = []
    for (cx, cy, cz), members in cells.items():
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    other = cells.get((cx + dx, cy + dy, cz + dz))
                    if other is None:
                        continue
                    for i in members:
                        xi = x[i]
                        for j in other:
                            if j <= i or fib[j] == fib[i]:
                                continue
                            xj = x[j]
                            d0, d1, d2 = xj[0] - xi[0], xj[1] - xi[1], xj[2] - xi[2]
                            # generous prefilter; the exact test is done with r below
                            if d0 * d0 + d1 * d1 + d2 * d2 < rc2 * (1.0 + 1e-9):
                                out.append((i, j))
    return out


def term_repulsion(net, opt, g):
    x, fib = net["x"], net["fibril"]
    eps, sig = opt["lj_epsilon"], opt["lj_sigma"]
    if opt["repulsion"] in ("wca", "wca_c2"):
        rc, shift = 2.0 ** (1.0 / 6.0) * sig, eps
    else:
        rc, shift = sig, 0.0
    # wca_c2: WCA less (c/2)(r - rc)^2, c its curvature at rc, 72 eps / rc^2
    c2 = 72.0 * eps / (rc * rc) if opt["repulsion"] == "wca_c2" else 0.0
    es = []
    for i, j in near_pairs(x, fib, rc):
        d = _sub(x[j], x[i])
        r = _norm(d)
        if not r < rc:
            continue
        s6 = (sig / r) ** 6
        s12 = s6 * s6
        es.append(4.0 * eps * (s12 - s6) + shift - 0.5 * c2 * (r - rc) ** 2)
        de = 24.0 * eps / r * (s6 - 2.0 * s12) - c2 * (r - rc)  # dE/dr
        f = de / r
        _add(g, j, f, d)
        _add(g, i, -f, d)
    return es


def term_link(net, opt, g):
    x = net["x"]
    k1, k2, e1 = opt["link_k"], opt["link_k2"], opt["link_strain1"]
    bilinear = opt["link_law"] == "bilinear"

    def law(r, b):
        if bilinear:
            r1 = b * (1.0 + e1)
            if r > r1:
                s1 = r1 - b
                t = r - r1
                return (0.5 * k1 * s1 * s1 + k1 * s1 * t + 0.5 * k2 * t * t,
                        k1 * s1 + k2 * t)
        s = r - b
        return 0.5 * k1 * s * s, k1 * s

    es = []
    for _, _, springs in net["links"]:
        for p, q, b in springs:
            es.append(spring(x, g, p, q, b, law))
    return es


TERM_FUNCS = {"stretch": term_stretch, "bend": term_bend,
              "repulsion": term_repulsion, "link": term_link}


def evaluate(net, opt):
    n = len(net["x"])
    g = [([], [], []) for _ in range(n)]
    energy = {}
    for t in TERMS:
        if t in opt["terms"]:
            energy[t] = math.fsum(TERM_FUNCS[t](net, opt, g))
        else:
            energy[t] = 0.0
    energy["total"] = math.fsum(energy[t] for t in TERMS)
    grad = [(math.fsum(gk[0]), math.fsum(gk[1]), math.fsum(gk[2])) for gk in g]
    sq_all = [c * c for v in grad for c in v]
    sq_free = [c * c for k, v in enumerate(grad) if net["grip"][k] == 0 for c in v]
    norms = {"all": math.sqrt(math.fsum(sq_all)), "free": math.sqrt(math.fsum(sq_free))}
    return energy, grad, norms


def main(argv):
    try:
        netfile, opt = parse_args(argv)
        net = read_network(netfile)
    except (InputError, OSError, ValueError, IndexError) as e:
        print("energy_ref: %s" % e, file=sys.stderr)
        return 1
    energy, grad, norms = evaluate(net, opt)
    for t in TERMS + ("total",):
        print("energy %s %.17g" % (t, energy[t]))
    print("gradient_norm all %.17g" % norms["all"])
    print("gradient_norm free %.17g" % norms["free"])
    if opt["gradient_out"]:
        with open(opt["gradient_out"], "w") as f:
            for v in grad:
                f.write("%.17g %.17g %.17g\n" % v)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
