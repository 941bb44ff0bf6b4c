"""The results table (a row per run, CSV and JSON) and its summary per setting (mean over the
datasets of the runs that finished)."""
import csv
import math
import os

from . import dotted
from .execute import read_status
from .json_fields import write_json_atomic

RESULTS_SCHEMA = "loopbench.sweep_results/1"


def collect(runs, active=()):
    """`active`: ids of runs a scheduler still holds (slurm --no-wait); unfinished, they read "submitted"."""
    rows = []
    for run in runs:
        status = read_status(run.folder) or {}
        state = status.get("status", "missing")
        if state == "ok" and status.get("plan_sha") != run.sha():
            state = "stale"  # finished for an older plan: not this sweep's result
        if run.id in active and not (state == "ok"):
            state, status = "submitted", {}
        metrics = status.get("metrics") or {}
        rows.append({
            "run": run.id, "dataset": run.dataset.name, "seed": run.dataset.seed, "setting": dict(run.setting),
            "status": state, "total_s": (status.get("timings_s") or {}).get("total"),
            "metrics": {m["name"]: (metrics.get(m["name"]) if state == "ok" else None) for m in run.metrics},
            "message": status.get("message", "") if state == "failed" else "",
            "folder": run.folder,
            "pr_curve": status.get("pr_curve") if state == "ok" else None,
        })
    return rows


def _cell(value):
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)  # shortest text that reads back to the same double
    return dotted.value_text(value)


def write_table(rows, sweep, out_dir):
    keys = sweep.swept_keys()
    names = [m.name for m in sweep.metrics]
    csv_path = os.path.join(out_dir, "results.csv")
    tmp = csv_path + ".tmp"
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["run", "dataset", "seed"] + keys + ["status", "total_s"] + names + ["message"])
        for r in rows:
            writer.writerow([r["run"], r["dataset"], r["seed"]] + [_cell(r["setting"].get(k)) for k in keys]
                            + [r["status"], _cell(r["total_s"])] + [_cell(r["metrics"][n]) for n in names]
                            + [r["message"]])
    os.replace(tmp, csv_path)
    write_json_atomic(os.path.join(out_dir, "results.json"), {
        "schema": RESULTS_SCHEMA, "sweep": os.path.abspath(sweep.file), "name": sweep.name,
        "swept": keys, "metrics": {m.name: {"key": dotted.key_text(m.key), "better": m.better} for m in sweep.metrics},
        "rows": [{k: v for k, v in r.items() if k != "pr_curve"} for r in rows]})
    return csv_path


def setting_key(setting):
    return tuple((k, repr(v)) for k, v in setting.items())


def aggregate(rows, metric_names):
    """[{setting, runs, ok, failed, mean: {metric: value or None}}] in first-seen order."""
    groups = {}
    for r in rows:
        g = groups.setdefault(setting_key(r["setting"]), {"setting": r["setting"], "rows": []})
        g["rows"].append(r)
    out = []
    for g in groups.values():
        ok = [r for r in g["rows"] if r["status"] == "ok"]
        mean = {}
        for n in metric_names:
            values = [r["metrics"][n] for r in ok if r["metrics"][n] is not None and math.isfinite(r["metrics"][n])]
            mean[n] = sum(values) / len(values) if values else None
        out.append({"setting": g["setting"], "runs": len(g["rows"]), "ok": len(ok),
                    "failed": sum(r["status"] == "failed" for r in g["rows"]), "mean": mean,
                    "first_run": g["rows"][0]["folder"]})
    return out


def best(aggregates, metric, better):
    """The setting with the best mean (the first on a tie), or None when no run gave the metric."""
    candidates = [a for a in aggregates if a["mean"][metric] is not None]
    if not candidates:
        return None
    sign = -1 if better == "higher" else 1
    return min(candidates, key=lambda a: sign * a["mean"][metric])
