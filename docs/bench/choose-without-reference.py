#!/usr/bin/env python3
"""Choosing without a reference, measured: for each noisy/clean pair, theta of
`bmd denoise --auto`'s choice against the oracle (the best theta over the same
settings and iterations, chosen with the clean mesh).

Usage: docs/bench/choose-without-reference.py BMD MESH_DIR OUT_DIR
  BMD       the bmd binary (build/app/cli/bmd)
  MESH_DIR  a folder with clean meshes *.obj and benchmark/*/{Noisy,Original}.obj
  OUT_DIR   scratch folder for the noisy meshes and reports (made if missing)
Prints a Markdown table, then the median and worst ratio auto / oracle, and
the same for a perfect ranking of the candidates at the iterations their
estimates chose (what the stops alone cost).
KINDS (environment): the kinds of noise added to the clean meshes, default
"gauss,impulse" (the 38 pairs); "random" is Gaussian noise along a random
direction per vertex (bmd noise --direction random).
Theta curves are kept in OUT_DIR/theta-cache.json (keyed by the pair's name,
the noisy file's size and the settings): delete it after changing a method.
"""
import csv, glob, json, os, re, statistics, subprocess, sys

bmd, mesh_dir, out = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(out, exist_ok=True)

def run(args, must=True):
    r = subprocess.run([bmd] + args, capture_output=True, text=True)
    if r.returncode != 0:
        if must:
            sys.exit(f"bmd {' '.join(args)} failed:\n{r.stderr}")
        return None
    return r.stdout

pairs = []
for d in sorted(glob.glob(os.path.join(mesh_dir, "benchmark", "*"))):
    pairs.append((os.path.basename(d), os.path.join(d, "Noisy.obj"), os.path.join(d, "Original.obj")))
skip = os.environ.get("SKIP", "").split(",")
kinds = os.environ.get("KINDS", "gauss,impulse").split(",")
noise_args = {"gauss": [], "impulse": ["--impulsive", "0.1"], "random": ["--direction", "random"]}
for clean in sorted(glob.glob(os.path.join(mesh_dir, "*.obj"))):
    if os.path.splitext(os.path.basename(clean))[0] in skip:
        continue
    name = os.path.splitext(os.path.basename(clean))[0]
    for level in (0.1, 0.2, 0.3):
        for kind in kinds:
            extra = noise_args[kind]
            sigma = 3 * level if kind == "impulse" else level  # impulses: 10 % of the vertices, 3x as far
            noisy = os.path.join(out, f"{name}-{kind}-{level}.obj")
            if not os.path.exists(noisy):
                run(["noise", clean, "-o", noisy, "--sigma-edges", str(sigma), "--seed", "1"] + extra)
            pairs.append((f"{name} {kind} {level}", noisy, clean))

def short(label):  # the table's labels: two decimals of the noise-derived parameters
    return re.sub(r"(\d+\.\d\d)\d+", r"\1", label)

def options_of(label):
    words = label.split()
    args = ["--method", words[0]]
    for kv in words[1:]:
        k, v = kv.split("=", 1)
        args += [f"--{k}", v]
    return args

cache_path = os.path.join(out, "theta-cache.json")
cache = json.load(open(cache_path)) if os.path.exists(cache_path) else {}

def thetas_of(name, noisy, clean, label):
    key = f"{name}:{os.path.getsize(noisy)}:{label}"
    if key not in cache:
        report = os.path.join(out, "report.csv")
        if run(["denoise", noisy, "-o", os.path.join(out, "c.ply"), "--overwrite", "--reference", clean,
                "--report", report, "--iterations", "12"] + options_of(label), must=False) is None:
            cache[key] = None
        else:
            # An iteration without a theta (the mesh lost its faces' area) counts 90 degrees.
            cache[key] = [float(r["theta_deg"]) if r["theta_deg"] else 90.0 for r in csv.DictReader(open(report))]
            os.remove(report)
        json.dump(cache, open(cache_path, "w"))
    return cache[key]

# AUTO_ARGS: more options for --auto (e.g. "--auto-sample 4000": the search
# on a sample, as on meshes above 40,000 vertices; the oracle stays the whole
# mesh's). Each pair then also runs the plain --auto, and the last line counts
# the pairs where both choose the same.
auto_args = os.environ.get("AUTO_ARGS", "").split()
rows, ratios, stop_ratios = [], [], []
agree = 0
for name, noisy, clean in pairs:
    text = run(["denoise", noisy, "-o", os.path.join(out, "auto.ply"), "--overwrite", "--auto"] + auto_args)
    cands = re.findall(r"^\s+\d+\. (.+), (\d+) iterations: (?:SURE|score)", text, re.M)
    if auto_args:  # does the choice agree with the plain --auto's?
        plain = run(["denoise", noisy, "-o", os.path.join(out, "auto.ply"), "--overwrite", "--auto"])
        first = re.search(r"^\s+1\. (.+), (\d+) iterations: ", plain, re.M)
        agree += (first.group(1), first.group(2)) == cands[0]
    best_theta, best_label = float("inf"), ""
    auto_theta = None
    ranked_best = float("inf")  # the best candidate at the iteration its estimate chose
    for rank, (label, its) in enumerate(cands):
        thetas = thetas_of(name, noisy, clean, label)
        if thetas is None:
            continue
        m = min(thetas)
        if m < best_theta:
            best_theta, best_label = m, f"{label}, {thetas.index(m)} it"
        at = thetas[min(int(its), len(thetas) - 1)]
        ranked_best = min(ranked_best, at)
        if rank == 0:
            auto_theta = at
    ratio = auto_theta / best_theta
    ratios.append(ratio)
    stop_ratios.append(ranked_best / best_theta)
    rows.append(f"| {name} | {short(cands[0][0])}, {cands[0][1]} it | {auto_theta:.2f} | {short(best_label)} | {best_theta:.2f} | "
                f"{ratio:.2f} | {ranked_best / best_theta:.2f} |")
    print(rows[-1], flush=True)

print("\n| pair | auto's choice | θ auto | oracle | θ oracle | ratio | ranked perfectly |\n|---|---|---|---|---|---|---|")
print("\n".join(rows))
print(f"\nmedian ratio {statistics.median(ratios):.3f}, worst {max(ratios):.3f}, "
      f"within 1.10: {sum(r <= 1.10 for r in ratios)} of {len(ratios)}")
# What the stops alone cost: every candidate at the iteration its estimate
# chose, the best of them picked with the clean mesh (a perfect ranking).
print(f"ranked perfectly at the estimate's iterations: median {statistics.median(stop_ratios):.3f}, "
      f"worst {max(stop_ratios):.3f}, within 1.10: {sum(r <= 1.10 for r in stop_ratios)} of {len(stop_ratios)}")
if auto_args:
    print(f"the same choice as --auto without {' '.join(auto_args)}: {agree} of {len(ratios)}")
