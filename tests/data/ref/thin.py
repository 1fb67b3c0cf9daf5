#!/usr/bin/env python3
"""Builds tests/data/ref/ (the shipped parity subset) from the full MFeval reference set.

usage: python3 thin.py /work/shared/reference  (run from anywhere; writes beside this script)

Rows are copied byte for byte; only which rows are kept changes. MANIFEST.csv is rewritten
with the new row counts and block ranges (same columns as the full set's manifest).
- MagicFormula61 m111 (every set): all rows.
- The rest: the first and last row of every block and every STRIDE-th row in between
  (DENSE_STRIDE in the low-speed and turn-slip blocks), and all rows of the blocks in KEEP
  (zero speed: few rows, special code paths).
.rlok files are thinned with the same rows so they stay aligned with their CSV.
"""
import csv, io, os, re, sys

FULL = {"MagicFormula61_m111_sweeps.csv", "MagicFormula61_m111_P.csv",
        "MagicFormula61_m111_Pomega.csv"}
STRIDE = 50
# Low-speed and turn-slip blocks are kept denser: their code paths are the special ones.
DENSE_STRIDE = 6
DENSE_BLOCKS = re.compile(r"^(F_|H_|PD_|OC_)")
KEEP = re.compile(r"^F_zero_speed")

def kept_rows(name, blocks):
    """Returns the sorted 0-based data rows to keep and the new block string."""
    rows, new_blocks = [], []
    for m in re.finditer(r"(\S+)\[(\d+)-(\d+)\]", blocks):
        label, lo, hi = m.group(1), int(m.group(2)) - 1, int(m.group(3)) - 1
        if name in FULL or KEEP.match(label):
            sel = list(range(lo, hi + 1))
        else:
            stride = DENSE_STRIDE if DENSE_BLOCKS.match(label) else STRIDE
            sel = sorted(set(list(range(lo, hi + 1, stride)) + [hi]))
        start = len(rows) + 1
        rows += sel
        new_blocks.append("%s[%d-%d]" % (label, start, len(rows)))
    return rows, " ".join(new_blocks)

def main():
    src = sys.argv[1]
    dst = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(src, "MANIFEST.csv"), newline="") as f:
        table = list(csv.reader(f))
    header, entries = table[0], table[1:]
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n", quoting=csv.QUOTE_MINIMAL)
    w.writerow(header)
    for e in entries:
        name, blocks = e[0], e[-1]
        rows, new_blocks = kept_rows(name, blocks)
        for suffix in ("", ".rlok"):
            path = os.path.join(src, name + suffix)
            if not os.path.exists(path):
                continue
            with open(path, newline="") as f:
                lines = f.read().splitlines(keepends=True)
            with open(os.path.join(dst, name + suffix), "w", newline="") as f:
                f.write(lines[0])
                f.writelines(lines[1 + r] for r in rows)
        e = list(e)
        e[header.index("rows")] = str(len(rows))
        e[-1] = new_blocks
        w.writerow(e)
    with open(os.path.join(dst, "MANIFEST.csv"), "w", newline="") as f:
        f.write(out.getvalue())

if __name__ == "__main__":
    main()
