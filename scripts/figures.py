#!/usr/bin/env python3
"""The performance figures of README.md and docs/*.md, measured, recorded and rendered by one tool.

Run it through scripts/figures.sh (which builds the binary and runs the criterion benches first).
Standard library only.

  figures.py measure   read criterion results, time the CLI, describe the machine
                       -> docs/figures.json (the record)
  figures.py render    docs/figures.json -> docs/figures.md and every marked block
                       (<!-- figures:begin NAME --> ... <!-- figures:end -->) in README.md, docs/*.md
  figures.py check     CI: (1) every marked block and docs/figures.md are exactly what the record
                       renders to; (2) no timing figure outside a marked block; (3) the CLI timings,
                       re-measured now, are within the stated noise of the recorded ones (RULE).

RULE (the noise the figures state). A CLI timing is the median (and the minimum) wall time of
several runs. A re-measurement agrees with the record when, with all times floored at FLOOR_S,
    median now <= SLOWER * median recorded     always: load only slows a run down, and SLOWER is
                                               generous for a loaded 2-core CI machine (which
                                               measured about 3x slower than a quiet one);
    minimum now >= minimum recorded / (FASTER * L)
                                               on a machine with the same CPU model and number of
                                               cores as the record, where L = max(1, the record's
                                               load average / its cores) allows for a record made
                                               on a busy machine: a figure quoted much slower than
                                               the code now runs is stale. Minima, because the
                                               fastest of several runs is the least loaded one.
On other machines the faster side is reported, not enforced. With --bench NAME the criterion
benches NAME are re-run briefly and their medians compared by the same rule (median for both
sides); by default only the CLI is re-measured and the criterion figures are checked for being
exactly what the record holds.
"""

import argparse
import datetime
import glob
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RECORD = os.path.join(ROOT, "docs", "figures.json")
FIGURES_MD = os.path.join(ROOT, "docs", "figures.md")
RECORD_FORMAT = "gearwear-figures/1"

SLOWER = 10.0
FASTER = 3.0
FLOOR_S = 0.05

# The CLI timings: (what it measures, arguments, runs in a full run, runs when --check re-measures
# it: 0 not re-measured, None the --runs of the check, 3 by default). The two reproduce runs take a
# minute and half a minute on two cores: --check times them once (its 10x slower / 3L x faster rule
# has room for one run's noise) instead of three times, which saves CI three minutes.
# `{tmp}` is a fresh temporary directory per run; the name of a timing is its command line
# without the output directory. Each run also records its peak resident memory (wait4's ru_maxrss).
CLI = [
    ("geometry of the study's pair", ["geometry", "--json"], 5, None),
    ("unworn mesh stiffness and its Fourier fit", ["stiffness", "--json"], 5, None),
    ("Archard wear of both profiles to 1e7 cycles", ["wear", "--json"], 5, None),
    ("one trajectory, light load, unworn, 1000 periods", ["simulate", "--json"], 5, None),
    ("the study end to end", ["reproduce", "--out", "{tmp}/r"], 5, 1),
    ("a quick reproduce (CI's smoke run)",
     ["reproduce", "--out", "{tmp}/r", "--bifurcation-values", "2", "--no-convergence-check"], 5, 1),
    ("2048 trajectories, the defaults (1000 periods, S = 128; one batch), classified",
     ["ensemble", "--sweep", "load=0.02:0.1:2048", "--backend", "cpu", "--out", "{tmp}/e"], 5, None),
    ("10^6 Monte Carlo trajectories, 24 periods, S = 16, classified (batches stream to disk)",
     ["ensemble", "--sample", "load=uniform:0.02:0.1", "--trajectories", "1000000", "--periods", "24",
      "--steps-per-period", "16", "--backend", "cpu", "--out", "{tmp}/e"], 1, 0),
]


# Commands whose `--out` is required: their name shows it as `--out DIR`, so that the command
# printed in the README runs as it stands (a test runs every README command).
NEEDS_OUT = {"ensemble"}


def cli_name(args):
    """`gearwear ARGS`, `--out DIR` shown only where the command requires it."""
    shown, skip = [], False
    for x in args:
        if skip:
            skip = False
        elif x == "--out":
            skip = True
            if args[0] in NEEDS_OUT:
                shown += ["--out", "DIR"]
        else:
            shown.append(x)
    return "gearwear " + " ".join(shown)


# Criterion benches quoted in README's block (regular expressions on the full id); every bench
# found is in docs/figures.md.
README_BENCHES = [
    r"^cpu_ensemble/",
    r"^gpu_ensemble/default/",
    r"^ensemble_end_to_end/",
    r"^end_to_end_ratio/",
    r"^classify/",
    r"^host_work/",
    r"^stiffness: ",
    r"^wear/",
]

# A timing figure typed by hand: a number with a time unit, or a rate per second.
TIMING = re.compile(
    r"(?<![\w.])\d+(\.\d+)?(e-?\d+)?\s?(ns|µs|us|ms|s|min|minutes|seconds)\b(?!-)"
    r"|\d(\.\d+)?(e\d+)?\s*(trajectory-steps|steps|elements)?\s*/\s*s\b"
)
# Lines the lint may pass: CLI flags and TOML examples with units of their own.
TIMING_ALLOWED = re.compile(r"--measurement-time|--warm-up-time|timeout|sleep|\bS = \d")


def sh(args):
    return subprocess.run(args, check=True, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True).stdout


def machine(binary):
    m = {"cpu": "unknown", "logical_cores": os.cpu_count(), "os": platform.platform()}
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                m["cpu"] = line.split(":", 1)[1].strip()
                break
        flags = next((l for l in open("/proc/cpuinfo") if l.startswith("flags")), "")
        m["simd"] = [f for f in ("avx512f", "avx2", "fma") if f" {f}" in flags]
    except OSError:
        pass
    try:
        m["memory_gib"] = round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30, 1)
    except (ValueError, OSError):
        pass
    try:
        d = json.loads(sh([binary, "devices", "--json"]))
        m["adapters"] = [f'{a["name"]} ({a["backend"]}, {a["device_type"]})' for a in d["adapters"]]
        m["auto_backend"] = d.get("auto", "")
    except (subprocess.CalledProcessError, OSError, ValueError, KeyError) as e:
        m["adapters"] = []
        m["auto_backend"] = f"`gearwear devices` failed: {e}"
    try:
        m["rustc"] = sh(["rustc", "-V"]).strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return m


def loadavg():
    try:
        return float(open("/proc/loadavg").read().split()[0])
    except OSError:
        return None


def commit():
    try:
        c = sh(["git", "-C", ROOT, "rev-parse", "--short=12", "HEAD"]).strip()
        dirty = sh(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"])
        mine = {"README.md", "docs/figures.json", "docs/figures.md"}
        changed = [l[3:] for l in dirty.splitlines() if l[3:] not in mine and not l[3:].startswith("docs/")]
        return c + ("-dirty" if changed else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def run_once(argv):
    """Wall time (s) and peak resident memory (MiB) of one run."""
    t0 = time.perf_counter()
    p = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    err = p.stderr.read()
    p.stderr.close()
    _, status, usage = os.wait4(p.pid, 0)
    dt = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    return dt, usage.ru_maxrss / 1024.0, p.returncode, err


CLI_LOADS = []


def time_cli(binary, runs, check=False):
    """Time the CLI entries: `runs` runs each (None: each entry's own count); with `check`, only
    the entries --check re-measures."""
    out = []
    for what, args, full_runs, check_runs in CLI:
        in_check = check_runs != 0
        if check and not in_check:
            continue
        name = cli_name(args)
        n = (check_runs or runs) if check else (runs or full_runs)
        ts, rss = [], []
        for _ in range(n):
            CLI_LOADS.append(loadavg())
            with tempfile.TemporaryDirectory() as tmp:
                dt, mib, code, err = run_once([binary] + [x.replace("{tmp}", tmp) for x in args])
                if code != 0:
                    sys.exit(f"figures: `{name}` failed:\n{err}")
                ts.append(dt)
                rss.append(mib)
        out.append({"name": name, "what": what, "args": args, "runs": n, "median_s": statistics.median(ts),
                    "min_s": min(ts), "max_s": max(ts), "peak_rss_mib": max(rss), "checked": in_check})
        print(f"  {name}: {statistics.median(ts):.3f} s (median of {n}), peak {max(rss):.0f} MiB", file=sys.stderr)
    return out


def criterion(directory, since):
    """Every criterion result under `directory` (written at or after `since`, a POSIX time)."""
    found = []
    for est in sorted(glob.glob(os.path.join(directory, "**", "new", "estimates.json"), recursive=True)):
        mtime = os.path.getmtime(est)
        if since is not None and mtime < since:
            continue
        bench_file = os.path.join(os.path.dirname(est), "benchmark.json")
        try:
            e = json.load(open(est))
            b = json.load(open(bench_file))
        except (OSError, ValueError):
            continue
        med = e["median"]
        r = {
            "id": b.get("full_id") or b.get("title"),
            "median_ns": med["point_estimate"],
            "median_ci_ns": [med["confidence_interval"]["lower_bound"], med["confidence_interval"]["upper_bound"]],
            "measured_at": datetime.datetime.fromtimestamp(mtime, datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        }
        thr = b.get("throughput") or {}
        for kind in ("Elements", "Bytes", "BytesDecimal"):
            if kind in thr:
                r["throughput_per_iter"] = thr[kind]
                r["throughput_kind"] = kind.lower()
                r["throughput_per_s"] = thr[kind] / (med["point_estimate"] * 1e-9)
        found.append(r)
    return found


def measure(a):
    start_load = loadavg()
    since = a.since
    rec = {
        "format": RECORD_FORMAT,
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "commit": commit(),
        "machine": machine(a.bin),
        "load_average": {"bench_start": a.bench_load_start, "bench_end": a.bench_load_end,
                         "bench_max": a.bench_load_max, "cli_start": start_load},
        "criterion": criterion(a.criterion, since),
        "cli": time_cli(a.bin, a.runs),
        "rule": {"slower": SLOWER, "faster": FASTER, "floor_s": FLOOR_S},
    }
    rec["load_average"]["cli_end"] = loadavg()
    rec["load_average"]["cli_max"] = max([x for x in CLI_LOADS + [rec["load_average"]["cli_end"]] if x is not None],
                                         default=None)
    cores = rec["machine"].get("logical_cores") or 1
    if max(x for x in rec["load_average"].values() if x is not None) > cores:
        print(f"figures: the load average exceeded the {cores} cores during the run; the figures are "
              "upper bounds (the record says so). Rerun on a quiet machine for better ones.", file=sys.stderr)
    if not rec["criterion"]:
        print("figures: no criterion results found (run the benches first)", file=sys.stderr)
    with open(RECORD, "w") as f:
        json.dump(rec, f, indent=1, ensure_ascii=False)
        f.write("\n")
    print(f"wrote {os.path.relpath(RECORD, ROOT)}", file=sys.stderr)


# ---------------------------------------------------------------- rendering


def fmt_time_ns(ns):
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            return f"{ns / scale:.3g} {unit}"
    return f"{ns:.3g} ns"


def fmt_s(s):
    return fmt_time_ns(s * 1e9)


def fmt_rate(r):
    return f"{r:.3g}".replace("e+0", "e").replace("e+", "e")


def load_text(rec):
    la = rec["load_average"]
    parts = []
    if la.get("bench_start") is not None:
        mx = f' / {la["bench_max"]:.1f}' if la.get("bench_max") is not None else ""
        parts.append(f'{la["bench_start"]:.1f} / {la["bench_end"]:.1f}{mx} at the start / end'
                     f'{" / highest" if mx else ""} of the benches')
    if la.get("cli_start") is not None:
        mx = f' / {la["cli_max"]:.1f}' if la.get("cli_max") is not None else ""
        parts.append(f'{la["cli_start"]:.1f} / {la["cli_end"]:.1f}{mx} at the start / end'
                     f'{" / highest" if mx else ""} of the CLI timings')
    return "load average " + ", ".join(parts) if parts else "load average not recorded"


def machine_line(rec):
    m = rec["machine"]
    adapters = "; ".join(m.get("adapters") or []) or "none"
    return (f'{m["cpu"]}, {m["logical_cores"]} logical cores'
            + (f', {m["memory_gib"]} GiB' if "memory_gib" in m else "")
            + (f' ({"/".join(m["simd"])})' if m.get("simd") else "")
            + f"; GPU adapters: {adapters}")


def provenance(rec):
    return (f'Generated by `scripts/figures.sh` on {rec["date"]} from commit `{rec["commit"]}` on: '
            f"{machine_line(rec)}; {load_text(rec)}.")


def cli_table(rec):
    rows = ["| command | what | median wall time | runs (min - max) | peak memory |", "|---|---|---|---|---|"]
    for c in rec["cli"]:
        rows.append(f'| `{c["name"]}` | {c["what"]} | {fmt_s(c["median_s"])} | {c["runs"]} ({fmt_s(c["min_s"])} - {fmt_s(c["max_s"])})'
                    f' | {c["peak_rss_mib"]:.0f} MiB |')
    return rows


def bench_table(benches):
    rows = ["| criterion bench | median time per iteration | throughput |", "|---|---|---|"]
    for b in benches:
        thr = ""
        if "throughput_per_s" in b:
            unit = {"elements": "elements/s", "bytes": "B/s", "bytesdecimal": "B/s"}[b["throughput_kind"]]
            thr = f'{fmt_rate(b["throughput_per_s"])} {unit}'
        rows.append(f'| `{b["id"]}` | {fmt_time_ns(b["median_ns"])} | {thr} |')
    return rows


def readme_block(rec):
    picked = [b for b in rec["criterion"] if any(re.search(p, b["id"]) for p in README_BENCHES)]
    out = [f"_{provenance(rec)} Do not edit: rerun the script._", ""]
    out += cli_table(rec)
    out += ["", "Ensemble throughput is in trajectory-steps per second (criterion's elements/s: one RK4"
            " step of one trajectory); the full list of benches is in [docs/figures.md](docs/figures.md).", ""]
    out += bench_table(picked)
    return out


def physics_block(rec):
    picked = [b for b in rec["criterion"] if re.search(r"^stiffness: |^wear/", b["id"])]
    out = [f"_{provenance(rec)} Do not edit: rerun the script._", ""]
    return out + bench_table(picked)


def memory_block(rec):
    out = [f"_{provenance(rec)} Do not edit: rerun the script._", "",
           "| command | what | peak resident memory | wall time |", "|---|---|---|---|"]
    for c in rec["cli"]:
        if c["args"][0] == "ensemble":
            out.append(f'| `{c["name"]}` | {c["what"]} | {c["peak_rss_mib"]:.0f} MiB | {fmt_s(c["median_s"])} |')
    return out


BLOCKS = {"readme": readme_block, "physics": physics_block, "memory": memory_block}


def figures_md(rec):
    out = [
        "# Performance figures",
        "",
        f"{provenance(rec)}",
        "",
        "Do not edit this file: `scripts/figures.sh` writes it (and the marked blocks in README.md and",
        "docs/*.md) from `docs/figures.json`. `scripts/figures.sh --check` (run by `.ci/run`) verifies",
        "that they agree and re-measures the CLI timings.",
        "",
        "## Machine",
        "",
    ]
    m = rec["machine"]
    out += [f'- CPU: {m["cpu"]}, {m["logical_cores"]} logical cores'
            + (f' ({", ".join(m["simd"])})' if m.get("simd") else ""),
            f'- memory: {m.get("memory_gib", "?")} GiB; {m.get("os", "")}; {m.get("rustc", "")}',
            f'- GPU adapters (`gearwear devices`): {"; ".join(m.get("adapters") or []) or "none"}',
            f'- `--backend auto` uses: {m.get("auto_backend", "?")}',
            f"- {load_text(rec)}", ""]
    out += ["## CLI timings", "", "Median wall time of the whole process (start-up included) and the largest peak resident",
            "memory of its runs. `--check` re-measures all but the 10^6-trajectory run.", ""]
    out += cli_table(rec)
    out += ["", "## Criterion benches", "",
            "Medians of `cargo bench --bench NAME -- --noplot` (every bench under `benches/`); throughput from",
            "the bench's declared elements per iteration (ensembles: trajectory-steps).", ""]
    out += bench_table(rec["criterion"])
    out += [
        "",
        "## The noise these figures state",
        "",
        f'A CLI timing re-measured by `scripts/figures.sh --check` agrees with the figure here when its median is',
        f'at most {rec["rule"]["slower"]:g}x the recorded median (load only slows a run down) and, on a machine with the same',
        f'CPU model and core count, its minimum is at least the recorded minimum / ({rec["rule"]["faster"]:g} L), where',
        f'L = max(1, load average / cores) of the recording (here {load_factor(rec, ("cli_start", "cli_end", "cli_max")):.2g} for the CLI timings)',
        f'allows for a record made on a busy machine (a figure much slower than the code now runs is stale);',
        f'all times floored at {rec["rule"]["floor_s"]:g} s.',
        "`CHECK_BENCH=\"physics ...\" scripts/figures.sh --check` also re-runs those criterion benches briefly",
        "and compares their medians by the same rule.",
        "Criterion's own 95 % intervals of the medians are in `target/criterion` after a run; on a shared",
        "machine the spread between runs is larger than those intervals, so read the load average above.",
        "",
    ]
    return "\n".join(out)


def marked_files():
    return [os.path.join(ROOT, "README.md")] + sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))


BLOCK = re.compile(r"(<!-- figures:begin (\w+) -->\n)(.*?)(<!-- figures:end -->)", re.S)


def render_text(text, rec):
    def sub(m):
        name = m.group(2)
        if name not in BLOCKS:
            sys.exit(f"figures: unknown block `{name}`")
        return m.group(1) + "\n".join(BLOCKS[name](rec)) + "\n" + m.group(4)
    return BLOCK.sub(sub, text)


def load_record():
    try:
        rec = json.load(open(RECORD))
    except (OSError, ValueError) as e:
        sys.exit(f"figures: cannot read {RECORD}: {e} (run scripts/figures.sh)")
    if rec.get("format") != RECORD_FORMAT:
        sys.exit(f"figures: {RECORD} has format {rec.get('format')}, expected {RECORD_FORMAT}")
    return rec


def render(_a):
    rec = load_record()
    with open(FIGURES_MD, "w") as f:
        f.write(figures_md(rec))
    for path in marked_files():
        if path == FIGURES_MD:
            continue
        text = open(path).read()
        new = render_text(text, rec)
        if new != text:
            with open(path, "w") as f:
                f.write(new)
            print(f"updated {os.path.relpath(path, ROOT)}", file=sys.stderr)


def lint(path):
    """Timing figures outside marked blocks and fenced code."""
    bad = []
    inside = fence = False
    for n, line in enumerate(open(path), 1):
        if line.startswith("```"):
            fence = not fence
        if "<!-- figures:begin" in line:
            inside = True
        if "<!-- figures:end -->" in line:
            inside = False
            continue
        if inside or fence or TIMING_ALLOWED.search(line):
            continue
        if TIMING.search(line):
            bad.append(f"{os.path.relpath(path, ROOT)}:{n}: {line.strip()}")
    return bad


def load_factor(rec, which):
    """max(1, the record's load average / its cores) over the load readings `which`."""
    la = [rec["load_average"].get(k) for k in which]
    la = [x for x in la if x is not None]
    cores = rec["machine"].get("logical_cores") or 1
    return max([1.0] + [x / cores for x in la])


def compare(name, med_r, min_r, med_t, min_t, rule, same, busy):
    """The RULE for one figure (`busy`: the record's load factor L); prints the verdict,
    returns the failures."""
    fl = rule["floor_s"]
    faster = rule["faster"] * busy
    verdict = "ok"
    if max(med_t, fl) > rule["slower"] * max(med_r, fl):
        verdict = f"FAIL: median more than {rule['slower']:g}x slower than recorded"
    elif max(min_t, fl) < max(min_r, fl) / faster:
        verdict = (f"FAIL: more than {faster:.3g}x faster than recorded (stale figure)" if same
                   else f"note: more than {faster:.3g}x faster (another machine: not enforced)")
    print(f"  {name}: recorded median {fmt_s(med_r)} (min {fmt_s(min_r)}), now {fmt_s(med_t)} (min {fmt_s(min_t)}): {verdict}",
          file=sys.stderr)
    return [f"`{name}`: {verdict}"] if verdict.startswith("FAIL") else []


def check(a):
    rec = load_record()
    failures = []
    # 1. the rendered text is what the record says
    if not os.path.exists(FIGURES_MD) or open(FIGURES_MD).read() != figures_md(rec):
        failures.append("docs/figures.md is not what docs/figures.json renders to (run scripts/figures.sh --render)")
    for path in marked_files():
        if path == FIGURES_MD:
            continue
        text = open(path).read()
        if render_text(text, rec) != text:
            failures.append(f"{os.path.relpath(path, ROOT)}: a figures block differs from docs/figures.json")
    if not BLOCK.search(open(os.path.join(ROOT, "README.md")).read()):
        failures.append("README.md has no figures block")
    # 2. nothing typed by hand
    for path in marked_files():
        if path != FIGURES_MD:
            failures += [f"timing figure outside a figures block: {b}" for b in lint(path)]
    # 3. the CLI timings now
    if a.bin:
        now = {c["name"]: c for c in time_cli(a.bin, a.runs, check=True)}
        m = machine(a.bin)
        same = m["cpu"] == rec["machine"]["cpu"] and m["logical_cores"] == rec["machine"]["logical_cores"]
        print(f"re-measured on {m['cpu']}, {m['logical_cores']} cores "
              f"({'the recorded machine' if same else 'not the recorded machine: the faster-side check is reported only'}), "
              f"load average {loadavg()}", file=sys.stderr)
        for c in rec["cli"]:
            if not c.get("checked", True):
                continue
            if c["name"] not in now:
                failures.append(f"CLI timing `{c['name']}` is recorded but no longer measured (rerun scripts/figures.sh)")
                continue
            n = now[c["name"]]
            failures += compare(c["name"], c["median_s"], c["min_s"], n["median_s"], n["min_s"], rec["rule"], same,
                                load_factor(rec, ("cli_start", "cli_end", "cli_max")))
        for name in now:
            if name not in {c["name"] for c in rec["cli"]}:
                failures.append(f"CLI timing `{name}` is not in docs/figures.json (rerun scripts/figures.sh)")
    # 4. criterion benches re-run briefly by scripts/figures.sh --check (opt-in)
    if a.criterion_since is not None:
        m = machine(a.bin) if a.bin else {"cpu": None, "logical_cores": None}
        same = m["cpu"] == rec["machine"]["cpu"] and m["logical_cores"] == rec["machine"]["logical_cores"]
        recorded = {b["id"]: b for b in rec["criterion"]}
        fresh = criterion(a.criterion, a.criterion_since)
        if not fresh:
            failures.append("no criterion results from the re-run benches")
        for b in fresh:
            if b["id"] not in recorded:
                failures.append(f"bench `{b['id']}` is not in docs/figures.json (rerun scripts/figures.sh)")
                continue
            r, t = recorded[b["id"]]["median_ns"] * 1e-9, b["median_ns"] * 1e-9
            # criterion resolves microseconds: no floor for its medians
            failures += compare(b["id"], r, r, t, t, dict(rec["rule"], floor_s=0.0), same,
                                load_factor(rec, ("bench_start", "bench_end", "bench_max")))
    if failures:
        print("figures check failed:\n  " + "\n  ".join(failures), file=sys.stderr)
        sys.exit(1)
    print("figures check passed", file=sys.stderr)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("measure")
    m.add_argument("--bin", required=True)
    m.add_argument("--criterion", default=os.path.join(ROOT, "target", "criterion"))
    m.add_argument("--since", type=float, default=None, help="only criterion results written after this POSIX time")
    m.add_argument("--runs", type=int, default=None, help="runs per CLI timing (default: each entry's own)")
    m.add_argument("--bench-load-start", type=float, default=None)
    m.add_argument("--bench-load-end", type=float, default=None)
    m.add_argument("--bench-load-max", type=float, default=None)
    sub.add_parser("render")
    c = sub.add_parser("check")
    c.add_argument("--bin", help="re-measure the CLI timings with this binary")
    c.add_argument("--runs", type=int, default=3)
    c.add_argument("--criterion", default=os.path.join(ROOT, "target", "criterion"))
    c.add_argument("--criterion-since", type=float, default=None,
                   help="compare the criterion results written after this POSIX time with the record")
    a = p.parse_args()
    {"measure": measure, "render": render, "check": check}[a.cmd](a)


if __name__ == "__main__":
    main()
