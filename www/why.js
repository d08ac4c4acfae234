// Why an LSP planner heads where it does (paper Eq. 2), from one step's record: the subgoals in
// the chosen order with ps, rs, re and travel distance, the expected cost of that order against
// the best order that starts elsewhere, what changed when the target changed, and the other
// learned planner's predictions for the same subgoals.

const OTHER = { 'lsp-gnn': 'LSP-Local', 'lsp-local': 'LSP-GNN' };
const UNSEARCHED_SHOWN = 4;
// The id of the goal itself in an explanation: the goal is in known space but Optimistic's route
// to it is shorter through unknown space (by more than the switch margin), so the known route is weighed beside the subgoals.
const GOAL_ID = 4294967295;
const choice = (id) => (id === GOAL_ID ? 'the goal (through known space)' : `subgoal ${id}`);
const cells = (x) => (x === null || x === undefined ? '∞' : x.toFixed(1));

/** The sentence for the explanation's reason. */
function reasonText(e, others) {
  const next = others[0];
  const elsewhere = next
    ? `the best order that starts elsewhere (${choice(next.first)} first) costs ${cells(next.expectedCost)}` +
      (next.expectedCost !== null && e.expectedCost !== null
        ? ` (${next.expectedCost - e.expectedCost >= 0 ? '+' : '−'}${Math.abs(next.expectedCost - e.expectedCost).toFixed(1)})`
        : '')
    : 'there is no other subgoal to start with';
  switch (e.reason) {
    case 'cheapest':
      return `It starts the order of least expected cost, ${cells(e.expectedCost)} cells (Eq. 2); ${elsewhere}.`;
    case 'kept-nothing-new':
      return `It was the target last step and that step revealed nothing new, so the robot keeps it (expected cost ${cells(e.expectedCost)} cells); ${elsewhere}.`;
    case 'kept-within-margin':
      return `It was the target last step; switching would save no more than the ${e.switchMargin.toFixed(1)}-cell margin (expected cost ${cells(e.expectedCost)} cells); ${elsewhere}.`;
    case 'optimistic-within-margin':
      return `Optimistic's route to the goal leaves known space through it, and its best order costs no more than ${Math.round(e.optimisticMargin * 100)}% above the cheapest (expected cost ${cells(e.expectedCost)} cells), so the robot keeps to that way; ${elsewhere}.`;
    default:
      return 'No order of the subgoals has a finite cost (they are cut off from each other): it heads for the nearest.';
  }
}

/** What changed between the last plan and this one, when the target changed. */
function changeText(record, previous) {
  const target = record.explanation?.order[0];
  const before = previous?.explanation?.order[0];
  if (before === undefined || target === undefined || before === target) return '';
  const old = new Map(previous.subgoals.map((s) => [s.id, s]));
  const moved = record.subgoals
    .filter((s) => old.has(s.id) && Math.abs(s.ps - old.get(s.id).ps) >= 0.1)
    .sort((a, b) => Math.abs(b.ps - old.get(b.id).ps) - Math.abs(a.ps - old.get(a.id).ps))
    .slice(0, 3)
    .map((s) => `subgoal ${s.id}'s ps ${old.get(s.id).ps.toFixed(2)} → ${s.ps.toFixed(2)}`);
  const parts = [`${previous.revealedCount} cells seen since the last plan`];
  if (before !== GOAL_ID && !record.subgoals.some((s) => s.id === before)) parts.push(`subgoal ${before} is gone`);
  parts.push(...moved);
  return `The target changed from ${choice(before)} to ${choice(target)}: ${parts.join('; ')}.`;
}

/** Fills `container` with the explanation of `record` (a step of `planner`'s trial). */
export function explain(container, planner, record, previous) {
  const e = record.explanation;
  container.replaceChildren();
  container.dataset.planner = planner.id;
  const title = document.createElement('h3');
  container.append(title);
  if (!e) {
    title.textContent = `${planner.title}: ${record.stats.done ? 'the trial has ended' : record.stats.steps === 0 ? 'no plan yet (step to start)' : 'the goal is in sight: it drives straight there'}`;
    return;
  }
  const target = e.order[0];
  title.textContent = `Why ${planner.title} heads for ${choice(target)}`;
  const others = e.alternatives.filter((a) => a.first !== target);
  const reason = document.createElement('p');
  reason.className = 'why-reason';
  reason.textContent = reasonText(e, others);
  container.append(reason);
  const change = changeText(record, previous);
  if (change) {
    const p = document.createElement('p');
    p.className = 'why-change';
    p.textContent = change;
    container.append(p);
  }
  const bestFrom = new Map(e.alternatives.map((a) => [a.first, a.expectedCost]));
  const rank = new Map(e.order.map((id, k) => [id, k]));
  const second = OTHER[planner.id] && record.subgoals.some((s) => s.second);
  // The searched subgoals in order, then the most promising few of the rest.
  // The goal is a sure choice: ps 1, nothing beyond it, its distance the known route's length.
  const goal = { id: GOAL_ID, ps: 1, rs: 0, re: 0, distance: bestFrom.get(GOAL_ID) ?? 0 };
  const searched = e.order
    .map((id) => (id === GOAL_ID ? goal : record.subgoals.find((s) => s.id === id)))
    .filter(Boolean);
  const rest = record.subgoals.filter((s) => !rank.has(s.id)).sort((a, b) => b.ps - a.ps || a.id - b.id);
  const rows = [...searched, ...rest.slice(0, UNSEARCHED_SHOWN)];
  const table = document.createElement('table');
  table.className = 'why-table';
  table.innerHTML = `<thead><tr><th>order</th><th>subgoal</th><th>ps</th>${second ? `<th>ps (${OTHER[planner.id]})</th>` : ''}
    <th>rs</th><th>re</th><th>distance</th><th>best expected cost if first</th></tr></thead>`;
  const body = document.createElement('tbody');
  for (const s of rows) {
    const tr = document.createElement('tr');
    tr.dataset.subgoal = String(s.id);
    if (s.id === target) tr.className = 'target';
    const order = rank.has(s.id) ? String(rank.get(s.id) + 1) : '—';
    const disagree = second && s.second && Math.abs(s.second.ps - s.ps) >= 0.3 ? ' class="disagree"' : '';
    tr.innerHTML = `<td>${order}</td><td>${s.id === GOAL_ID ? 'goal' : s.id}</td><td class="ps">${s.ps.toFixed(2)}</td>${
      second ? `<td class="second-ps"${disagree}>${s.second ? s.second.ps.toFixed(2) : '—'}</td>` : ''
    }<td class="rs">${s.rs.toFixed(1)}</td><td class="re">${s.re.toFixed(1)}</td><td class="distance">${s.distance.toFixed(1)}</td>
      <td class="first-cost">${bestFrom.has(s.id) ? cells(bestFrom.get(s.id)) : 'not searched'}</td>`;
    body.append(tr);
  }
  table.append(body);
  if (rest.length > UNSEARCHED_SHOWN) {
    const more = document.createElement('tr');
    more.className = 'more';
    more.innerHTML = `<td colspan="${second ? 8 : 7}">and ${rest.length - UNSEARCHED_SHOWN} more subgoals the search left out (ps ≤ ${rest[UNSEARCHED_SHOWN].ps.toFixed(2)})</td>`;
    body.append(more);
  }
  const caption = document.createElement('p');
  caption.className = 'why-note';
  caption.textContent =
    'Eq. 2: trying subgoal s first costs D(s) + ps·rs + (1 − ps)·(re + the rest of the order); costs in cells.' +
    (second ? ` Highlighted: ${OTHER[planner.id]} disagrees by 0.3 or more at the same observation.` : '');
  container.append(table, caption);
}
