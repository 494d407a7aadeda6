#!/usr/bin/python3
"""Do isomatch's Python calls run in parallel in Python threads? (they release the GIL)

Describes the same meshes once on one thread and once split between two threads, interleaved and
repeated; prints the wall times and their ratio (two threads / one thread: 1.0 if the GIL serialized
the calls; towards 0.5 on two idle cores, less far because the eSIG construction inside describe
already spreads over every core). The peer is the module itself on one thread, in the
same run. The test suite checks the release functionally (test_gil_is_released_during_describe);
this script measures what it buys, which depends on the machine's load.

Usage: PYTHONPATH=build/python benchmark/python_threads.py [--repeats 3] MESH...
"""
import argparse
import statistics
import threading
import time

import isomatch


def describe_all(meshes):
    for mesh in meshes:
        isomatch.describe(mesh)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("meshes", nargs="+")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    meshes = [isomatch.read_mesh(path) for path in args.meshes]
    halves = [meshes[0::2], meshes[1::2]]
    one, two = [], []
    for _ in range(args.repeats):
        start = time.perf_counter()
        describe_all(meshes)
        one.append(time.perf_counter() - start)
        threads = [threading.Thread(target=describe_all, args=(half,)) for half in halves]
        start = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        two.append(time.perf_counter() - start)
    print(f"{len(meshes)} meshes, median of {args.repeats}: one thread {statistics.median(one):.2f} s, "
          f"two threads {statistics.median(two):.2f} s, ratio {statistics.median(two) / statistics.median(one):.2f}")


if __name__ == "__main__":
    main()
