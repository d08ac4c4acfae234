"""Trains LSP-GNN or LSP-Local on data from `lsp-gnn gen-data` and exports ONNX for tract.

python3 training/train.py --model gnn --train TRAIN.jsonl.gz --val VAL.jsonl.gz --steps 3000 --out models/jintersection-gnn.onnx
"""
import argparse
import json
import time

import torch
from torch import nn
from torch_geometric.loader import DataLoader

from load_data import load
from models import COST_SCALE, ExportLspGnn, LspGnn, LspLocal, neighbour_table


def losses(model, kind, batch):
    out = model(batch.x, batch.edge_index, batch.edge_attr) if kind == "gnn" else model(batch.local_x)
    m = batch.is_subgoal
    logit, rs, re = out[m, 0], out[m, 1], out[m, 2]
    ps, w = batch.ps[m], batch.weight[m]
    bce = nn.functional.binary_cross_entropy_with_logits(logit, ps, weight=w)
    pos, neg = ps > 0.5, ps <= 0.5
    l_rs = (rs[pos] - batch.rs[m][pos] / COST_SCALE).abs().mean() if pos.any() else logit.sum() * 0
    l_re = (re[neg] - batch.re[m][neg] / COST_SCALE).abs().mean() if neg.any() else logit.sum() * 0
    accuracy = ((logit > 0) == pos).float().mean()
    return bce + l_rs + l_re, accuracy


def evaluate(model, kind, loader):
    model.eval()
    total, acc, n = 0.0, 0.0, 0
    with torch.no_grad():
        for batch in loader:
            loss, a = losses(model, kind, batch)
            total, acc, n = total + loss.item(), acc + a.item(), n + 1
    model.train()
    return total / n, acc / n


def export(model, kind, example, path):
    model.eval()
    if kind == "gnn":
        wrapped = ExportLspGnn(model).eval()
        nbr, eattr, mask = neighbour_table(example.num_nodes, example.edge_index, example.edge_attr)
        args = (example.x, nbr, eattr, mask)
        names = ["x", "nbr", "eattr", "mask"]
        n, k = torch.export.Dim("N"), torch.export.Dim("K")
        shapes = {"x": {0: n}, "nbr": {0: n, 1: k}, "eattr": {0: n, 1: k}, "mask": {0: n, 1: k}}
    else:
        wrapped = model
        args = (example.local_x,)
        names = ["x"]
        shapes = {"x": {0: torch.export.Dim("N")}}
    torch.onnx.export(wrapped, args, path, input_names=names, output_names=["out"], dynamic_shapes=shapes,
                      dynamo=True, opset_version=18, external_data=False)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--model", choices=["gnn", "local"], required=True)
    p.add_argument("--train", required=True)
    p.add_argument("--val", required=True)
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--batch", type=int, default=32)
    p.add_argument("--out", required=True)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    torch.manual_seed(a.seed)
    train, val = load(a.train), load(a.val)
    loader = DataLoader(train, batch_size=a.batch, shuffle=True)
    val_loader = DataLoader(val, batch_size=256)
    model = LspGnn() if a.model == "gnn" else LspLocal()
    opt = torch.optim.Adam(model.parameters(), lr=1e-3)
    # The paper: ×0.6 every 10k of 50k steps; scaled to the run's length.
    sched = torch.optim.lr_scheduler.StepLR(opt, step_size=max(1, a.steps // 5), gamma=0.6)
    step, start, log = 0, time.time(), []
    while step < a.steps:
        for batch in loader:
            loss, _ = losses(model, a.model, batch)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            step += 1
            if step % max(1, a.steps // 10) == 0 or step == a.steps:
                vl, va = evaluate(model, a.model, val_loader)
                log.append({"step": step, "train_loss": loss.item(), "val_loss": vl, "val_ps_accuracy": va})
                print(json.dumps(log[-1]), flush=True)
            if step >= a.steps:
                break
    torch.save(model.state_dict(), a.out + ".pt")
    export(model, a.model, val[0], a.out)
    print(json.dumps({"trained_s": round(time.time() - start, 1), "train_graphs": len(train), "val_graphs": len(val), "out": a.out}))


if __name__ == "__main__":
    main()
