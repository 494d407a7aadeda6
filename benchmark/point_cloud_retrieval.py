#!/usr/bin/python3
"""Retrieval of point clouds in a database of meshes: nearest-neighbour class accuracy.

  PYTHONPATH=build/python point_cloud_retrieval.py DB_DIR CLASSES.csv CLOUD... [--column fine_class]
                          [--methods bgm fv] [--descriptors DIR]

Each cloud NAME_jJITTER.xyz (as point_cloud_accuracy.py and point_cloud_laplacian_peer.py write
them) is read like a mesh (`isomatch.read_mesh`: surface reconstruction), described with the
database's parameters and ranked against the database; its class is that of its source mesh NAME
in CLASSES.csv (a CSV with a `shape` column). Counted per jitter and method: the nearest database
shape has the source's class ("nearest database mesh"), and the nearest shape other than NAME has
it ("nearest other than the source mesh"). With --descriptors DIR the clouds' descriptors are
kept there as NAME_jJITTER.isod and reused when newer than the cloud."""
import argparse
import csv
import os
import re

import isomatch


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('database')
    parser.add_argument('classes')
    parser.add_argument('clouds', nargs='+')
    parser.add_argument('--column', default='fine_class')
    parser.add_argument('--methods', nargs='+', default=['bgm', 'fv'])
    parser.add_argument('--descriptors', default=None)
    args = parser.parse_args()
    with open(args.classes, newline='') as f:
        label = {row['shape']: row[args.column] for row in csv.DictReader(f)}
    database = isomatch.Database(args.database)
    if args.descriptors:
        os.makedirs(args.descriptors, exist_ok=True)
    hits = {}  # (jitter, method) -> [clouds, nearest right, nearest other than the source right]
    for cloud in args.clouds:
        stem = re.sub(r'\.(xyz|pts|ply)(\.xz|\.gz)?$', '', os.path.basename(cloud))  # NAME_j0.1
        match = re.fullmatch(r'(.+)_j([0-9.]+)', stem)
        if not match or match.group(1) not in label:
            parser.error(f'{cloud}: not NAME_jJITTER.xyz with NAME in {args.classes}')
        source, jitter = match.group(1), match.group(2)
        kept = os.path.join(args.descriptors, stem + '.isod') if args.descriptors else None
        if kept and os.path.exists(kept) and os.path.getmtime(kept) > os.path.getmtime(cloud):
            descriptor = isomatch.load_descriptor(kept)
        else:
            descriptor = isomatch.describe(isomatch.read_mesh(cloud), **database.parameters)
            if kept:
                descriptor.save(kept)
        for method in args.methods:
            ranked = [name for name, _ in database.query(descriptor, top=2, method=method)]
            other = next(name for name in ranked if name != source)
            counts = hits.setdefault((jitter, method), [0, 0, 0])
            counts[0] += 1
            counts[1] += label[ranked[0]] == label[source]
            counts[2] += label[other] == label[source]
            print(f'{stem} {method}: nearest {ranked[0]} ({label[ranked[0]]}), nearest other than {source} '
                  f'{other} ({label[other]})', flush=True)
    for (jitter, method), (clouds, nearest, other) in sorted(hits.items()):
        print(f'jitter {jitter}, {method}: nearest database mesh {nearest}/{clouds}, '
              f'nearest other than the source mesh {other}/{clouds}')


if __name__ == '__main__':
    main()
