#!/usr/bin/python3
"""FAISS as the prefilter of the two-stage search (issue 15 §3: "if a well-kept library does the
prefilter better, measure it against your own scan"), on a packed database file.

The same rows as isomatch's FV prefilter (the uint16 FV features of doc/packed_format.md), the
first row as the query:
  - faiss.IndexFlat(d, METRIC_L1) on float32 copies of the rows (FAISS has no 16-bit L1 index),
    one search for the query's k = 1000 nearest, one thread; and the same with the query in both
    orders (two searches), as isomatch's scan compares the feature and its reversal;
  - scipy.spatial.distance.cdist(query, rows, 'cityblock') in float64, the peer
    isomatch_scale_benchmark reports its own scan against.
Seconds per database row, medians of 5 runs; also the index's memory per row. Run it on a file
that isomatch_scale_benchmark --keep left, next to the scan time that run printed.

Needs Debian's python3-faiss (not among the packages of the build and tests).

Usage: faiss_prefilter_peer.py FILE.isop
"""
import statistics
import sys
import time

import faiss
import numpy as np
from scipy.spatial.distance import cdist

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from scale_peers import read_layout  # noqa: E402  (the layout reader of the packed file)


def median_time(work, repeats=5):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    path = sys.argv[1]
    count, references, block, stride, rows_offset, _ = read_layout(path)
    rows = np.memmap(path, dtype="<u2", mode="r", offset=rows_offset, shape=(count, stride))
    length = references * block
    features = np.ascontiguousarray(rows[:, :length], dtype=np.float32)
    query = features[:1].copy()
    reversed_query = query.reshape(references, block)[::-1].reshape(1, length).copy()
    faiss.omp_set_num_threads(1)
    index = faiss.IndexFlat(length, faiss.METRIC_L1)
    index.add(features)
    k = min(1000, count)
    one = median_time(lambda: index.search(query, k))
    both = median_time(lambda: index.search(np.vstack([query, reversed_query]), k))
    _, found = index.search(query, 1)
    assert found[0, 0] == 0, "the query row must be its own nearest"
    as_double = features.astype(np.float64)
    scipy_seconds = median_time(lambda: cdist(query.astype(np.float64), as_double, "cityblock"))
    print(f"rows {count}, length {length}")
    print(f"faiss_flat_l1_seconds_per_row {one / count:.6e}")
    print(f"faiss_flat_l1_two_orders_seconds_per_row {both / count:.6e}")
    print(f"cdist_cityblock_seconds_per_row {scipy_seconds / count:.6e}")
    print(f"faiss_index_bytes_per_row {4 * length}")


if __name__ == "__main__":
    main()
