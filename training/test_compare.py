"""Tests of compare.py (no torch needed): python3 training/test_compare.py"""

import unittest

from compare import paired, summary


def run(seeds, costs, planner="lsp-gnn", failed=0):
    rows = {"trials": len(costs), "successes": len(costs) - failed, "costs_cells": costs}
    return {"env": "university", "seeds": seeds, "planners": {planner: rows}}


class Compare(unittest.TestCase):
    def test_hand_computed_differences(self):
        # Differences -2, 0, +1, -3: mean -1; A cheaper on two, equal on one, dearer on one.
        s = summary([8.0, 5.0, 7.0, 1.0], [10.0, 5.0, 6.0, 4.0])
        self.assertEqual((s["trials"], s["mean_a"], s["mean_b"]), (4, 5.25, 6.25))
        self.assertEqual(s["difference"], -1.0)
        self.assertEqual((s["a_cheaper"], s["equal"], s["a_dearer"]), (2, 1, 1))
        low, high = s["interval"]
        # Resampled means lie between the least and the largest difference, around the mean.
        self.assertTrue(-3.0 <= low <= -1.0 <= high <= 1.0)

    def test_a_constant_difference_has_no_width(self):
        s = summary([3.0, 4.0, 5.0], [1.0, 2.0, 3.0])
        self.assertEqual(s["interval"], [2.0, 2.0])

    def test_files_pair_in_order_and_must_hold_the_same_trials(self):
        a, b = paired(
            [run([0, 2], [1.0, 2.0]), run([5, 6], [3.0])],
            [run([0, 2], [1.5, 2.5]), run([5, 6], [2.0])],
            "lsp-gnn",
            "lsp-gnn",
        )
        self.assertEqual((a, b), ([1.0, 2.0, 3.0], [1.5, 2.5, 2.0]))
        with self.assertRaisesRegex(SystemExit, "not the same trials"):
            paired([run([0, 2], [1.0])], [run([0, 3], [1.0])], "lsp-gnn", "lsp-gnn")
        with self.assertRaisesRegex(SystemExit, "failed 1 trials"):
            paired(
                [run([0, 2], [1.0, 2.0], failed=1)], [run([0, 2], [1.0, 2.0])], "lsp-gnn", "lsp-gnn"
            )
        with self.assertRaisesRegex(SystemExit, "no planner 'optimistic'"):
            paired([run([0, 1], [1.0])], [run([0, 1], [1.0])], "lsp-gnn", "optimistic")


if __name__ == "__main__":
    unittest.main()
