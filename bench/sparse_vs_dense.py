#!/usr/bin/python3
"""Sparse and auto encodings against dense, per compositor, from real_renders.py rounds.json files:
  /usr/bin/python3 bench/sparse_vs_dense.py NEW/rounds.json OLD/rounds.json
medians of the rounds' medians, over dense; bytes the busiest rank sent over dense in brackets;
the cases of NEW, beside the same cases of OLD."""
import json,statistics as st,sys
def table(path, want=None):
    d=json.load(open(path)); out={}
    for case in d:
        key=(case['volume'].split('/')[-1].split('.')[0],case['size'],case['ranks'])
        if want and key not in want: continue
        rows={}
        for rnd in case['rounds']:
            for r in rnd:
                rows.setdefault((r['compositor'],r['encoding']),[]).append((r['median_s'],r['bytes_sent_max']))
        res={}
        for c in ['radix-k','direct-send','binary-swap','tod-tree']:
            dm=st.median(x[0] for x in rows[(c,'dense')]); db=rows[(c,'dense')][0][1]
            res[c]={e:(st.median(x[0] for x in rows[(c,e)])/dm, rows[(c,e)][0][1]/db) for e in ['sparse','auto']}
        out[key]=res
    return out
new=table(sys.argv[1]); old=table(sys.argv[2], set(new))
print('| case | compositor | sparse/dense before (bytes) | sparse/dense now (bytes) | auto/dense now |')
print('|---|---|---|---|---|')
worse=0
for k in new:
    for c in ['radix-k','direct-send','binary-swap','tod-tree']:
        o=old[k][c]['sparse']; n=new[k][c]['sparse']; a=new[k][c]['auto']
        if n[0]>1 and n[1]<1: worse+=1
        print(f"| {k[0]} {k[1]}² P={k[2]} | {c} | {o[0]:.2f} ({o[1]:.2f}) | {n[0]:.2f} ({n[1]:.2f}) | {a[0]:.2f} ({a[1]:.2f}) |")
print('slower than dense while sending fewer bytes:', worse)
