#!/usr/bin/python3
"""The peers of the two stages of isomatch's two-stage search, on a packed database file.

  - prefilter: scipy.spatial.distance.cdist(query, rows, 'cityblock') over the file's uint16 FV
    rows (converted to float64 once, outside the timing, as cdist needs), the query being row 0
    in its stored order: seconds per database row (median of 5 runs). isomatch's scan also
    compares the reversed order, so it does twice the arithmetic of this peer.
  - exact stage: scipy.optimize.linear_sum_assignment on the L1 cost matrix of the PSSDs of two
    shapes of the file (cdist 'cityblock', outside the timing): seconds of the solve alone (median
    of 21 runs over pairs 0-1, 0-2, ...). isomatch's BGM time includes building the cost matrix.

The file is read with numpy.memmap from the layout of doc/packed_format.md.
Prints two lines, `cdist_cityblock_seconds_per_row S` and `linear_sum_assignment_seconds S`,
for isomatch_scale_benchmark --peers to read.

Usage: scale_peers.py FILE.isop
"""
import statistics
import struct
import sys
import time

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import cdist


def read_layout(path):
    with open(path, "rb") as f:
        header = f.read(256)
    if header[:8] != b"ISOMPACK":
        raise SystemExit(f"{path}: not a packed database")
    count, = struct.unpack_from("<Q", header, 16)
    references, block, stride = struct.unpack_from("<III", header, 24)
    rows, = struct.unpack_from("<Q", header, 56)
    pssd, = struct.unpack_from("<Q", header, 80)
    return count, references, block, stride, rows, pssd


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    path = sys.argv[1]
    count, references, block, stride, rows_offset, pssd_offset = read_layout(path)
    rows = np.memmap(path, dtype="<u2", mode="r", offset=rows_offset, shape=(count, stride))
    length = references * block
    features = np.asarray(rows[:, :length], dtype=np.float64)
    query = features[:1]
    times = []
    for _ in range(5):
        start = time.perf_counter()
        cdist(query, features, "cityblock")
        times.append(time.perf_counter() - start)
    print(f"cdist_cityblock_seconds_per_row {statistics.median(times) / count:.6e}")

    pssd = np.memmap(path, dtype="<u4", mode="r", offset=pssd_offset, shape=(count, references, block))
    a = np.asarray(pssd[0], dtype=np.float64) / 2.0**20
    times = []
    for k in range(1, 22):
        b = np.asarray(pssd[k % count], dtype=np.float64) / 2.0**20
        cost = cdist(a, b, "cityblock")
        start = time.perf_counter()
        linear_sum_assignment(cost)
        times.append(time.perf_counter() - start)
    print(f"linear_sum_assignment_seconds {statistics.median(times):.6e}")


if __name__ == "__main__":
    main()
