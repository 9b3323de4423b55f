#!/usr/bin/env python3
"""The numbers the README's Experiments section quotes, from a committed quick-preset results folder (its report.json
and shards/seed*/results.csv): the TD3+BC / IQL table at 2 dims / rate 0.7 (mean ± std, the row's best bolded), every
percent of the oracle with its interval, the Spearman correlation of RMSE and score across the imputers, the Fig. 7
RMSE order per rate, the lowest hopper seed and the ROS dataset's scores.
    scripts/experiment_numbers.py docs/results/quick-5seeds"""
import collections
import csv
import glob
import json
import sys

import numpy as np
from scipy.stats import spearmanr

D = sys.argv[1] if len(sys.argv) > 1 else "docs/results/quick-5seeds"
r = json.load(open(f"{D}/report/report.json"))
A = {(a['agent'], a['dataset'].split(' (')[0] + (' ROS' if 'rosbag' in a['dataset'] else '') + (' twin' if '53,024' in a['dataset'] else ''), a['method']): a for a in r['aggregates']}
meth = ["oracle","zero","mean","hold_last","interpolate","mice","knn","corimp","corimp_ctx","discard"]
for agent in ["td3bc","iql"]:
    for ds in ["halfcheetah-medium","walker2d-medium","hopper-medium"]:
        cells = []
        best = max((A[(agent,ds,m)]['mean'], m) for m in meth if (agent,ds,m) in A)[1]
        for m in meth:
            a = A.get((agent, ds, m))
            if not a: cells.append(""); continue
            t = f"{a['mean']:.1f} ± {a['std']:.1f}"
            cells.append(f"**{t}**" if m == best else t)
        print(agent, ds, " | ".join(cells))
print()
for (agent, ds, m), a in sorted(A.items()):
    if a['percent_of_oracle'] is not None:
        lo, hi = a['percent_of_oracle_ci95']
        print(f"{agent} {ds} {m}: {a['percent_of_oracle']:.0f}% [{lo:.0f}, {hi:.0f}] n={a['n']} seeds={[round(x,1) for x in a['scores']]}")
rows = []
for f in sorted(glob.glob(f"{D}/shards/seed*/results.csv")):
    rows += list(csv.DictReader(open(f)))
for agent in ['td3bc']:
  for env in ['halfcheetah','walker2d','hopper']:
    d = collections.defaultdict(lambda: [[],[]])
    for x in rows:
        if x['env']==env and x['agent']==agent and x['dataset_size']=='200000' and x['rmse'] and x['final_score'] and x['grid']=='fig8':
            d[x['method']][0].append(float(x['rmse'])); d[x['method']][1].append(float(x['final_score']))
    ms = sorted(d); rho, p = spearmanr([np.mean(d[m][0]) for m in ms], [np.mean(d[m][1]) for m in ms])
    print(env, 'spearman %.2f p=%.3f' % (rho, p), {m: round(np.mean(d[m][0]),3) for m in ms})
for env in ['halfcheetah','walker2d','hopper']:
  for rate in ['0.1','0.3','0.5','0.7','0.9']:
    d = collections.defaultdict(list)
    for x in rows:
        if x['grid']=='fig7' and x['env']==env and x['rate']==rate and x['rmse']: d[x['method']].append(float(x['rmse']))
    print(env, rate, ' < '.join(f"{m}:{np.mean(d[m]):.3f}" for m in sorted(d, key=lambda m: np.mean(d[m]))))
hop = [float(x['final_score']) for x in rows if x['env']=='hopper' and x['grid']=='fig8' and x['method'] not in ('mean','hold_last') and x['final_score'] and x['dataset_size']=='200000']
print('hopper min seed score (not mean/hold_last):', min(hop))
for k,a in A.items():
    if 'ROS' in k[1] or 'twin' in k[1]: print(k, round(a['mean'],2), round(a['std'],2), a['n'])
