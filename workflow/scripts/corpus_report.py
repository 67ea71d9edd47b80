"""The corpus report: one row per session from each bundle's validation/report.json and its
audit's report.json (numbers only copied, never recomputed), and a summary page."""
import csv
import html
import json
from pathlib import Path


def get(d, *keys):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def row(session, speaker, manifest, audit_report):
    bundle = Path(manifest).parent
    rep = json.loads((bundle / "validation" / "report.json").read_text())
    aud = json.loads(Path(audit_report).read_text())
    r = {"session": session, "speaker": speaker, "bundle": str(bundle),
         "frames": rep.get("frames"), "frame_rate_hz": rep.get("frame_rate_hz"),
         "rmse_vs_targets_mm": get(rep, "virtual_vs_targets", "overall", "rmse_mm"),
         "rmse_vs_coils_mm": get(rep, "virtual_vs_coils", "overall", "rmse_mm"),
         "volume_min_ratio": get(rep, "tongue_volume", "min_ratio"),
         "volume_max_ratio": get(rep, "tongue_volume", "max_ratio")}
    for m in get(aud, "volume_audit", "modes") or []:
        name = m.get("name", "mode")
        r[f"{name}.min_ratio"] = m.get("min_ratio")
        r[f"{name}.max_ratio"] = m.get("max_ratio")
        r[f"{name}.max_abs_change"] = m.get("max_abs_change")
        r[f"{name}.min_j"] = get(m, "j", "min")
        r[f"{name}.inverted_tet_frames"] = get(m, "inverted", "tet_frames")
    return r


def main(ids, speakers, manifests, audits, out_csv, out_html):
    rows = [row(i, s, m, a) for i, s, m, a in zip(ids, speakers, manifests, audits)]
    columns = []
    for r in rows:
        columns += [k for k in r if k not in columns]
    with open(out_csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        w.writerows(rows)
    cells = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape('' if r.get(c) is None else str(r.get(c)))}</td>" for c in columns) + "</tr>"
        for r in rows)
    Path(out_html).write_text(
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>Artimate corpus</title></head><body>"
        f"<h1>Artimate corpus: {len(rows)} sessions</h1><table border='1'><tr>{cells}</tr>{body}</table>"
        "</body></html>\n")


if "snakemake" in globals():
    main(snakemake.params.ids, snakemake.params.speakers, snakemake.input.bundles,  # noqa: F821
         snakemake.input.audits, snakemake.output.csv, snakemake.output.html)  # noqa: F821
