"""LSP-GNN and LSP-Local (paper §V-B), the plain-torch form of LSP-GNN the Rust runtime runs
(written when tract ran it), and ensembles of LSP-GNN.

Outputs per node: [ps logit, rs / 100, re / 100] (costs in units of 100 cells).
"""

import torch
from torch import nn
from torch_geometric.nn import GATv2Conv

WIDTH = 8  # the paper's hidden dimension
COST_SCALE = 100.0


def block(n_in, n_out):
    return nn.Sequential(nn.Linear(n_in, n_out), nn.BatchNorm1d(n_out), nn.LeakyReLU(0.1))


class LspGnn(nn.Module):
    """3 per-node layers, 4 GATv2 layers (the paper's; `layers` others) with the 1-d edge
    feature, a per-node output layer. With `residual`, each GATv2 layer's output is added to its
    input (a node keeps its own features through the layers); the saved weights then hold a
    `residual` marker."""

    def __init__(self, n_in=6, width=WIDTH, residual=False, layers=4):
        super().__init__()
        self.is_residual = residual
        if residual:
            self.register_buffer("residual", torch.ones(1))
        self.local = nn.Sequential(block(n_in, width), block(width, width), block(width, width))
        self.convs = nn.ModuleList(
            [GATv2Conv(width, width, edge_dim=1, fill_value="mean") for _ in range(layers)]
        )
        self.norms = nn.ModuleList([nn.BatchNorm1d(width) for _ in range(layers)])
        self.out = nn.Linear(width, 3)

    def forward(self, x, edge_index, edge_attr):
        h = self.local(x)
        for conv, norm in zip(self.convs, self.norms, strict=True):
            layer = nn.functional.leaky_relu(norm(conv(h, edge_index, edge_attr)), 0.1)
            h = h + layer if self.is_residual else layer
        return self.out(h)


class LspLocal(nn.Module):
    """The same without message passing: the GATv2 layers become per-node layers (7 inputs)."""

    def __init__(self, n_in=7, width=WIDTH):
        super().__init__()
        self.net = nn.Sequential(*[block(n_in if k == 0 else width, width) for k in range(7)])
        self.out = nn.Linear(width, 3)

    def forward(self, x):
        return self.out(self.net(x))


def saved_width(state_dict):
    """The hidden width of saved LspGnn or LspLocal weights (the output layer's input size)."""
    return state_dict["out.weight"].shape[1]


def saved_layers(state_dict):
    """The GATv2 layer count of saved LspGnn weights."""
    return sum(1 for key in state_dict if key.startswith("convs.") and key.endswith(".att"))


def saved_inputs(state_dict):
    """The node feature count of saved LspGnn weights (the first layer's input size)."""
    return state_dict["local.0.0.weight"].shape[1]


def mean_of(outputs):
    """The members' outputs summed in order, then divided by their number (the order the Rust
    runtime's fused ensemble adds them in)."""
    total = outputs[0]
    for out in outputs[1:]:
        total = total + out
    return total / len(outputs)


class GnnEnsemble(nn.Module):
    """The mean output of several LspGnn networks (ps logit, rs, re averaged)."""

    def __init__(self, members):
        super().__init__()
        self.members = nn.ModuleList(members)

    def forward(self, x, edge_index, edge_attr):
        return mean_of([m(x, edge_index, edge_attr) for m in self.members])


def load_gnn(saved):
    """An LspGnn from its saved weights, or a GnnEnsemble from {"members": [weights, ...]}."""
    if "members" in saved:
        members = [load_gnn(weights) for weights in saved["members"]]
        return GnnEnsemble(members)
    model = LspGnn(
        n_in=saved_inputs(saved),
        width=saved_width(saved),
        residual="residual" in saved,
        layers=saved_layers(saved),
    )
    model.load_state_dict(saved)
    return model


class ExportGatv2(nn.Module):
    """GATv2 (heads=1, self loops with the mean incoming edge attribute) over a padded table of
    incoming neighbours: nbr [N, K] (int64, entry 0 the node itself), eattr [N, K], mask [N, K]."""

    def __init__(self, conv: GATv2Conv):
        super().__init__()
        self.lin_l, self.lin_r, self.lin_edge = conv.lin_l, conv.lin_r, conv.lin_edge
        self.att = nn.Parameter(conv.att.detach().reshape(-1).clone())
        self.bias = nn.Parameter(conv.bias.detach().clone())

    def forward(self, h, nbr, eattr, mask):
        # Flat [N·K, C] rows throughout: same-shape elementwise ops and row gathers, which tract
        # runs far faster than broadcasts over [N, K, C].
        n, k = nbr.shape
        xl = self.lin_l(h)
        xr = self.lin_r(h)
        xj = torch.index_select(xl, 0, nbr.reshape(-1))
        xi = torch.index_select(xr, 0, nbr[:, :1].expand(n, k).reshape(-1))
        e = xj + xi + self.lin_edge(eattr.reshape(-1, 1))
        score = (nn.functional.leaky_relu(e, 0.2) @ self.att.unsqueeze(1)).reshape(n, k)
        score = score.masked_fill(mask < 0.5, -1e9)
        alpha = torch.softmax(score, dim=1) * mask
        return (alpha.reshape(-1, 1) * xj).reshape(n, k, -1).sum(1) + self.bias


class ExportGatv2Edges(ExportGatv2):
    """The same GATv2 over an edge list: src [E], dst [E] (int64, edges src -> dst, the N self
    loops included) and eattr [E]. The per-target softmax and sum are scatters (ScatterElements
    max / add), so the work grows with E rather than with N times the largest in-degree (the goal
    node's in-degree is N)."""

    def forward(self, h, src, dst, eattr):
        xl = self.lin_l(h)
        xj = torch.index_select(xl, 0, src)
        xi = torch.index_select(self.lin_r(h), 0, dst)
        e = xj + xi + self.lin_edge(eattr.unsqueeze(1))
        score = (nn.functional.leaky_relu(e, 0.2) @ self.att.unsqueeze(1)).squeeze(1)
        # Every node has its self loop, so the per-target maximum starts from any real score.
        top = torch.full_like(h[:, 0], -1e30).scatter_reduce(0, dst, score, reduce="amax")
        ex = torch.exp(score - torch.index_select(top, 0, dst))
        denominator = torch.zeros_like(top).scatter_add(0, dst, ex)
        alpha = ex / torch.index_select(denominator, 0, dst)
        weighted = alpha.unsqueeze(1) * xj
        out = torch.zeros_like(xl).index_add(0, dst, weighted)
        return out + self.bias


class ExportLspGnn(nn.Module):
    """LspGnn's weights in the tract-friendly form (eval mode): over the padded neighbour table
    (`edges=False`, inputs x, nbr, eattr, mask) or over the edge list (inputs x, src, dst, eattr;
    what train.py exports)."""

    def __init__(self, model: LspGnn, edges=True):
        super().__init__()
        self.local = model.local
        self.convs = nn.ModuleList(
            [(ExportGatv2Edges if edges else ExportGatv2)(c) for c in model.convs]
        )
        self.norms = model.norms
        self.out = model.out
        self.is_residual = model.is_residual

    def forward(self, x, g1, g2, g3):
        # (nbr, eattr, mask) or (src, dst, eattr)
        h = self.local(x)
        for conv, norm in zip(self.convs, self.norms, strict=True):
            layer = nn.functional.leaky_relu(norm(conv(h, g1, g2, g3)), 0.1)
            h = h + layer if self.is_residual else layer
        return self.out(h)


class ExportGnnEnsemble(nn.Module):
    """A GnnEnsemble in the edge-list export form: members named members.0., members.1., ..."""

    def __init__(self, ensemble: GnnEnsemble):
        super().__init__()
        self.members = nn.ModuleList([ExportLspGnn(m) for m in ensemble.members])

    def forward(self, x, src, dst, eattr):
        return mean_of([m(x, src, dst, eattr) for m in self.members])


def edge_list(num_nodes, edge_index, edge_attr):
    """src, dst, eattr for ExportGatv2Edges from a PyG edge list (edges j -> i): the self loops
    first (node i's carries the mean of its incoming edge attributes, 0 without any), then every
    edge that is not a self loop, in order."""
    src, dst = edge_index
    attr = edge_attr.reshape(-1)
    keep = src != dst
    src, dst, attr = src[keep], dst[keep], attr[keep]
    count = torch.zeros(num_nodes).index_add(0, dst, torch.ones_like(attr))
    mean = torch.zeros(num_nodes).index_add(0, dst, attr) / count.clamp(min=1)
    loops = torch.arange(num_nodes)
    return torch.cat([loops, src]), torch.cat([loops, dst]), torch.cat([mean, attr])


def neighbour_table(num_nodes, edge_index, edge_attr):
    """nbr, eattr, mask for ExportGatv2 from a PyG edge list (edges j -> i), self loop first."""
    src, dst = edge_index
    incoming = [[] for _ in range(num_nodes)]
    for j, i, a in zip(src.tolist(), dst.tolist(), edge_attr.reshape(-1).tolist(), strict=True):
        if i != j:
            incoming[i].append((j, a))
    k = 1 + max((len(v) for v in incoming), default=0)
    nbr = torch.zeros(num_nodes, k, dtype=torch.long)
    eattr = torch.zeros(num_nodes, k)
    mask = torch.zeros(num_nodes, k)
    for i, edges in enumerate(incoming):
        mean = sum(a for _, a in edges) / len(edges) if edges else 0.0
        row = [(i, mean)] + edges
        for c, (j, a) in enumerate(row):
            nbr[i, c], eattr[i, c], mask[i, c] = j, a, 1.0
        for c in range(len(row), k):
            nbr[i, c] = i
    return nbr, eattr, mask
