"""Peak memory of reading a long SayTap CSV: the real excerpt repeated to N rows, read by the loader in a fresh
process; prints rows, file size and the peak resident memory above the interpreter's baseline.

    python benchmarks/csv_memory.py --rows 100000 500000 1000000
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

EXCERPT = Path(__file__).resolve().parents[2] / "shared" / "data" / "saytap_go1_excerpts" / "trot_forward_slowly.csv"

MEASURE = """
import resource, sys
from pathlib import Path
import numpy as np
from {module} import read_matrix
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
matrix = read_matrix(Path(sys.argv[1]), 30)
print(matrix.shape[0], (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024)
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, nargs="+", default=[100_000, 500_000, 1_000_000])
    parser.add_argument("--module", default="robomimic_xfer.loaders.saytap_csv", help="the module whose read_matrix to measure")
    args = parser.parse_args()
    lines = [line for line in EXCERPT.read_text().splitlines() if line.strip()]
    with tempfile.TemporaryDirectory() as folder:
        for rows in args.rows:
            path = Path(folder) / f"long_{rows}.csv"
            with path.open("w") as handle:
                for index in range(rows):
                    handle.write(lines[index % len(lines)] + "\n")
            out = subprocess.run([sys.executable, "-c", MEASURE.format(module=args.module), str(path)],
                                 capture_output=True, text=True, check=True).stdout.split()
            print(f"{int(out[0]):>9,} rows  {path.stat().st_size / 1e6:7.0f} MB file  peak +{float(out[1]):7.0f} MB")


if __name__ == "__main__":
    main()
