#!/usr/bin/python3
"""The active pixels each of P row regions holds, summed over the ranks of a composite-bench --dump,
max / mean: regions cut by equal rows of the covered rows (--balance rows) against regions cut by
the per-row counts (--balance active, as comm::split_rows cuts them).

    /usr/bin/python3 bench/region_balance.py DUMP_DIR...
"""
import json
import sys

import numpy as np

for d in sys.argv[1:]:
    lay=json.load(open(f'{d}/layout.json')); P=lay['ranks']
    counts=None; y0=10**9; y1=-1
    for r in range(P):
        a=np.load(f'{d}/rank_{r}.npy', mmap_mode='r')[..., 3] > 0
        c=a.sum(axis=1); counts=c if counts is None else counts+c
        x0,yy0,x1,yy1=lay['rects'][r]
        if yy1>yy0: y0=min(y0,yy0); y1=max(y1,yy1)
    rows=np.arange(y0,y1)
    def imbalance(cuts):
        w=[counts[cuts[i]:cuts[i+1]].sum() for i in range(P)]
        return max(w)/np.mean(w)
    even=[y0+(y1-y0)*i//P for i in range(P+1)]
    pre=np.concatenate([[0],np.cumsum(counts[y0:y1])]); tot=pre[-1]
    act=[y0+int(np.searchsorted(pre, tot*i/P)) for i in range(P)]+[y1]
    print(f"{d}: {P} regions of rows {y0}..{y1}: active pixels per region, max/mean: rows {imbalance(even):.2f}, active {imbalance(act):.2f}")
