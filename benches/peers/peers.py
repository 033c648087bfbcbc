#!/usr/bin/env python3
"""Side-by-side timing of mpslab and MPS-Basic on one case (not run in CI).

    python3 benches/peers/peers.py --mps-basic PATH/TO/MPS-Basic [--rounds 3] [--steps 1200]

MPS-Basic (https://github.com/MPS-Basic/MPS-Basic, MIT) is the reference MPS
code of the Koshizuka-Shibata laboratory. This script

1. builds it from the checkout given, without its CMake file: that file
   fetches its dependencies from the network and asks for OpenMP 5.0, so with
   gcc 12 it silently builds single-threaded. Here g++ -O3 -DNDEBUG -fopenmp
   (CMake's Release flags plus OpenMP) with Eigen, yaml-cpp and the fast C++
   CSV parser from the system packages (Debian: libeigen3-dev, libyaml-cpp-dev,
   libfccp-dev) and a stand-in for the argparse header (shim/). The copy it
   builds gets two lines in its pressure solve: the BiCGSTAB tolerance read
   from MPS_BASIC_TOLERANCE (default Eigen's, machine epsilon) and the
   iteration count printed to stderr;
2. writes the same case for both codes (`mpslab peer-case`: MPS-Basic's
   particle file and settings from our scene and variant, and the settings that
   cannot match);
3. checks that the OpenMP build runs faster on 2 threads than on 1;
4. times both, interleaved, on 1 and 2 threads: MPS-Basic at mpslab's
   tolerance (1e-8) and at its own default, mpslab at 1e-8. The order of the
   runs alternates between rounds; the ratio is taken within a round;
5. compares the surge fronts at the end;
6. writes reports/performance/peers.md and peers.csv.

Run it on a quiet machine: an OpenMP program that shares its cores with other
work slows down many times over (its threads spin while they wait).
"""

import argparse
import concurrent.futures
import csv
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SHIM = Path(__file__).resolve().parent / "shim"

PATCH_FROM = "    solver.compute(coefficientMatrix);\n"
PATCH_TO = (
    "    solver.compute(coefficientMatrix);\n"
    '    if (const char* tol = std::getenv("MPS_BASIC_TOLERANCE")) solver.setTolerance(std::atof(tol));\n'
)
PATCH2_FROM = "    if (solver.info() != Eigen::Success) {\n"
PATCH2_TO = (
    '    std::cerr << "pressure-solve iterations " << solver.iterations() << std::endl;\n'
    "    if (solver.info() != Eigen::Success) {\n"
)


def sh(cmd, **kw):
    return subprocess.run(cmd, check=True, **kw)


def build_mps_basic(src: Path, work: Path, eigen: Path, csv_dir: Path, argparse_dir: Path) -> Path:
    for what, path, header in [
        ("Eigen (libeigen3-dev)", eigen, "Eigen/Sparse"),
        ("the fast C++ CSV parser (libfccp-dev)", csv_dir, "csv.h"),
        ("argparse", argparse_dir, "argparse/argparse.hpp"),
    ]:
        if not (path / header).exists():
            sys.exit(f"error: {what}: {path / header} not found (pass its folder with the matching option)")
    if not (src / "src" / "mps.cpp").exists():
        sys.exit(f"error: --mps-basic {src}: not an MPS-Basic checkout (no src/mps.cpp)")
    copy = work / "mps-basic-src"
    if copy.exists():
        shutil.rmtree(copy)
    shutil.copytree(src / "src", copy)
    ppe = copy / "pressure_calculator" / "pressure_poisson_equation.cpp"
    text = ppe.read_text()
    if "MPS_BASIC_TOLERANCE" in text:
        sys.exit(f"error: {src}: this checkout is already patched; give an unmodified one")
    if PATCH_FROM not in text or PATCH2_FROM not in text:
        sys.exit(f"error: {ppe}: the pressure solve is not where this script expects it (MPS-Basic changed)")
    text = "#include <cstdlib>\n" + text.replace(PATCH_FROM, PATCH_TO).replace(PATCH2_FROM, PATCH2_TO)
    ppe.write_text(text)
    sources = sorted(str(p) for p in copy.rglob("*.cpp"))
    exe = work / "mps-basic"
    cmd = ["g++", "-O3", "-DNDEBUG", "-std=c++17", "-fopenmp", f"-I{eigen}", f"-I{csv_dir}",
           f"-I{argparse_dir}", *sources, "-lyaml-cpp", "-o", str(exe)]
    print("building MPS-Basic:", " ".join(cmd[:7]), "...", flush=True)
    sh(cmd)
    return exe


# A run is disturbed when the hypervisor gave more than this share of the
# cores' time to other guests while it ran (the steal time of /proc/stat).
STEAL_LIMIT = 0.05


def steal_ticks():
    """The machine's steal time so far, in clock ticks (None where unknown)."""
    try:
        with open("/proc/stat") as f:
            fields = f.readline().split()
        return int(fields[8]) if fields[0] == "cpu" and len(fields) > 8 else None
    except (OSError, ValueError):
        return None


def timed(fn):
    """Run fn(); return its result and the steal share of the cores' time meanwhile."""
    s0, t0 = steal_ticks(), time.time()
    res = fn()
    wall, s1 = time.time() - t0, steal_ticks()
    steal = None
    if s0 is not None and s1 is not None and wall > 0:
        steal = (s1 - s0) / os.sysconf("SC_CLK_TCK") / (wall * os.cpu_count())
    return res, wall, steal


def git_revision(path: Path) -> str:
    try:
        return subprocess.run(["git", "-C", str(path), "rev-parse", "--short=12", "HEAD"],
                              capture_output=True, text=True, check=True).stdout.strip()
    except Exception:
        return "unknown"


def run_mps_basic(exe: Path, case: Path, threads: int, tolerance):
    out = case / "out-mps-basic"
    if out.exists():
        shutil.rmtree(out)
    out.mkdir()
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    env.pop("MPS_BASIC_TOLERANCE", None)
    if tolerance is not None:
        env["MPS_BASIC_TOLERANCE"] = repr(tolerance)
    p = subprocess.run([str(exe), "--setting", str(case / "settings.yml"), "--output", str(out)],
                       env=env, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"error: MPS-Basic failed ({p.returncode}): {p.stdout[-500:]} {p.stderr[-500:]}")
    steps = [float(tok.split("=")[1].rstrip("s/step"))
             for line in p.stdout.splitlines() for tok in line.split() if tok.startswith("last=")]
    its = [int(line.split()[2]) for line in p.stderr.splitlines() if line.startswith("pressure-solve iterations")]
    if not steps or not its:
        sys.exit("error: no per-step times (`last=`) or iteration counts in MPS-Basic's output; "
                 "its output format changed")
    # The front: the furthest fluid particle still inside the domain, from the last output.
    last = sorted((out / "csv").glob("output_*.csv"))[-1]
    with open(last) as f:
        lines = f.read().splitlines()[2:]
    rows = csv.DictReader(lines)
    front = max(float(r["x"]) for r in rows if r["type"].strip() == "1")
    return {"ms_per_step": 1e3 * statistics.fmean(steps), "iterations": statistics.fmean(its),
            "steps": len(steps), "front": front, "dirichlet_rows": ""}


def run_mpslab(exe: Path, case: Path, scene: str, variant: str, sets, threads: int, tolerance, out="out-mpslab"):
    out = case / out
    if out.exists():
        shutil.rmtree(out)
    cmd = [str(exe), "--threads", str(threads), "run", scene, "--variant", variant, "--out", str(out), "--quiet"]
    for s in sets + [f"variant.pressure.solver.rel_tol={tolerance!r}"]:
        cmd += ["--set", s]
    sh(cmd, cwd=ROOT, capture_output=True)
    rec = json.loads((out / "run.json").read_text())
    ps = rec["pressure_solver"]
    front = None
    with open(out / "probes.csv") as f:
        rows = list(csv.DictReader(f))
    fronts = [float(row["value"]) for row in rows if row["probe"] == "front"]
    if fronts:
        front = fronts[-1]
    return {"ms_per_step": 1e3 * rec["wall_seconds"] / rec["steps"], "iterations": ps["iterations"]["mean"],
            "steps": rec["steps"], "front": front, "dirichlet_rows": ps["dirichlet_rows"]["mean"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mps-basic", required=True, type=Path, help="an MPS-Basic checkout")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=1200, help="time steps per run (dt = 0.25 ms)")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--eigen", type=Path, default=Path("/usr/include/eigen3"))
    ap.add_argument("--csv-parser", type=Path, default=Path("/usr/include/libfccp"))
    ap.add_argument("--argparse", type=Path, default=SHIM)
    ap.add_argument("--work", type=Path, default=ROOT / "target" / "peers")
    ap.add_argument("--out", type=Path, default=ROOT / "reports" / "performance")
    args = ap.parse_args()

    dt, l0, tol = 2.5e-4, 0.005, 1e-8
    end = dt * args.steps
    scene, variant = "scenes/lobovsky.toml", "variants/mps_basic.toml"
    sets = [f"scene.l0={l0}", f"scene.end_time={end!r}", f'scene.time_step={{kind="fixed",dt={dt}}}',
            f"scene.output.probe_interval={end!r}"]
    args.work.mkdir(parents=True, exist_ok=True)
    exe = build_mps_basic(args.mps_basic.resolve(), args.work, args.eigen, args.csv_parser, args.argparse)
    print("building mpslab (release)", flush=True)
    sh(["cargo", "build", "--release", "--quiet"], cwd=ROOT)
    mpslab = ROOT / "target" / "release" / "mpslab"
    case = args.work / "case"
    cmd = [str(mpslab), "peer-case", scene, "--variant", variant, "--dt", str(dt), "--end", repr(end),
           "--out", str(case)]
    for s in sets:
        cmd += ["--set", s]
    sh(cmd, cwd=ROOT, capture_output=True)
    with open(case / "mismatches.csv") as f:
        mismatches = list(csv.DictReader(f))

    threads = [int(t) for t in args.threads.split(",")]
    # 3. OpenMP check on a short run.
    probe, probe_steal = {}, {}
    short = case / "short"
    short.mkdir(exist_ok=True)
    shutil.copy(case / "input.csv", short / "input.csv")
    (short / "settings.yml").write_text((case / "settings.yml").read_text()
                                        .replace(f"endTime: {end:e}", f"endTime: {40 * dt:e}")
                                        .replace(f"outputPeriod: {end:e}", f"outputPeriod: {40 * dt:e}"))
    # Up to three tries a minute apart: a busy host (steal time) can make
    # two threads slower than one for a while.
    for attempt in range(3):
        for t in threads:
            res, _, probe_steal[t] = timed(lambda: run_mps_basic(exe, short, t, tol))
            probe[t] = res["ms_per_step"]
        if len(threads) < 2 or probe[max(threads)] < probe[min(threads)]:
            break
        print(f"OpenMP check: {probe} ms per step, steal {probe_steal}; trying again in 60 s", flush=True)
        time.sleep(60)
    if len(threads) > 1 and not probe[max(threads)] < probe[min(threads)]:
        sys.exit(f"error: MPS-Basic is not faster on {max(threads)} threads than on {min(threads)} "
                 f"({probe} ms per step, steal share {probe_steal}): the OpenMP build did not take, or other "
                 "work shares the cores (OpenMP threads spin while they wait); run it on a quiet machine")

    # Plain ICCG: IC(0) of the full matrix, no deflation (the shipped
    # solver before this benchmark existed).
    plain = sets + ["variant.pressure.solver.deflation=false", "variant.pressure.solver.drop=0",
                    'variant.pressure.solver.factor="ic0"']
    configs = [
        ("mps_basic", f"BiCGSTAB to {tol:g}", lambda t: run_mps_basic(exe, case, t, tol)),
        ("mpslab", f"deflated DIC-CG (drop 0.25) to {tol:g}", lambda t: run_mpslab(mpslab, case, scene, variant, sets, t, tol)),
        ("mpslab", f"ICCG to {tol:g}", lambda t: run_mpslab(mpslab, case, scene, variant, plain, t, tol)),
        ("mps_basic", "BiCGSTAB to its default (2.2e-16)", lambda t: run_mps_basic(exe, case, t, None)),
    ]
    rows = []
    for r in range(args.rounds):
        for t in threads:
            order = configs if (r + t) % 2 == 0 else configs[::-1]
            group = []
            for code, setting, fn in order:
                res, wall, steal = timed(lambda: fn(t))
                print(f"round {r} threads {t} {code:9s} {setting:36s} {res['ms_per_step']:8.1f} ms/step "
                      f"{res['iterations']:6.1f} it  front {res['front']}  ({wall:.0f} s, steal "
                      f"{'?' if steal is None else f'{100 * steal:.0f} %'})", flush=True)
                group.append(dict(code=code, settings=setting, threads=t, round=r, **res,
                                  steal="" if steal is None else steal))
            # A round's ratios compare its runs: one disturbed run disturbs them all.
            disturbed = any(g["steal"] != "" and g["steal"] > STEAL_LIMIT for g in group)
            rows += [dict(g, disturbed=disturbed) for g in group]
        if 1 in threads and len(threads) > 1:
            # The machine's ceiling for this work: two 1-thread copies side by
            # side (two processes, nothing shared). Each copy's step time
            # against the 1-thread time alone says what the two cores deliver
            # without any synchronisation.
            def pair():
                with concurrent.futures.ThreadPoolExecutor(2) as ex:
                    runs = [ex.submit(run_mpslab, mpslab, case, scene, variant, sets, 1, tol, f"out-copy-{k}")
                            for k in range(2)]
                    return [f.result() for f in runs]
            copies, wall, steal = timed(pair)
            for k, res in enumerate(copies):
                print(f"round {r} threads 1 mpslab    copy {k} of two side by side           "
                      f"{res['ms_per_step']:8.1f} ms/step  ({wall:.0f} s, steal "
                      f"{'?' if steal is None else f'{100 * steal:.0f} %'})", flush=True)
                rows.append(dict(code="mpslab", settings=f"side by side, copy {k}: deflated DIC-CG (drop 0.25) to {tol:g}",
                                 threads=1, round=r, **res, steal="" if steal is None else steal,
                                 disturbed=steal is not None and steal > STEAL_LIMIT))
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "peers.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["code", "settings", "threads", "round", "ms_per_step", "iterations",
                                          "dirichlet_rows", "steps", "front", "steal", "disturbed"])
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{v:.4g}" if isinstance(v, float) else str(v).lower() if isinstance(v, bool) else v)
                        for k, v in row.items()})
    write_report(args, rows, mismatches, probe, exe, l0, dt, end)


def write_report(args, rows, mismatches, probe, exe, l0, dt, end):
    def pick(code, setting_prefix, t, r):
        for row in rows:
            if row["code"] == code and row["settings"].startswith(setting_prefix) and row["threads"] == t \
                    and row["round"] == r:
                return row
        return None

    threads = sorted({row["threads"] for row in rows})
    lines = [
        "# mpslab against MPS-Basic, side by side",
        "",
        f"Generated by `python3 benches/peers/peers.py --mps-basic DIR --rounds {args.rounds} --steps {args.steps}` "
        f"(not in CI). mpslab revision {git_revision(ROOT)}, MPS-Basic revision {git_revision(args.mps_basic)}; "
        f"this machine: {os.cpu_count()} logical cores. Tidy data: `peers.csv`.",
        "",
        f"**The case.** The Lobovsky et al. (2014) dam break (`scenes/lobovsky.toml`) at l0 = {l0 * 1e3:g} mm, "
        f"fixed dt = {dt * 1e3:g} ms, {args.steps} steps (t = 0 to {end:g} s), one particle set written for both "
        "codes by `mpslab peer-case` (MPS-Basic's `input.csv` and `settings.yml`).",
        "",
        "**The physics** is MPS-Basic's, in `variants/mps_basic.toml`: standard weight re/r − 1, radii 3.1 / 2.1 / "
        "3.1 l0, β = 0.97 on the number density (MPS-Basic's second, distribution test off), relaxation γ = 0.2, "
        "compressibility α = 0.45e-9 1/Pa, so the sound speed √(γ/(ρα)) = 667 m/s in both codes; explicit "
        "viscosity; minimum-pressure gradient; negative pressures clamped; collision at 0.5 l0, restitution 0.2.",
        "",
        "**What cannot match** (from `mismatches.csv`):",
        "",
        "| setting | mpslab | MPS-Basic |",
        "|---|---|---|",
    ]
    lines += [f"| {m['setting']} | {m['mpslab']} | {m['mps_basic']} |" for m in mismatches]
    lines += [
        "",
        "**Timing.** ms per step is MPS-Basic's own per-step clock (its `last=` figure, averaged over the steps) and "
        "mpslab's run-record wall time over its steps (its output, a probe line at the end, is inside it). "
        "Iterations are the mean per pressure solve. Each round runs every configuration once per thread count, "
        "the order alternating between rounds; a ratio compares runs of one round.",
        "",
        f"A round is **disturbed** when, during one of its runs, the hypervisor gave more than {100 * STEAL_LIMIT:.0f} % "
        "of the cores' time to other guests (steal time, /proc/stat): such rounds are listed but left out of the "
        "medians, unless every round of a thread count is disturbed (then the summary says so).",
        "",
        "| round | threads | MPS-Basic 1e-8 (ms) | it. | mpslab deflated DIC-CG 1e-8 (ms) | it. | Dirichlet rows "
        "| **ratio at equal tolerance** | mpslab plain ICCG 1e-8 (ms) | it. | ratio, plain ICCG "
        "| MPS-Basic default (ms) | it. | ratio at each code's default | steal (largest) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    summary, disturbed_rounds = {}, {}
    for t in threads:
        for r in range(args.rounds):
            a = pick("mps_basic", "BiCGSTAB to 1e-08", t, r)
            b = pick("mpslab", "deflated DIC-CG", t, r)
            p = pick("mpslab", "ICCG", t, r)
            c = pick("mps_basic", "BiCGSTAB to its default", t, r)
            if not (a and b and c and p):
                continue
            ra, rc = a["ms_per_step"] / b["ms_per_step"], c["ms_per_step"] / b["ms_per_step"]
            rp = a["ms_per_step"] / p["ms_per_step"]
            steals = [x["steal"] for x in (a, b, p, c) if x.get("steal", "") != ""]
            steal = f"{100 * max(steals):.0f} %" if steals else "?"
            entry = (ra, rc, b["ms_per_step"], rp, a["ms_per_step"])
            if a.get("disturbed"):
                disturbed_rounds.setdefault(t, []).append(entry)
                steal += ", disturbed"
            else:
                summary.setdefault(t, []).append(entry)
            lines.append(f"| {r} | {t} | {a['ms_per_step']:.1f} | {a['iterations']:.0f} | {b['ms_per_step']:.1f} | "
                         f"{b['iterations']:.1f} | {b['dirichlet_rows']:.0f} | **{ra:.2f}×** | {p['ms_per_step']:.1f} | "
                         f"{p['iterations']:.1f} | {rp:.2f}× | {c['ms_per_step']:.1f} | {c['iterations']:.0f} | "
                         f"{rc:.2f}× | {steal} |")
    all_disturbed = [t for t in disturbed_rounds if t not in summary]
    for t in all_disturbed:
        summary[t] = disturbed_rounds[t]
    lines += ["", "| threads | median ratio at equal tolerance, deflated DIC-CG (range) | plain ICCG "
                  "| median ratio at each code's default | target ≥ 4× at equal tolerance |",
              "|---|---|---|---|---|"]
    for t, v in summary.items():
        eq = sorted(x[0] for x in v)
        de = sorted(x[1] for x in v)
        pl = sorted(x[3] for x in v)
        met = "met" if statistics.median(eq) >= 4.0 else "**missed**"
        dropped = len(disturbed_rounds.get(t, []))
        if t in all_disturbed:
            met += " (every round disturbed: the medians are over disturbed rounds)"
        elif dropped:
            met += f" ({dropped} disturbed round(s) left out)"
        lines.append(f"| {t} | {statistics.median(eq):.2f}× ({eq[0]:.2f}–{eq[-1]:.2f}) | {statistics.median(pl):.2f}× | "
                     f"{statistics.median(de):.2f}× | {met} |")
    if len(summary) > 1:
        t1, t2 = min(summary), max(summary)
        ours = statistics.median(x[2] for x in summary[t1]) / statistics.median(x[2] for x in summary[t2])
        theirs = statistics.median(x[4] for x in summary[t1]) / statistics.median(x[4] for x in summary[t2])
        lines += ["", f"mpslab on {t2} threads against {t1}: {ours:.2f}× (medians over rounds; target ≥ 1.8×); "
                      f"MPS-Basic at 1e-8: {theirs:.2f}×. "
                      f"MPS-Basic's OpenMP check before the rounds (40 steps at 1e-8): "
                      + ", ".join(f"{k} thread(s) {v:.1f} ms" for k, v in sorted(probe.items())) + "."]
        # The ceiling: 2 × (1 thread alone) / (a copy's time beside another), per round.
        ceilings = []
        for r in range(args.rounds):
            alone = pick("mpslab", "deflated DIC-CG", 1, r)
            copies = [row for row in rows if row["round"] == r and row["settings"].startswith("side by side")]
            if alone and len(copies) == 2 and not any(c["disturbed"] for c in copies):
                ceilings.append(2 * alone["ms_per_step"] / statistics.fmean(c["ms_per_step"] for c in copies))
        if ceilings and t2 == 2:
            ceilings.sort()
            lines += ["", f"The machine's ceiling for this work: two 1-thread copies of the same mpslab run side by "
                          f"side (two processes, nothing shared) give {statistics.median(ceilings):.2f}× "
                          f"({ceilings[0]:.2f}–{ceilings[-1]:.2f}) over the rounds, as 2 × (1 thread alone) / "
                          "(one copy beside the other); a 2-thread run can at best reach that, and the gap between "
                          "the two is what the threads' coordination costs."]
    fronts = [(row["code"], row["front"]) for row in rows if row["front"] is not None and row["round"] == 0]
    if fronts:
        fa = [f for c, f in fronts if c == "mps_basic"]
        fb = [row["front"] for row in rows if row["round"] == 0 and row["settings"].startswith("deflated")]
        if fa and fb:
            d = abs(statistics.fmean(fa) - statistics.fmean(fb))
            lines += ["", f"**Same flow.** Surge front at t = {end:g} s: MPS-Basic {statistics.fmean(fa):.4f} m, "
                          f"mpslab {statistics.fmean(fb):.4f} m; difference {d * 1e3:.1f} mm = {d / l0:.1f} l0."]
    (args.out / "peers.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out / 'peers.md'}")


if __name__ == "__main__":
    main()
