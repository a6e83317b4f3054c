"""The ablation table of the 7-particle ring (multiscale.studies.ablation), written to
studies/results/ablation/ (one JSON per variant, resumed; table.md). One core, about
2-4 minutes a variant on the 2-core machine.

    PYTHONPATH=. python benchmarks/ablation.py [--quick]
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
    args = ap.parse_args()
    logging.basicConfig(level=logging.WARNING)
    t = time.time()
    variants = VARIANTS[:3] if args.quick else VARIANTS
    table = run_ablation(OUT, variants, progress=True)
    text = markdown_table(table)
    (OUT / "table.md").write_text(text, encoding="utf-8")
    print(text)
    print(f"{len(variants)} variants in {time.time() - t:.0f} s")
