"""MuJoCo's view in recordings: what rendering costs and weighs, per paper case, against the
recording without it in the same run.

    python benchmarks/render.py [--repeats 5]

For each ``recordings/paper_*.npz`` (validated once): the recording without the view
(``record(..., render=False)``, the baseline) and with it, each the median of ``--repeats``
runs; the frames, their JPEG bytes, the median time per frame of ``mj_forward`` + scene
update + render + read-back and of JPEG encoding, and the files' sizes. BLAS is held to one
thread; Mesa's software rasteriser uses its own threads.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))

from planner import load_trajectory  # noqa: E402
from validate import load_scenario, record, render_replay, validate  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def _median(fn, repeats: int) -> tuple[float, object]:
    out, times = None, []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--repeats", type=int, default=5)
    a = p.parse_args()
    head = (
        "case",
        "frames",
        "JPEG",
        "render/frame",
        "encode/frame",
        "view (all)",
        "record without",
        "record with",
        ".rrd without",
        ".rrd with",
    )
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for npz in sorted((ROOT / "recordings").glob("paper_*.npz")):
            name = npz.stem
            report = validate(
                load_scenario(ROOT / "scenarios" / f"{name}.toml"), load_trajectory(npz)
            )
            bare, with_view = Path(tmp) / "bare.rrd", Path(tmp) / "view.rrd"
            t_bare, _ = _median(
                lambda rep=report, out=bare: record(rep, out, render=False), a.repeats
            )
            renders = [render_replay(report) for _ in range(a.repeats)]
            r = renders[0]
            if r.skipped:
                print(f"{name}: rendering skipped: {r.skipped}")
                return 1
            F = len(r.frames)
            per = statistics.median(x.render_time / F for x in renders)
            enc = statistics.median(x.encode_time / F for x in renders)
            wall = statistics.median(x.wall_time for x in renders)
            t_with, _ = _median(
                lambda rep=report, out=with_view, r=r: record(rep, out, rendering=r), a.repeats
            )
            rows.append(
                (
                    name,
                    f"{F}",
                    f"{r.bytes / 1e6:.2f} MB",
                    f"{per * 1e3:.2f} ms",
                    f"{enc * 1e3:.2f} ms",
                    f"{wall:.2f} s",
                    f"{t_bare:.2f} s",
                    f"{t_with:.2f} s (+{wall:.2f} s)",
                    f"{bare.stat().st_size / 1e6:.2f} MB",
                    f"{with_view.stat().st_size / 1e6:.2f} MB",
                )
            )
            same = all(x.frames == r.frames for x in renders)
            print(f"{name}: {a.repeats} renderings byte-identical: {same}", file=sys.stderr)
    widths = [max(len(str(row[k])) for row in [head, *rows]) for k in range(len(head))]
    print("| " + " | ".join(h.ljust(w) for h, w in zip(head, widths, strict=True)) + " |")
    print("| " + " | ".join("-" * w for w in widths) + " |")
    for row in rows:
        print("| " + " | ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
