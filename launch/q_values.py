#!/usr/bin/env python3
"""Q-values of a checkpoint's online network in a few hand-made states (serve, return, the first
rally shots at the baseline and at the net, three fatigue levels), to compare with the optimum's
exact action values (`sim/src/oracle.rs`; with advantage learning alpha the gaps are widened by
1 / (1 - alpha)). A diagnostic: `pip install numpy safetensors`, then
`launch/q_values.py runs/ID/checkpoints/match-NNNNN/online.safetensors`. Q = 2 P(point) - 1 under
the points reward and the point horizon. Handles the dueling network only."""
import sys

import numpy as np
from safetensors.numpy import load_file
p=load_file(sys.argv[1])
relu=lambda x: np.maximum(x,0)
def q(obs):
    x=np.array(obs,dtype=np.float32)
    h=relu(p['fc1.weight']@x+p['fc1.bias']); h=relu(p['fc2.weight']@h+p['fc2.bias'])
    v=relu(p['value_fc.weight']@h+p['value_fc.bias']); a=relu(p['adv_fc.weight']@h+p['adv_fc.bias'])
    V=p['value_out.weight']@v+p['value_out.bias']; A=p['adv_out.weight']@a+p['adv_out.bias']
    return V+A-A.mean()
names=["flat_wide","flat_t","kick","ret_aggr","ret_neut","ret_block","r_aggr","r_neut","approach","lob"]
def show(label, obs, ids):
    qq=q(obs); print(label, "  ".join(f"{names[i]}={qq[i]:+.3f}" for i in ids))
# obs: ap, op, ag, og, as, os, serving, deuce, aadv, oadv, tb, afat, ofat, ad, rally, apos, opos, depth
for fat in [0.0, 0.5, 1.0]:
  base=[0,0,0,0,0,0, 1, 0,0,0,0, fat,fat, 0, 0, 0,0,1]
  show(f"serve fat{fat}", base, [0,1,2])
  r=list(base); r[6]=0; show(f"return fat{fat}", r, [3,4,5])
  for rl in [1,3,6]:
    b=list(base); b[14]=rl; b[17]=1; show(f"baseline r{rl} fat{fat}", b, [6,7,8,9])
    n=list(b); n[15]=2; n[17]=2; show(f"net r{rl} fat{fat}", n, [6,7,8,9])
