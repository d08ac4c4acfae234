"""How well does a GNN rank subgoals by ps? Trains LspGnn on gen-data graphs with the paper's 6
node features, with the 3 goal features added (load_data.with_goal_features), with the goal
sight too (with_sight_features) or with the openness as well (with_openness_features), and
prints the validation loss, the ps AUC overall and on room-side and other subgoals (by the
node's class) and each side's mean ps against the share that leads to the goal, every tenth of
the run; or scores saved weights. No model is written.

    python3 training/feature_probe.py --node-features goal --train T.jsonl.gz --val V.jsonl.gz
    python3 training/feature_probe.py --node-features paper --train - --val V.jsonl.gz \
        --evaluate models/university-gnn.pt
"""

import argparse
import json
import time

import torch
from load_data import NODE_FEATURES, load, with_node_features
from torch_geometric.loader import DataLoader
from train import losses

from models import LspGnn, load_gnn


def auc(scores, labels):
    """Area under the ROC curve (ties count half)."""
    pos, neg = scores[labels], scores[~labels]
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    order = torch.cat([pos, neg]).argsort()
    ranks = torch.empty(len(order))
    ranks[order] = torch.arange(1, len(order) + 1, dtype=torch.float32)
    return float((ranks[: len(pos)].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg)))


def scores(model, loader):
    model.eval()
    total, n, logits, labels, rooms = 0.0, 0, [], [], []
    with torch.no_grad():
        for batch in loader:
            loss, _ = losses(model, "gnn", batch)
            total, n = total + loss.item(), n + 1
            out = model(batch.x, batch.edge_index, batch.edge_attr)
            m = batch.is_subgoal
            logits.append(out[m, 0])
            labels.append(batch.ps[m] > 0.5)
            rooms.append(batch.x[m, 0] > 0.5)
    model.train()
    logit, label, room = torch.cat(logits), torch.cat(labels), torch.cat(rooms)
    ps, hit = torch.sigmoid(logit), label.float()
    return {
        "val_loss": total / n,
        "auc": auc(logit, label),
        "auc_room": auc(logit[room], label[room]),
        "auc_other": auc(logit[~room], label[~room]),
        "subgoals_room": int(room.sum()),
        "subgoals_other": int((~room).sum()),
        # Mean predicted ps against the share of subgoals that lead to the goal, per side.
        "mean_ps_room": float(ps[room].mean()),
        "leads_room": float(hit[room].mean()),
        "mean_ps_other": float(ps[~room].mean()),
        "leads_other": float(hit[~room].mean()),
    }


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--node-features", choices=sorted(NODE_FEATURES), required=True)
    p.add_argument("--train", required=True)
    p.add_argument("--val", required=True)
    p.add_argument("--steps", type=int, default=6000)
    p.add_argument("--batch", type=int, default=48)
    p.add_argument("--width", type=int, default=32)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--evaluate", help="score these saved weights (.pt) and stop")
    a = p.parse_args()
    torch.manual_seed(a.seed)
    torch.set_num_threads(1)
    if a.evaluate:
        model = load_gnn(torch.load(a.evaluate))
        val = with_node_features(load(a.val), a.node_features)
        row = {"weights": a.evaluate, **scores(model, DataLoader(val, batch_size=256))}
        print(json.dumps(row))
        return
    train, val = load(a.train), load(a.val)
    train, val = (
        with_node_features(train, a.node_features),
        with_node_features(val, a.node_features),
    )
    loader = DataLoader(train, batch_size=a.batch, shuffle=True)
    val_loader = DataLoader(val, batch_size=256)
    model = LspGnn(n_in=train[0].x.shape[1], width=a.width)
    opt = torch.optim.Adam(model.parameters(), lr=1e-3)
    sched = torch.optim.lr_scheduler.StepLR(opt, step_size=max(1, a.steps // 5), gamma=0.6)
    step, start = 0, time.time()
    while step < a.steps:
        for batch in loader:
            loss, _ = losses(model, "gnn", batch)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            step += 1
            if step % max(1, a.steps // 10) == 0:
                row = {"node_features": a.node_features, "step": step, **scores(model, val_loader)}
                row["elapsed_s"] = round(time.time() - start)
                print(json.dumps(row), flush=True)
            if step >= a.steps:
                break


if __name__ == "__main__":
    main()
