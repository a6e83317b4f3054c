"""The ablation table of the 7-particle ring (multiscale.studies.ablation), written to
studies/results/ablation/ (one JSON per variant, resumed; table.md), one variant per
worker process.

    PYTHONPATH=. python benchmarks/ablation.py [--quick] [--workers N]
"""

import argparse
import logging
import time
from pathlib import Path

from multiscale.studies.ablation import VARIANTS, markdown_table, run_ablation

OUT = Path(__file__).resolve().parents[1] / "studies" / "results" / "ablation"

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="the reference and two variants")
    ap.add_argument("--workers", type=int, default=2, help="local processes (default 2)")
    args = ap.parse_args()
    logging.basicConfig(level=logging.WARNING)
    t = time.time()
    variants = VARIANTS[:3] if args.quick else VARIANTS
    table = run_ablation(OUT, variants, progress=True, workers=args.workers)
    text = markdown_table(table)
    (OUT / "table.md").write_text(text, encoding="utf-8")
    print(text)
    print(f"{len(variants)} variants in {time.time() - t:.0f} s on {args.workers} workers")
