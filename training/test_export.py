"""The export forms of LSP-GNN (plain-torch GATv2 over an edge list, what train.py exports and
the Rust runtime runs, and over a padded neighbour table, the form of older models) and of an
ensemble of them equal the training form (PyG's GATv2Conv) on random graphs with random weights;
and train.py's within-graph ranking loss on hand-computed cases; the node-feature forms of
load_data.py.

python3 training/test_export.py — prints SKIPPED (and exits 0) when torch or torch-geometric is
not installed, so the README test command can run it everywhere without installing torch."""

import math
import sys
import unittest

try:
    import torch
    from load_data import NODE_FEATURES, with_node_features
    from torch_geometric.data import Data
    from train import drop_edges, losses, ps_loss, rank_loss

    from models import (
        ExportGnnEnsemble,
        ExportLspGnn,
        GnnEnsemble,
        LspGnn,
        edge_list,
        load_gnn,
        neighbour_table,
    )
except ImportError as missing:  # torch is a 2.8 GB install: the tests do not require it
    print(f"SKIPPED training/test_export.py: {missing}")
    sys.exit(0)


def random_graph(n, e, generator):
    src = torch.randint(0, n, (e,), generator=generator)
    dst = torch.randint(0, n, (e,), generator=generator)
    keep = src != dst
    edge_index = torch.stack([torch.cat([src[keep], dst[keep]]), torch.cat([dst[keep], src[keep]])])
    edge_attr = torch.rand(edge_index.shape[1], 1, generator=generator)
    x = torch.rand(n, 6, generator=generator)
    return x, edge_index, edge_attr


class ExportMatchesTraining(unittest.TestCase):
    def test_random_graphs(self):
        for residual, layers in [(False, 4), (True, 4), (False, 6)]:
            generator = torch.Generator().manual_seed(7)
            torch.manual_seed(7)
            model = LspGnn(residual=residual, layers=layers).eval()
            # Non-trivial BatchNorm statistics, so the copied layers are exercised.
            for module in model.modules():
                if isinstance(module, torch.nn.BatchNorm1d):
                    module.running_mean.uniform_(-0.5, 0.5)
                    module.running_var.uniform_(0.5, 2.0)
            over_edges = ExportLspGnn(model).eval()
            over_table = ExportLspGnn(model, edges=False).eval()
            with torch.no_grad():
                for n, e in [(2, 1), (9, 20), (60, 150), (200, 400)]:
                    x, edge_index, edge_attr = random_graph(n, e, generator)
                    expected = model(x, edge_index, edge_attr)
                    for form, got in [
                        ("edge list", over_edges(x, *edge_list(n, edge_index, edge_attr))),
                        ("table", over_table(x, *neighbour_table(n, edge_index, edge_attr))),
                    ]:
                        self.assertEqual(got.shape, (n, 3))
                        error = (got - expected).abs().max().item()
                        where = f"{form}, {n} nodes, residual {residual}, {layers} layers"
                        self.assertLess(error, 1e-5, where)

    def test_six_layers_reload_as_six(self):
        torch.manual_seed(3)
        model = LspGnn(layers=6).eval()
        reloaded = load_gnn(model.state_dict()).eval()
        self.assertEqual(len(reloaded.convs), 6)
        x, edge_index, edge_attr = random_graph(20, 50, torch.Generator().manual_seed(3))
        with torch.no_grad():
            got, expected = reloaded(x, edge_index, edge_attr), model(x, edge_index, edge_attr)
        self.assertEqual(got.tolist(), expected.tolist())

    def test_residual_weights_reload_residual(self):
        generator = torch.Generator().manual_seed(5)
        torch.manual_seed(5)
        model = LspGnn(residual=True).eval()
        reloaded = load_gnn(model.state_dict()).eval()
        plain = LspGnn().eval()
        plain.load_state_dict({k: v for k, v in model.state_dict().items() if k != "residual"})
        with torch.no_grad():
            x, edge_index, edge_attr = random_graph(30, 80, generator)
            expected = model(x, edge_index, edge_attr)
            self.assertTrue(reloaded.is_residual)
            self.assertEqual(reloaded(x, edge_index, edge_attr).tolist(), expected.tolist())
            # The same weights without the skip give other outputs: the marker matters.
            gap = (plain(x, edge_index, edge_attr) - expected).abs().max().item()
            self.assertGreater(gap, 0.01)

    def test_an_ensemble_is_its_members_mean_in_both_forms(self):
        generator = torch.Generator().manual_seed(11)
        torch.manual_seed(11)
        members = [LspGnn().eval() for _ in range(3)]
        ensemble = GnnEnsemble(members).eval()
        # Saved as {"members": [...]}, it loads back as the same ensemble.
        reloaded = load_gnn({"members": [m.state_dict() for m in members]}).eval()
        exported = ExportGnnEnsemble(ensemble).eval()
        names = [name for name, _ in exported.named_parameters()]
        self.assertIn("members.2.out.weight", names)
        with torch.no_grad():
            x, edge_index, edge_attr = random_graph(30, 80, generator)
            outs = [m(x, edge_index, edge_attr) for m in members]
            expected = (outs[0] + outs[1] + outs[2]) / 3
            self.assertLess(
                (ensemble(x, edge_index, edge_attr) - expected).abs().max().item(), 1e-6
            )
            self.assertLess(
                (reloaded(x, edge_index, edge_attr) - expected).abs().max().item(), 1e-6
            )
            got = exported(x, *edge_list(30, edge_index, edge_attr))
            self.assertLess((got - expected).abs().max().item(), 1e-5)

    def test_edge_list_puts_self_loops_first_with_the_mean_attribute(self):
        # Edges 1->0 (0.2), 2->0 (0.6), 0->1 (0.4), and a self loop 2->2 that is dropped.
        edge_index = torch.tensor([[1, 2, 0, 2], [0, 0, 1, 2]])
        src, dst, eattr = edge_list(3, edge_index, torch.tensor([0.2, 0.6, 0.4, 0.9]))
        self.assertEqual(src.tolist(), [0, 1, 2, 1, 2, 0])
        self.assertEqual(dst.tolist(), [0, 1, 2, 0, 0, 1])
        self.assertEqual([round(a, 6) for a in eattr.tolist()], [0.4, 0.4, 0.0, 0.2, 0.6, 0.4])


class RankLoss(unittest.TestCase):
    def test_only_pairs_within_one_graph_count(self):
        # Graph 0: a subgoal leading to the goal (logit 2) and one not (0); graph 1: one not (1).
        # The one pair is (2, 0): log(1 + e^(0 - 2)).
        logit = torch.tensor([2.0, 0.0, 1.0])
        pos = torch.tensor([True, False, False])
        loss = rank_loss(logit, pos, torch.tensor([0, 0, 1]))
        self.assertAlmostEqual(loss.item(), math.log1p(math.exp(-2.0)), places=6)
        # Two pairs in one graph, (1, 3) and (1, -1): their mean.
        loss = rank_loss(torch.tensor([1.0, 3.0, -1.0]), pos, torch.tensor([0, 0, 0]))
        expected = (math.log1p(math.exp(2.0)) + math.log1p(math.exp(-2.0))) / 2
        self.assertAlmostEqual(loss.item(), expected, places=6)

    def test_cost_weighting_weighs_pairs_by_the_dead_end(self):
        # Pairs (1, 3) and (1, -1); the dead ends' re 30 and 10 (the positive's 999 is not a
        # dead end's), mean 20: weights 30 + 20 and 10 + 20.
        pos = torch.tensor([True, False, False])
        re = torch.tensor([999.0, 30.0, 10.0])
        loss = rank_loss(torch.tensor([1.0, 3.0, -1.0]), pos, torch.tensor([0, 0, 0]), re)
        expected = (50 * math.log1p(math.exp(2.0)) + 30 * math.log1p(math.exp(-2.0))) / 80
        self.assertAlmostEqual(loss.item(), expected, places=6)
        # Dead ends of no exploration cost: every pair alike again.
        loss = rank_loss(torch.tensor([1.0, 3.0, -1.0]), pos, torch.tensor([0, 0, 0]), re * 0)
        plain = rank_loss(torch.tensor([1.0, 3.0, -1.0]), pos, torch.tensor([0, 0, 0]))
        self.assertAlmostEqual(loss.item(), plain.item(), places=6)

    def test_no_pair_gives_zero(self):
        pos = torch.tensor([True, False])
        loss = rank_loss(torch.tensor([2.0, 5.0]), pos, torch.tensor([0, 1]))
        self.assertEqual(loss.item(), 0.0)


class PsLoss(unittest.TestCase):
    # One subgoal of four leads to the goal; gen-data's class balance weighs it 2, the others 2/3.
    PS = torch.tensor([1.0, 0.0, 0.0, 0.0])
    WEIGHT = torch.tensor([2.0, 2 / 3, 2 / 3, 2 / 3])

    def test_hand_computed_both_ways(self):
        logit = torch.tensor([0.0, 2.0, 2.0, 2.0])
        pos, neg = math.log(2.0), math.log1p(math.exp(2.0))
        plain = ps_loss(logit, self.PS, self.WEIGHT, balanced=False)
        self.assertAlmostEqual(plain.item(), (pos + 3 * neg) / 4, places=5)
        balanced = ps_loss(logit, self.PS, self.WEIGHT)
        self.assertAlmostEqual(balanced.item(), (2 * pos + 3 * (2 / 3) * neg) / 4, places=5)

    def test_one_shared_logit_settles_on_the_frequency_only_unweighted(self):
        # The loss's slope in a logit shared by the four is zero at the frequency it learns.
        def slope(p, balanced):
            logit = torch.full((4,), math.log(p / (1 - p)), requires_grad=True)
            ps_loss(logit, self.PS, self.WEIGHT, balanced).backward()
            return logit.grad.sum().item()

        self.assertAlmostEqual(slope(0.25, balanced=False), 0.0, places=6)
        self.assertAlmostEqual(slope(0.5, balanced=True), 0.0, places=6)
        self.assertGreater(abs(slope(0.5, balanced=False)), 0.1)


class DropEdges(unittest.TestCase):
    # A path 0-1-2-3 both ways, and node 3 the goal joined to 0 and 1.
    EDGES = torch.tensor([[0, 1, 1, 2, 2, 3, 3, 0, 3, 1], [1, 0, 2, 1, 3, 2, 0, 3, 1, 3]])
    GOAL = torch.tensor([False, False, False, True])

    def test_an_edge_goes_both_ways_together_and_the_goals_stay(self):
        attr = torch.arange(10.0)[:, None]
        dropped = 0
        for seed in range(20):
            g = torch.Generator().manual_seed(seed)
            edges, kept_attr = drop_edges(self.EDGES, attr, self.GOAL, 0.5, g)
            pairs = {tuple(e) for e in edges.t().tolist()}
            self.assertTrue({(2, 3), (3, 2), (3, 0), (0, 3), (3, 1), (1, 3)} <= pairs)
            self.assertEqual((0, 1) in pairs, (1, 0) in pairs)
            self.assertEqual((1, 2) in pairs, (2, 1) in pairs)
            kept = [i for i, e in enumerate(self.EDGES.t().tolist()) if tuple(e) in pairs]
            self.assertEqual(kept_attr[:, 0].tolist(), [float(i) for i in kept])
            dropped += 10 - len(kept)
        self.assertGreater(dropped, 0)

    def test_probability_zero_and_one(self):
        attr = torch.ones(10, 1)
        same, _ = drop_edges(self.EDGES, attr, self.GOAL, 0.0)
        self.assertTrue(torch.equal(same, self.EDGES))
        goal_only, _ = drop_edges(self.EDGES, attr, self.GOAL, 1.0)
        self.assertEqual(goal_only.shape[1], 6)


class CostWeight(unittest.TestCase):
    def test_scales_the_cost_terms_only(self):
        out = torch.tensor([[0.0, 0.5, 0.2], [2.0, 0.1, 0.9], [1.0, 0.3, 0.3]])
        batch = Data(
            local_x=torch.zeros(3, 7),
            is_subgoal=torch.tensor([True, True, False]),
            ps=torch.tensor([1.0, 0.0, 0.0]),
            weight=torch.tensor([1.0, 1.0, 1.0]),
            rs=torch.tensor([70.0, 0.0, 0.0]),
            re=torch.tensor([0.0, 40.0, 0.0]),
        )
        model = lambda x: out  # noqa: E731
        ps_part = ps_loss(out[:2, 0], batch.ps[:2], batch.weight[:2]).item()
        # |0.5 - 0.7| for the subgoal that leads to the goal, |0.9 - 0.4| for the dead end.
        for w in (0.0, 0.5, 1.0, 2.0):
            loss, _ = losses(model, "local", batch, cost_weight=w)
            self.assertAlmostEqual(loss.item(), ps_part + w * (0.2 + 0.5), places=5)


class NodeFeatureForms(unittest.TestCase):
    def graph(self, openness=True, facing=True):
        g = torch.Generator().manual_seed(3)
        n = 4
        local_x = torch.rand(n, 7, generator=g)
        return Data(
            x=local_x[:, :6].clone(),
            local_x=local_x,
            pos=torch.tensor([[0.0, 0.0], [30.0, 40.0], [60.0, 80.0], [0.0, 100.0]]),
            is_subgoal=torch.tensor([False, True, True, False]),
            goal_sight=torch.rand(n, 2, generator=g),
            openness=torch.rand(n, 3, generator=g) if openness else torch.empty(0),
            facing=torch.rand(n, 2, generator=g) if facing else torch.empty(0),
            seed=0,
            step=0,
        )

    def test_each_form_appends_its_columns_in_order(self):
        base = self.graph()
        for form, width in NODE_FEATURES.items():
            x = with_node_features([base.clone()], form)[0].x
            self.assertEqual(x.shape, (4, width), form)
            self.assertTrue(torch.equal(x[:, :6], base.x), form)
        x = with_node_features([base.clone()], "openness")[0].x
        d = base.local_x[:, 6]
        # Goal distance, its excess over the nearest subgoal's (nodes 1 and 2), the straight line
        # to the last node (at 0, 100: 100, 67.1, 63.2, 0 cells) / 100.
        self.assertTrue(torch.equal(x[:, 6], d))
        self.assertTrue(torch.allclose(x[:, 7], d - d[1:3].min()))
        straight = torch.tensor([100.0, (30**2 + 60**2) ** 0.5, (60**2 + 20**2) ** 0.5, 0.0])
        self.assertTrue(torch.allclose(x[:, 8], straight / 100))
        self.assertTrue(torch.equal(x[:, 9:11], base.goal_sight))
        self.assertTrue(torch.equal(x[:, 11:], base.openness))
        x = with_node_features([base.clone()], "facing")[0].x
        self.assertTrue(torch.equal(x[:, 11:14], base.openness))
        self.assertTrue(torch.equal(x[:, 14:], base.facing))

    def test_data_without_openness_is_refused_by_its_form_only(self):
        old = self.graph(openness=False)
        self.assertEqual(with_node_features([old.clone()], "sight")[0].x.shape, (4, 11))
        with self.assertRaisesRegex(ValueError, "no openness per node"):
            with_node_features([old], "openness")

    def test_data_without_facing_is_refused_by_its_form_only(self):
        old = self.graph(facing=False)
        self.assertEqual(with_node_features([old.clone()], "openness")[0].x.shape, (4, 14))
        with self.assertRaisesRegex(ValueError, "no facing per node"):
            with_node_features([old], "facing")


if __name__ == "__main__":
    unittest.main()
