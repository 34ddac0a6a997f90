#!/usr/bin/env bash
# End-to-end test of `fibrilnet energy` against the independent pure-Python
# reference tests/reference/energy_ref.py.
#
# Part 1 checks the reference itself on hand-made tiny networks with analytic
# energies and gradients, and against central differences of its own energy.
# Part 2 generates a small network with bin/fibrilnet, displaces it (random
# jitter, a few near pairs inside the repulsion range, a few links stretched
# past the bilinear kink) and compares fibrilnet's energy per term, total,
# gradient norms and gradient (component-wise, relative to max |g|) with the
# reference to 1e-10, for the defaults, -repulsion cut, -link_law bilinear and
# a set of overridden constants.
# FIBRILNET=PATH runs another binary instead of bin/fibrilnet.
#
# Output: one line per check, "ok NAME" or "not ok NAME: DETAIL". Exit status
# is 0 whenever the test ran (failed checks included); non-zero only if it
# could not run at all. Run from anywhere; it works in the repository root.
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
cd "$root" || exit 2
command -v python3 >/dev/null || { echo "energy_reference.sh: python3 not found" >&2; exit 2; }
[ -f tests/reference/energy_ref.py ] || { echo "energy_reference.sh: tests/reference/energy_ref.py missing" >&2; exit 2; }
tmp=$(mktemp -d) || exit 2
trap 'rm -rf "$tmp"' EXIT

ROOT="$root" TMP="$tmp" python3 - <<'PY'
import math, os, random, subprocess, sys

ROOT, TMP = os.environ["ROOT"], os.environ["TMP"]
sys.path.insert(0, os.path.join(ROOT, "tests", "reference"))
import energy_ref as ref

REF = [sys.executable, os.path.join(ROOT, "tests", "reference", "energy_ref.py")]
BIN = os.environ.get("FIBRILNET") or os.path.join(ROOT, "bin", "fibrilnet")
TOL = 1e-10
nfail = 0


def ok(name):
    print("ok %s" % name)


def notok(name, why):
    global nfail
    nfail += 1
    print("not ok %s: %s" % (name, why))


def close(a, b, rel, absol=0.0):
    return abs(a - b) <= max(rel * max(abs(a), abs(b)), absol)


def check_num(name, got, want, rel=1e-12, absol=0.0):
    if close(got, want, rel, absol):
        ok(name)
    else:
        notok(name, "got %.17g, expected %.17g (rel diff %.3g)"
              % (got, want, abs(got - want) / max(abs(want), 1e-300)))


def write_net(path, x, fib, grip, segs, links, box=(1.0, 1.0, 1.0)):
    with open(path, "w") as f:
        f.write("# fibrilnet network 1\n# hand-made by energy_reference.sh\n")
        f.write("box %.17g %.17g %.17g\n" % tuple(box))
        f.write("fibrils %d\n" % (max(fib) + 1))
        f.write("nodes %d\n" % len(x))
        for p, fi, gi in zip(x, fib, grip):
            f.write("%.17g %.17g %.17g %d %d\n" % (p[0], p[1], p[2], fi, gi))
        f.write("segments %d\n" % len(segs))
        for p, q, r in segs:
            f.write("%d %d %.17g\n" % (p, q, r))
        f.write("links %d\n" % len(links))
        for i, j, springs in links:
            f.write("%d %d" % (i, j))
            for p, q, r in springs:
                f.write(" %d %d %.17g" % (p, q, r))
            f.write("\n")


def parse_energy_output(text):
    out = {}
    for line in text.splitlines():
        t = line.split()
        if len(t) >= 3 and t[0] in ("energy", "gradient_norm"):
            try:
                out[(t[0], t[1])] = float(t[2])
            except ValueError:
                pass
    return out


def read_gradient(path):
    g = []
    with open(path) as f:
        for line in f:
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            t = s.split()
            g.append(tuple(float(v) for v in t[-3:]))
    return g


def run(cmd, timeout=600):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def run_ref(net, args, grad=None):
    cmd = REF + [net] + list(args)
    if grad:
        cmd += ["-gradient_out", grad]
    p = run(cmd)
    if p.returncode != 0:
        raise RuntimeError("energy_ref.py failed: %s" % p.stderr.strip())
    return parse_energy_output(p.stdout)


# ---------------------------------------------------------------------------
# Part 1: the reference against analytic answers
# ---------------------------------------------------------------------------
E_, d_, a_ = 1e4, 0.075, 0.15
KF = math.pi * E_ * d_ ** 2 / (4 * a_)
KB = 3 * math.pi * E_ * d_ ** 4 / (64 * a_)
EPS, SIG = 0.165, 0.075
K1, K2, E1 = 13.3, 1330.0, 0.1

try:
    check_num("ref_default_k_stretch", KF, 294.52431127404, rel=1e-12)
    check_num("ref_default_k_bend", KB, 0.310631109546842, rel=1e-12)

    # one segment stretched by 10 %, one end in the fixed grip
    f = os.path.join(TMP, "seg.net")
    L = 0.165
    write_net(f, [(0.1, 0.2, 0.3), (0.1 + L / math.sqrt(3), 0.2 + L / math.sqrt(3), 0.3 + L / math.sqrt(3))],
              [0, 0], [1, 0], [(0, 1, 0.15)], [])
    r = run_ref(f, [])
    s = L - 0.15
    check_num("ref_segment_energy", r[("energy", "stretch")], 0.5 * KF * s * s)
    check_num("ref_segment_total", r[("energy", "total")], 0.5 * KF * s * s)
    check_num("ref_segment_grad_all", r[("gradient_norm", "all")], KF * s * math.sqrt(2), rel=1e-10)
    check_num("ref_segment_grad_free", r[("gradient_norm", "free")], KF * s, rel=1e-10)
    r = run_ref(f, ["-k_stretch", "100"])
    check_num("ref_segment_k_stretch_option", r[("energy", "stretch")], 0.5 * 100 * s * s)
    r = run_ref(f, ["-fibril_modulus", "2e4", "-fibril_diameter", "0.1", "-segment_length", "0.2"])
    check_num("ref_segment_modulus_options", r[("energy", "stretch")],
              0.5 * (math.pi * 2e4 * 0.01 / 0.8) * s * s)
    r = run_ref(f, ["-terms", "bend,link"])
    check_num("ref_segment_terms_excluded", r[("energy", "total")], 0.0, absol=0.0)

    # a 3-node chain bent by 30 degrees, segments at rest length
    f = os.path.join(TMP, "bend.net")
    phi = math.radians(30.0)
    x = [(0.0, 0.0, 0.0), (0.15, 0.0, 0.0), (0.15 + 0.15 * math.cos(phi), 0.15 * math.sin(phi), 0.0)]
    write_net(f, x, [0, 0, 0], [0, 0, 0], [(0, 1, 0.15), (2, 1, 0.15)], [])
    r = run_ref(f, [])
    eb = KB * (1 - math.cos(phi))
    check_num("ref_bend_energy", r[("energy", "bend")], eb)
    check_num("ref_bend_stretch_zero", r[("energy", "stretch")], 0.0, absol=1e-25)
    # |dE/dx_end| = K sin(phi) / a at each end (force normal to the segment)
    g = os.path.join(TMP, "bend.g")
    run_ref(f, ["-terms", "bend"], g)
    G = read_gradient(g)
    check_num("ref_bend_grad_end", math.hypot(*G[0]), KB * math.sin(phi) / 0.15, rel=1e-10)
    check_num("ref_bend_grad_sum_zero", max(abs(sum(v[c] for v in G)) for c in range(3)), 0.0,
              absol=1e-12 * KB / 0.15)
    r = run_ref(f, ["-k_bend", "2"])
    check_num("ref_bend_k_bend_option", r[("energy", "bend")], 2 * (1 - math.cos(phi)))
    # a straight 4-node chain: zero bending, two bending terms
    f = os.path.join(TMP, "straight.net")
    write_net(f, [(0.15 * k, 0.0, 0.0) for k in range(4)], [0] * 4, [0] * 4,
              [(0, 1, 0.15), (1, 2, 0.15), (2, 3, 0.15)], [])
    r = run_ref(f, [])
    check_num("ref_straight_chain_energy", r[("energy", "total")], 0.0, absol=1e-25)

    # two nodes of different fibrils
    f = os.path.join(TMP, "pair.net")

    def pair(rr, fibs=(0, 1)):
        # one node at the origin so that r == rr exactly
        write_net(f, [(0.0, 0.0, 0.0), (0.0, 0.0, rr)], list(fibs), [0, 0], [], [])

    rc = 2 ** (1 / 6) * SIG
    pair(SIG)
    r = run_ref(f, [])
    check_num("ref_wca_at_sigma_energy", r[("energy", "repulsion")], EPS)
    check_num("ref_wca_at_sigma_grad", r[("gradient_norm", "all")], math.sqrt(2) * 24 * EPS / SIG)
    r = run_ref(f, ["-repulsion", "cut"])
    check_num("ref_cut_at_sigma_energy", r[("energy", "repulsion")], 0.0, absol=0.0)
    pair(0.9 * SIG)
    r = run_ref(f, ["-repulsion", "cut"])
    s6 = 0.9 ** -6
    check_num("ref_cut_inside_energy", r[("energy", "repulsion")], 4 * EPS * (s6 * s6 - s6))
    check_num("ref_cut_inside_grad", r[("gradient_norm", "all")],
              math.sqrt(2) * 24 * EPS / (0.9 * SIG) * (2 * s6 * s6 - s6))
    r = run_ref(f, [])
    check_num("ref_wca_inside_energy", r[("energy", "repulsion")], 4 * EPS * (s6 * s6 - s6) + EPS)
    r = run_ref(f, ["-lj_epsilon", "0.2", "-lj_sigma", "0.08"])
    s6b = (0.08 / (0.9 * SIG)) ** 6
    check_num("ref_wca_lj_options", r[("energy", "repulsion")], 4 * 0.2 * (s6b * s6b - s6b) + 0.2)
    pair(rc * (1 - 1e-6))
    r = run_ref(f, [])
    check_num("ref_wca_continuous_at_cutoff", r[("energy", "repulsion")], 0.0, absol=1e-9 * EPS)
    check_num("ref_wca_force_continuous_at_cutoff", r[("gradient_norm", "all")], 0.0, absol=1e-4 * EPS / SIG)
    pair(rc * (1 + 1e-9))
    r = run_ref(f, [])
    check_num("ref_wca_outside_zero", r[("energy", "repulsion")], 0.0, absol=0.0)
    pair(0.5 * SIG, fibs=(0, 0))
    r = run_ref(f, [])
    check_num("ref_same_fibril_no_repulsion", r[("energy", "repulsion")], 0.0, absol=0.0)

    # grid: nodes either side of cell boundaries, against brute force
    rnd = random.Random(11)
    xs = [(rnd.uniform(-0.3, 0.3), rnd.uniform(-0.3, 0.3), rnd.uniform(-0.3, 0.3)) for _ in range(300)]
    fib = [k % 7 for k in range(300)]
    brute = sorted((i, j) for i in range(300) for j in range(i + 1, 300)
                   if fib[i] != fib[j] and math.dist(xs[i], xs[j]) < rc)
    grid = sorted(p for p in ref.near_pairs([list(v) for v in xs], fib, rc)
                  if math.dist(xs[p[0]], xs[p[1]]) < rc)
    if grid == brute and len(brute) > 0:
        ok("ref_pair_grid_equals_brute_force")
    else:
        notok("ref_pair_grid_equals_brute_force", "grid %d pairs, brute force %d" % (len(grid), len(brute)))

    # one cross-link: fibrils A = 0-1-2 and B = 3-4-5, parallel, 0.2 apart
    f = os.path.join(TMP, "link.net")
    xa = [(0.15 * k, 0.0, 0.0) for k in range(3)]
    xb = [(0.15 * k, 0.2, 0.0) for k in range(3)]
    x0 = xa + xb
    springs = [(0, 3), (0, 5), (2, 3), (2, 5)]
    rest = [math.dist(x0[p], x0[q]) for p, q in springs]
    link = [(1, 4, [(p, q, b) for (p, q), b in zip(springs, rest)])]
    segs = [(0, 1, 0.15), (1, 2, 0.15), (3, 4, 0.15), (4, 5, 0.15)]
    write_net(f, x0, [0, 0, 0, 1, 1, 1], [0] * 6, segs, link)
    r = run_ref(f, [])
    check_num("ref_link_at_rest", r[("energy", "total")], 0.0, absol=1e-25)

    # move fibril B rigidly along y by dy: all four springs change length
    def link_energy(dy, law, k1=K1, k2=K2, e1=E1):
        tot = []
        for (p, q), b in zip(springs, rest):
            xq = (x0[q][0], x0[q][1] + dy, x0[q][2])
            rr = math.dist(x0[p], xq)
            if law == "bilinear" and rr > b * (1 + e1):
                r1 = b * (1 + e1)
                tot.append(0.5 * k1 * (r1 - b) ** 2 + k1 * (r1 - b) * (rr - r1) + 0.5 * k2 * (rr - r1) ** 2)
            else:
                tot.append(0.5 * k1 * (rr - b) ** 2)
        return math.fsum(tot)

    for dy, tag in ((0.01, "small"), (0.06, "large")):
        xd = xa + [(v[0], v[1] + dy, v[2]) for v in xb]
        write_net(f, xd, [0, 0, 0, 1, 1, 1], [0] * 6, segs, link)
        r = run_ref(f, ["-terms", "link"])
        check_num("ref_link_linear_%s" % tag, r[("energy", "link")], link_energy(dy, "linear"))
        r = run_ref(f, ["-terms", "link", "-link_law", "bilinear"])
        check_num("ref_link_bilinear_%s" % tag, r[("energy", "link")], link_energy(dy, "bilinear"))
        r = run_ref(f, ["-terms", "link", "-link_law", "bilinear", "-link_k", "20",
                        "-link_k2", "500", "-link_strain1", "0.05"])
        check_num("ref_link_bilinear_options_%s" % tag, r[("energy", "link")],
                  link_energy(dy, "bilinear", 20, 500, 0.05))
    # (0.06 stretches the short springs by 30 %: the kink is crossed)
    if 0.2 + 0.06 > 0.2 * (1 + E1) and link_energy(0.06, "bilinear") > 1.5 * link_energy(0.06, "linear"):
        ok("ref_link_bilinear_kink_crossed")
    else:
        notok("ref_link_bilinear_kink_crossed", "test geometry does not cross the kink")
    # bilinear force is continuous at the kink
    b = 0.2
    net1 = {"x": [[0, 0, 0], [0, b * (1 + E1) * (1 - 1e-12), 0]], "fibril": [0, 1], "grip": [0, 0],
            "segments": [], "links": [(0, 1, [(0, 1, b)] * 4)]}
    net2 = dict(net1, x=[[0, 0, 0], [0, b * (1 + E1) * (1 + 1e-12), 0]])
    o = {"terms": {"link"}, "link_law": "bilinear", "link_k": K1, "link_k2": K2, "link_strain1": E1}
    g1 = ref.evaluate(net1, o)[2]["all"]
    g2 = ref.evaluate(net2, o)[2]["all"]
    check_num("ref_bilinear_force_continuous", g1, g2, rel=1e-8)

    # gradient against central differences of the reference energy
    rnd = random.Random(5)
    xs, fib, grip, segs, links = [], [], [], [], []
    nfb, per = 4, 6
    for fi in range(nfb):
        for k in range(per):
            xs.append([0.15 * k + rnd.uniform(-0.03, 0.03), 0.08 * fi + rnd.uniform(-0.01, 0.01),
                       rnd.uniform(-0.01, 0.01)])
            fib.append(fi)
            grip.append(1 if k == 0 else 0)
            if k:
                segs.append((fi * per + k - 1, fi * per + k, 0.15))
    for fi in range(nfb - 1):
        for k in (1, 3):
            i, j = fi * per + k, (fi + 1) * per + k
            sp = []
            for p, q in ((i - 1, j - 1), (i - 1, j + 1), (i + 1, j - 1), (i + 1, j + 1)):
                sp.append((p, q, 0.85 * math.dist(xs[p], xs[q])))  # pre-stretched by ~18 %
            links.append((i, j, sp))
    net = {"x": xs, "fibril": fib, "grip": grip, "segments": segs, "links": links}
    for tag, extra in (("default", {}), ("cut", {"repulsion": "cut"}), ("bilinear", {"link_law": "bilinear"})):
        _, o = ref.parse_args(["x"])
        o.update(extra)
        e0, g0, _ = ref.evaluate(net, o)
        npair = len([1 for i, j in ref.near_pairs(xs, fib, 2 ** (1 / 6) * SIG)])
        h = 1e-6
        worst = 0.0
        gmax = max(abs(c) for v in g0 for c in v)
        for k in range(len(xs)):
            for c in range(3):
                v = xs[k][c]
                xs[k][c] = v + h
                ep = ref.evaluate(net, o)[0]["total"]
                xs[k][c] = v - h
                em = ref.evaluate(net, o)[0]["total"]
                xs[k][c] = v
                worst = max(worst, abs((ep - em) / (2 * h) - g0[k][c]))
        if worst <= 1e-6 * gmax and npair > 0:
            ok("ref_gradient_vs_differences_%s" % tag)
        else:
            notok("ref_gradient_vs_differences_%s" % tag,
                  "max |fd - g| = %.3g vs max |g| = %.3g (%d near pairs)" % (worst, gmax, npair))
except Exception as exc:  # the reference crashed: report, do not abort
    notok("ref_self_checks", "exception %r" % (exc,))

# ---------------------------------------------------------------------------
# Part 2: fibrilnet against the reference
# ---------------------------------------------------------------------------


def compare_energy(name, got, want):
    keys = [("energy", t) for t in ("stretch", "bend", "repulsion", "link", "total")] + \
           [("gradient_norm", "all"), ("gradient_norm", "free")]
    scale = max(abs(want[("energy", t)]) for t in ("stretch", "bend", "repulsion", "link"))
    for k in keys:
        label = "%s_%s_%s" % (name, k[0], k[1])
        if k not in got:
            notok(label, "fibrilnet printed no '%s %s' line" % k)
            continue
        a, b = got[k], want[k]
        # relative to the value; a term that is zero in one must be tiny against the largest term
        if close(a, b, TOL, absol=1e-14 * scale if k[0] == "energy" else 0.0):
            ok(label)
        else:
            notok(label, "fibrilnet %.17g, reference %.17g (rel diff %.3g)"
                  % (a, b, abs(a - b) / max(abs(b), 1e-300)))


def compare_gradient(name, gfile, rfile):
    try:
        G, R = read_gradient(gfile), read_gradient(rfile)
    except (OSError, ValueError) as exc:
        notok(name + "_gradient", "cannot read gradient file: %s" % exc)
        return
    if len(G) != len(R):
        notok(name + "_gradient", "fibrilnet wrote %d gradient lines, reference %d" % (len(G), len(R)))
        return
    gmax = max(abs(c) for v in R for c in v)
    worst, at = -1.0, None
    for k, (u, v) in enumerate(zip(G, R)):
        for c in range(3):
            d = abs(u[c] - v[c])
            if d > worst:
                worst, at = d, (k, c)
    if worst <= TOL * gmax:
        ok(name + "_gradient")
    else:
        k, c = at
        notok(name + "_gradient", "node %d component %s: fibrilnet %.17g, reference %.17g "
              "(diff %.3g, max |g| %.3g)" % (k, "xyz"[c], G[k][c], R[k][c], worst, gmax))


if not os.access(BIN, os.X_OK):
    notok("fibrilnet_binary", "bin/fibrilnet not found or not executable (run make)")
    sys.exit(0)

net0 = os.path.join(TMP, "gen.net")
gen = [BIN, "generate", "-fibrils", "20", "-seed", "3", "-box", "7.5,10,3.75",
       "-link_dist", "0.3", "-link_prob", "0.5", "-net_out", net0]
p = run(gen)
if p.returncode != 0 or not os.path.exists(net0):
    notok("generate", "'%s' exited %d: %s" % (" ".join(gen[1:]), p.returncode,
                                               (p.stderr.strip().splitlines() or [""])[-1]))
    sys.exit(0)
ok("generate")
try:
    net = ref.read_network(net0)
    ok("generate_file_readable")
except Exception as exc:
    notok("generate_file_readable", "reference cannot read the generated file: %s" % exc)
    sys.exit(0)
nn, nl = len(net["x"]), len(net["links"])
if nl > 0 and len(net["segments"]) > 0:
    ok("generate_has_links")
else:
    notok("generate_has_links", "%d nodes, %d segments, %d links" % (nn, len(net["segments"]), nl))

# the undisplaced network is stress-free (rest lengths are its own lengths and
# no pair of nodes of different fibrils starts within the WCA range)
r0 = run_ref(net0, [])
# round-off allowance: K * 1e-15 per bending node if 1 - cos is formed directly
e_free, g_free = 1e-15 * nn, 1e-9
if r0[("energy", "total")] <= e_free and r0[("gradient_norm", "all")] <= g_free:
    ok("generate_stress_free_reference")
else:
    notok("generate_stress_free_reference", "reference energy of the generated network: %s; gradient_norm %.3g"
          % (", ".join("%s %.3g" % (t, r0[("energy", t)]) for t in ("stretch", "bend", "repulsion", "link")),
             r0[("gradient_norm", "all")]))

# displaced copy
rnd = random.Random(20240613)
x = [[c + rnd.uniform(-0.02, 0.02) for c in v] for v in net["x"]]
fib = net["fibril"]
# a few pairs of nodes of different fibrils brought to r = 0.07-0.08 um
cand = []
for i in range(nn):
    xi = net["x"][i]
    for j in range(i + 1, nn):
        if fib[i] != fib[j]:
            d2 = sum((xi[c] - net["x"][j][c]) ** 2 for c in range(3))
            if d2 < 0.09:
                cand.append((d2, i, j))
cand.sort()
used, near = set(), []
for _, i, j in cand:
    if i in used or j in used:
        continue
    used.update((i, j))
    near.append((i, j))
    if len(near) == 6:
        break
for i, j in near:
    m = [(x[i][c] + x[j][c]) / 2 for c in range(3)]
    d = [x[j][c] - x[i][c] for c in range(3)]
    n = math.sqrt(sum(v * v for v in d))
    t = rnd.uniform(0.07, 0.08)
    for c in range(3):
        x[i][c] = m[c] - 0.5 * t * d[c] / n
        x[j][c] = m[c] + 0.5 * t * d[c] / n
# a few link springs stretched by 15-40 % (past the 10 % kink)
stretched = 0
for li in range(0, nl, max(1, nl // 5)):
    p_, q_, b = net["links"][li][2][rnd.randrange(4)]
    if p_ in used or q_ in used:
        continue
    d = [x[q_][c] - x[p_][c] for c in range(3)]
    n = math.sqrt(sum(v * v for v in d))
    t = b * rnd.uniform(1.15, 1.4)
    for c in range(3):
        x[q_][c] = x[p_][c] + t * d[c] / n
    used.add(q_)
    stretched += 1
net1 = os.path.join(TMP, "displaced.net")
netd = dict(net, x=x)
write_net(net1, x, fib, net["grip"], net["segments"], net["links"], net["box"])

# the set-up exercises what it should
ncut = sum(1 for i, j in ref.near_pairs(x, fib, SIG) if math.dist(x[i], x[j]) < SIG)
nover = sum(1 for _, _, sp in net["links"] for p_, q_, b in sp if math.dist(x[p_], x[q_]) > 1.1 * b)
if ncut >= 2 and nover >= 2:
    ok("displaced_setup")
else:
    notok("displaced_setup", "%d pairs inside sigma, %d link springs past 10 %% strain" % (ncut, nover))

cases = [
    ("default", []),
    ("cut", ["-repulsion", "cut"]),
    ("wca_c2", ["-repulsion", "wca_c2"]),
    ("bilinear", ["-link_law", "bilinear"]),
    ("options", ["-repulsion", "cut", "-link_law", "bilinear", "-k_stretch", "250", "-k_bend", "0.5",
                 "-lj_epsilon", "0.2", "-lj_sigma", "0.08", "-link_k", "20", "-link_k2", "900",
                 "-link_strain1", "0.15"]),
    ("terms", ["-terms", "stretch,link", "-link_law", "bilinear"]),
]
for name, args in cases:
    rg = os.path.join(TMP, name + ".ref.g")
    fg = os.path.join(TMP, name + ".fn.g")
    want = run_ref(net1, args, rg)
    cmd = [BIN, "energy", "-net", net1, "-gradient_out", fg] + args
    p = run(cmd)
    if p.returncode != 0:
        notok(name + "_run", "'fibrilnet energy %s' exited %d: %s"
              % (" ".join(args), p.returncode, (p.stderr.strip().splitlines() or [""])[-1]))
        continue
    ok(name + "_run")
    compare_energy(name, parse_energy_output(p.stdout), want)
    compare_gradient(name, fg, rg)

# fibrilnet on the undisplaced network
p = run([BIN, "energy", "-net", net0])
if p.returncode == 0:
    got = parse_energy_output(p.stdout)
    e, gn = got.get(("energy", "total")), got.get(("gradient_norm", "all"))
    if e is not None and gn is not None and e <= e_free and gn <= g_free:
        ok("generate_stress_free_fibrilnet")
    else:
        notok("generate_stress_free_fibrilnet", "fibrilnet energy total %r pJ (limit %g), gradient_norm all "
              "%r (limit %g) for the generated network" % (e, e_free, gn, g_free))
else:
    notok("generate_stress_free_fibrilnet", "fibrilnet energy exited %d" % p.returncode)
PY
rc=$?
# python itself crashing is "could not run"; failed checks are reported as lines
[ $rc -eq 0 ] || { echo "energy_reference.sh: the test driver crashed (status $rc)" >&2; exit 2; }
exit 0
