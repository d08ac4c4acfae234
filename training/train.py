"""Trains LSP-GNN or LSP-Local on data from `lsp-gnn gen-data`; exports ONNX for our runtime.

python3 training/train.py --model gnn --train TRAIN.jsonl.gz --val VAL.jsonl.gz --steps 3000 \
    --out models/jintersection-gnn.onnx
"""

import argparse
import json
import os
import time

import torch
from load_data import NODE_FEATURES, load, with_node_features
from torch import nn
from torch_geometric.loader import DataLoader

from models import (
    COST_SCALE,
    ExportGnnEnsemble,
    ExportLspGnn,
    GnnEnsemble,
    LspGnn,
    LspLocal,
    edge_list,
)

GOAL_FLAG = 5  # the column of the paper's node features that marks the goal node


def rank_loss(logit, pos, graph, re=None):
    """Mean logistic loss over every (leads to the goal, does not) pair of subgoals of one graph:
    how often a subgoal that leads to the goal is scored below one of the same graph that does
    not (the planner compares subgoals within a graph). With `re` (each subgoal's exploration
    cost), a pair weighs its dead end's re plus the pairs' mean re, scaled to mean 1: ranking an
    expensive dead end first costs the planner more."""
    same = graph[pos][:, None] == graph[~pos][None, :]
    if not same.any():
        return logit.sum() * 0
    gap = logit[~pos][None, :] - logit[pos][:, None]
    loss = nn.functional.softplus(gap[same])
    if re is None:
        return loss.mean()
    cost = re[~pos][None, :].expand_as(gap)[same]
    weight = cost + cost.mean()
    if weight.sum() <= 0:
        return loss.mean()
    return (loss * weight).sum() / weight.sum()


def drop_edges(edge_index, edge_attr, goal_node, p, generator=None):
    """DropEdge: each undirected edge (both directions together) not touching a goal node is
    dropped with probability `p`; the goal node's edges, which carry every node's distance to the
    goal, are kept. `goal_node` is a bool per node."""
    if p <= 0:
        return edge_index, edge_attr
    a, b = edge_index
    n = int(goal_node.numel())
    key = torch.minimum(a, b) * n + torch.maximum(a, b)
    unique, inverse = torch.unique(key, return_inverse=True)
    kept = torch.rand(unique.numel(), generator=generator) >= p
    keep = kept[inverse] | goal_node[a] | goal_node[b]
    return edge_index[:, keep], edge_attr[keep]


def ps_loss(logit, ps, weight, balanced=True):
    """The cross-entropy of ps: weighted by `weight` (gen-data's per-step class balance, the
    paper's weighted cross-entropy) or, with `balanced=False`, plain, whose minimiser is the
    frequency itself (balancing inflates a step's odds by its negatives / positives)."""
    return nn.functional.binary_cross_entropy_with_logits(
        logit, ps, weight=weight if balanced else None
    )


def losses(
    model,
    kind,
    batch,
    rank_weight=0.0,
    rank_cost=False,
    balanced=True,
    drop_edge=0.0,
    cost_weight=1.0,
):
    if kind == "gnn":
        edge_index, edge_attr = drop_edges(
            batch.edge_index, batch.edge_attr, batch.x[:, GOAL_FLAG] > 0.5, drop_edge
        )
        out = model(batch.x, edge_index, edge_attr)
    else:
        out = model(batch.local_x)
    m = batch.is_subgoal
    logit, rs, re = out[m, 0], out[m, 1], out[m, 2]
    ps, w = batch.ps[m], batch.weight[m]
    l_ps = ps_loss(logit, ps, w, balanced)
    pos, neg = ps > 0.5, ps <= 0.5
    if rank_weight:
        re_pairs = batch.re[m] if rank_cost else None
        l_ps = l_ps + rank_weight * rank_loss(logit, pos, batch.batch[m], re_pairs)
    l_rs = (rs[pos] - batch.rs[m][pos] / COST_SCALE).abs().mean() if pos.any() else logit.sum() * 0
    l_re = (re[neg] - batch.re[m][neg] / COST_SCALE).abs().mean() if neg.any() else logit.sum() * 0
    # Counts of [true positives, positives, true negatives, negatives].
    hits = torch.stack(
        [((logit > 0) & pos).sum(), pos.sum(), ((logit <= 0) & neg).sum(), neg.sum()]
    )
    # Summed in the committed order, so that cost_weight 1 trains bit for bit as before.
    return l_ps + cost_weight * l_rs + cost_weight * l_re, hits


def evaluate(model, kind, loader, balanced=True):
    """Mean loss, ps accuracy and balanced ps accuracy (mean of the true positive and true
    negative rates: few subgoals have ps = 1, so plain accuracy flatters a model that says 0)."""
    model.eval()
    total, hits, n = 0.0, torch.zeros(4), 0
    with torch.no_grad():
        for batch in loader:
            loss, h = losses(model, kind, batch, balanced=balanced)
            total, hits, n = total + loss.item(), hits + h, n + 1
    model.train()
    tp, p, tn, q = hits.tolist()
    return total / n, (tp + tn) / max(1, p + q), 0.5 * (tp / max(1, p) + tn / max(1, q))


def weights_path(onnx_path):
    """models/x.onnx -> models/x.pt, the name make_fixture.py and export.py read."""
    return (onnx_path.removesuffix(".onnx")) + ".pt"


def export(model, kind, example, path):
    model.eval()
    if kind == "gnn":
        form = ExportGnnEnsemble if isinstance(model, GnnEnsemble) else ExportLspGnn
        wrapped = form(model).eval()
        src, dst, eattr = edge_list(example.num_nodes, example.edge_index, example.edge_attr)
        args = (example.x, src, dst, eattr)
        names = ["x", "src", "dst", "eattr"]
        n, e = torch.export.Dim("N"), torch.export.Dim("E")
        shapes = ({0: n}, {0: e}, {0: e}, {0: e})
    else:
        wrapped = model
        args = (example.local_x,)
        names = ["x"]
        shapes = ({0: torch.export.Dim("N")},)
    torch.onnx.export(
        wrapped,
        args,
        path,
        input_names=names,
        output_names=["out"],
        dynamic_shapes=shapes,
        dynamo=True,
        opset_version=18,
        external_data=False,
    )


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--model", choices=["gnn", "local"], required=True)
    p.add_argument("--train", required=True)
    p.add_argument("--val", required=True)
    p.add_argument("--steps", type=int, default=3000)
    p.add_argument("--threads", type=int, default=0, help="torch CPU threads (0: torch's default)")
    p.add_argument("--batch", type=int, default=32)
    p.add_argument(
        "--width", type=int, default=8, help="hidden width of every layer (the paper: 8)"
    )
    p.add_argument(
        "--node-features",
        choices=sorted(NODE_FEATURES),
        default="paper",
        help="the GNN's inputs: the paper's 6 node features, those and 3 about the goal (goal), "
        "those 9 and the 2 of the goal sight (sight), those 11 and the 3 of the openness "
        "(openness), or those 14 and the 2 of the facing (facing)",
    )
    p.add_argument(
        "--rank-weight",
        type=float,
        default=0.0,
        help="weight of a within-graph ranking loss on ps beside the cross-entropy (0: off)",
    )
    p.add_argument(
        "--rank-cost",
        action="store_true",
        help="weigh the ranking loss's pairs by the exploration cost of the subgoal that does not "
        "lead to the goal (plus the pairs' mean; off: every pair alike)",
    )
    p.add_argument(
        "--weight-decay",
        type=float,
        default=0.0,
        help="AdamW's decoupled weight decay (0: plain Adam, as the committed models)",
    )
    p.add_argument(
        "--ps-weights",
        choices=["balanced", "none"],
        default="balanced",
        help="ps's cross-entropy weighted by each step's class balance (the paper's, as the "
        "committed models) or unweighted (calibrated ps)",
    )
    p.add_argument(
        "--drop-edge",
        type=float,
        default=0.0,
        help="DropEdge while training: each skeleton edge (not the goal node's) dropped with this "
        "probability per batch (0: off, as the committed models)",
    )
    p.add_argument(
        "--cost-weight",
        type=float,
        default=1.0,
        help="weight of the rs and re L1 losses beside ps's (1: the paper's plain sum, as the "
        "committed models; the validation loss keeps the plain sum)",
    )
    p.add_argument("--layers", type=int, default=4, help="the GNN's GATv2 layers (the paper: 4)")
    p.add_argument(
        "--residual",
        action="store_true",
        help="the GNN's GATv2 layers add their output to their input (off: the paper's)",
    )
    p.add_argument("--out", required=True)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--checkpoints",
        help="directory to keep the weights of every validation point in "
        "(step-NNNNNN.pt), for select_by_cost.py",
    )
    a = p.parse_args()
    torch.manual_seed(a.seed)
    if a.threads:
        torch.set_num_threads(a.threads)
    train, val = load(a.train), load(a.val)
    if a.model == "gnn":
        train = with_node_features(train, a.node_features)
        val = with_node_features(val, a.node_features)
    if a.checkpoints:
        os.makedirs(a.checkpoints, exist_ok=True)
    loader = DataLoader(train, batch_size=a.batch, shuffle=True)
    val_loader = DataLoader(val, batch_size=256)
    model = (
        LspGnn(
            n_in=NODE_FEATURES[a.node_features],
            width=a.width,
            residual=a.residual,
            layers=a.layers,
        )
        if a.model == "gnn"
        else LspLocal(width=a.width)
    )
    opt = (
        torch.optim.AdamW(model.parameters(), lr=1e-3, weight_decay=a.weight_decay)
        if a.weight_decay
        else torch.optim.Adam(model.parameters(), lr=1e-3)
    )
    # The paper: ×0.6 every 10k of 50k steps; scaled to the run's length.
    sched = torch.optim.lr_scheduler.StepLR(opt, step_size=max(1, a.steps // 5), gamma=0.6)
    step, start, log = 0, time.time(), []
    best = (
        float("inf"),
        0,
        None,
    )  # (val loss, step, weights): the exported model is the best on validation
    while step < a.steps:
        for batch in loader:
            loss, _ = losses(
                model,
                a.model,
                batch,
                a.rank_weight,
                a.rank_cost,
                a.ps_weights == "balanced",
                a.drop_edge,
                a.cost_weight,
            )
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            step += 1
            if step % max(1, a.steps // 20) == 0 or step == a.steps:
                vl, va, vb = evaluate(model, a.model, val_loader, a.ps_weights == "balanced")
                log.append(
                    {
                        "step": step,
                        "train_loss": loss.item(),
                        "val_loss": vl,
                        "val_ps_accuracy": va,
                        "val_ps_balanced_accuracy": vb,
                    }
                )
                print(json.dumps(log[-1]), flush=True)
                if a.checkpoints:
                    torch.save(
                        model.state_dict(), os.path.join(a.checkpoints, f"step-{step:06d}.pt")
                    )
                if vl < best[0]:
                    best = (vl, step, {k: v.clone() for k, v in model.state_dict().items()})
            if step >= a.steps:
                break
    model.load_state_dict(best[2])
    torch.save(model.state_dict(), weights_path(a.out))
    export(model, a.model, val[0], a.out)
    print(
        json.dumps(
            {
                "trained_s": round(time.time() - start, 1),
                "train_graphs": len(train),
                "val_graphs": len(val),
                "best_step": best[1],
                "best_val_loss": best[0],
                "out": a.out,
            }
        )
    )


if __name__ == "__main__":
    main()
