"""The report's tables as data: cells with means, intervals, counts and the paper's values; no formatting."""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from tfs_cli.report import paper, stats
from tfs_cli.report.cells import (
    PAPER_TRIALS,
    Column,
    Row,
    Table,
    TableCell,
    average_cell,
    mark_best,
    note_few,
    note_seeds,
    outcome_cell,
    seeded_cell,
    spread_cell,
)
from tfs_cli.trials import TrialRecord
from tfs_cli.vocabulary import (
    ABLATION_SETTINGS,
    ABLATIONS,
    NOMINAL,
    OURS,
    PERTURBED,
    SETTINGS,
    TABLE_I_METHODS,
    TABLE_III_METHODS,
    TITLES,
    UNRANKED,
    WM_CONDITIONS,
    is_expert,
    is_ours,
    is_ranked,
    is_reference,
)

RATE_ROWS = (*TABLE_I_METHODS, *ABLATIONS, *UNRANKED)  # the inference-rate table's row order


def _values(trials: list[TrialRecord], metric: str) -> np.ndarray:
    """Per-trial values of a cell. In a perturbation setting the paper counts a trial only if the
    policy recovers and completes, so its completion score is the success (0 or 1); metric
    "completion" reads the completion score there too (the companion table of `table_perturbation`)."""
    return np.array([t.score if metric == "completion" else
                     float(t.success) if metric == "success" or t.setting in PERTURBED else t.score
                     for t in trials])


def _seed_values(trials: list[TrialRecord], metric: str) -> list[np.ndarray]:
    """A cell's values per training seed, seeds in ascending order."""
    seeds = sorted({_pair(t)[0] for t in trials})
    return [_values([t for t in trials if _pair(t)[0] == seed], metric) for seed in seeds]


def _pair(trial: TrialRecord) -> tuple[int, int]:
    """What matches two methods' trials in a paired test: the training seed (0 also: none, or not recorded),
    then the bench seed."""
    return trial.train_seed or 0, trial.seed


def user_rows(trials: list[TrialRecord]) -> list[str]:
    """Methods the package does not name (`tfs bench --policy`) with records on Table I's settings, sorted."""
    return sorted({t.method for t in trials if t.setting in SETTINGS} - set(TITLES))


def unranked_rows(trials: list[TrialRecord], settings) -> list[str]:
    """The expert and reference methods with records on `settings`, in UNRANKED's order."""
    present = {t.method for t in trials if t.setting in settings}
    return [m for m in UNRANKED if m in present]


def _row(method: str, cells: dict[str, TableCell], previous: list[Row]) -> Row:
    """A table row; an expert or reference row is not ranked, and the first of them has the rule above."""
    unranked = not is_ranked(method)
    return Row(method, TITLES.get(method, method), cells, rule_above=unranked and all(r.ranked for r in previous),
               ranked=not unranked)


REFERENCE_NOTE = ("Reference rows (not ranked): Hold still sends the action that keeps the pose, Mean action the "
                  "training demos' mean action, Open-loop replay one training demo's actions whatever happens; "
                  "a column where they come near the learned methods does not measure closed-loop skill.")


def group_trials(trials: list[TrialRecord]) -> dict[tuple[str, str], list[TrialRecord]]:
    grouped: dict[tuple[str, str], list[TrialRecord]] = defaultdict(list)
    for trial in trials:
        grouped[trial.method, trial.setting].append(trial)
    return grouped


def _interval_note(metric: str) -> str:
    kind = ("Wilson" if metric == "success"
            else "Wilson for 0/1 outcomes, percentile bootstrap with 10,000 resamples otherwise")
    return (f"Cells: mean over trials with its 95% interval in brackets ({kind}); bold: best per column "
            "(ties all bold); –: no trials.")


def table_one(trials: list[TrialRecord], metric: str = "score", with_paper: bool = False) -> Table:
    """Paper Table I: the baselines, Ours and any user policies (ranked) on the five nominal and three
    perturbation settings, plus averages; the expert and reference rows below them."""
    grouped = group_trials(trials)
    what = "Success rate" if metric == "success" else "Completion score"
    columns = [Column(k, v, group="Contact-Rich Manipulation Tasks") for k, v in NOMINAL.items()]
    columns += [Column(k, v, group="In-Process Perturbation Tasks") for k, v in PERTURBED.items()]
    columns += [Column("avg_nominal", "Nominal", group="Average"), Column("avg_perturbation", "Perturbation",
                                                                          group="Average")]
    users = user_rows(trials)
    methods = [*TABLE_I_METHODS, *users, *unranked_rows(trials, SETTINGS)]
    rows = []
    for method in methods:
        values = {s: _values(grouped.get((method, s), []), metric) for s in SETTINGS}
        cells = {s: seeded_cell(_seed_values(grouped.get((method, s), []), metric)) for s in SETTINGS}
        cells["avg_nominal"] = average_cell([values[s] for s in NOMINAL])
        cells["avg_perturbation"] = average_cell([values[s] for s in PERTURBED])
        if with_paper and method in paper.TABLE_I:
            published = paper.TABLE_I[method]
            for s in SETTINGS:
                cells[s].paper = published[s] / 100
            cells["avg_nominal"].paper = round(np.mean([published[s] for s in NOMINAL]), 1) / 100
            cells["avg_perturbation"].paper = round(np.mean([published[s] for s in PERTURBED]), 1) / 100
        rows.append(_row(method, cells, rows))
    table = Table("table1", f"Table I — {what} (%) on the contact-rich and the in-process perturbation tasks",
                  columns, rows, row_header="Policy")
    mark_best(table)
    table.notes.append(_interval_note(metric))
    table.notes.append("Perturbation columns: the success rate (a trial counts only if the policy recovers and "
                       "completes, the paper's protocol); the completion score beside it is in the table below.")
    table.notes.append("Average: mean of the row's column means over the five nominal / three perturbation settings "
                       "(stratified bootstrap interval, or Wilson on the pooled trials when all are 0/1 with equal "
                       "counts; – unless every column has trials).")
    if users:
        table.notes.append(f"Policies benched with tfs bench --policy, under their names: {', '.join(users)}.")
    if any(is_expert(m) for m in methods):
        table.notes.append("Expert: the scripted demonstrators, the ceiling the task settings allow (not ranked).")
    if any(is_reference(m) for m in methods):
        table.notes.append(REFERENCE_NOTE)
    if with_paper:
        table.notes.append("(paper N): paper Table I (real xArm7, 20 trials per cell, completion score); its averages "
                           "are of its cells — 79.0% and 86.7% for Ours, as its Sec. IV-C quotes.")
    note_seeds(table)
    note_few(table)
    return table


def table_perturbation(trials: list[TrialRecord], base: Table) -> Table:
    """The perturbation columns of Table I or III (`base`) with both figures: the success rate (the paper's)
    and the completion score beside it, per setting and averaged, for the base table's rows."""
    settings = [c.key for c in base.columns if c.key in PERTURBED]
    grouped = group_trials(trials)
    columns = []
    for setting in settings:
        columns += [Column(f"{setting}:success", f"{SETTINGS[setting]} success"),
                    Column(f"{setting}:completion", f"{SETTINGS[setting]} completion")]
    columns += [Column("avg:success", "Average success"), Column("avg:completion", "Average completion")]
    rows = []
    for row in base.rows:
        cells = {}
        for metric in ("success", "completion"):
            values = {s: _values(grouped.get((row.key, s), []), metric) for s in settings}
            for s in settings:
                cells[f"{s}:{metric}"] = seeded_cell(_seed_values(grouped.get((row.key, s), []), metric))
            cells[f"avg:{metric}"] = average_cell(list(values.values()))
        rows.append(Row(row.key, row.label, cells, rule_above=row.rule_above, ranked=row.ranked))
    name = base.title.split(" — ")[0]
    table = Table(f"{base.key}_perturbation", f"{name}, perturbation settings — success rate and completion score (%)",
                  columns, rows, row_header=base.row_header)
    mark_best(table)
    table.notes.append("Success: the trial recovered and completed the task (the paper's figure for these settings, "
                       "what the base table prints); completion: the task's completion score whether or not it "
                       "finished, so a policy that recovers and runs out of time is told from one that never "
                       "recovers. Intervals as in the base table.")
    note_seeds(table)
    note_few(table)
    return table


def table_three(trials: list[TrialRecord], metric: str = "score", with_paper: bool = False) -> Table:
    """Paper Table III: the policy ablations on Wiping, Wiping-P, Swiping-P, with the mean recovery time."""
    grouped = group_trials(trials)
    what = "Success rate" if metric == "success" else "Completion score"
    columns = [Column(s, SETTINGS[s]) for s in ABLATION_SETTINGS]
    columns.append(Column("recovery", "Recovery (s)", unit="s", scale=1.0, digits=2, better="low", show_n=True))
    perturbed = [s for s in ABLATION_SETTINGS if s in PERTURBED]
    references = [m for m in unranked_rows(trials, ABLATION_SETTINGS) if is_reference(m)]
    rows = []
    for method in [*TABLE_III_METHODS, *references]:
        cells = {s: seeded_cell(_seed_values(grouped.get((method, s), []), metric)) for s in ABLATION_SETTINGS}
        recovered = np.array([t.recovery_time for s in perturbed for t in grouped.get((method, s), [])
                              if t.recovery_time is not None])
        cells["recovery"] = outcome_cell(recovered, flag_few=False)
        if with_paper and method in paper.TABLE_III:
            for s in ABLATION_SETTINGS:
                cells[s].paper = paper.TABLE_III[method][s] / 100
            cells["recovery"].paper = paper.RECOVERY_S.get(method)
        rows.append(_row(method, cells, rows))
    table = Table("table3", f"Table III — Policy ablation: {what.lower()} (%) and mean recovery time", columns, rows)
    mark_best(table)
    table.notes.append(_interval_note(metric))
    table.notes.append("Recovery (s): mean recovery_time over the Wiping-P and Swiping-P trials that recovered "
                       "(n = recovered trials; trials that never recovered are not in it).")
    if references:
        table.notes.append(REFERENCE_NOTE)
    if with_paper:
        table.notes.append("(paper N): paper Table III; recovery times from its Sec. IV-D text (2.56 s with the "
                           "adaptive gate, 4.06 s without).")
    note_seeds(table)
    note_few(table)
    return table


def table_two(evals: dict[str, list[dict]], with_paper: bool = False) -> Table:
    """Paper Table II: world-model conditioning, mean ± std over training seeds of each latent metric."""
    columns = [Column("mse", "MSE↓", "", 1.0, 4, better="low"), Column("cosine", "Cos↑", "", 1.0, 4),
               Column("kl_sym", "KL_sym↓", "", 1.0, 4, better="low"), Column("skill", "Skill↑", "", 1.0, 3)]
    rows = []
    for condition, label in WM_CONDITIONS.items():
        runs = evals.get(condition, [])
        cells = {}
        for column in columns:
            values = np.array([r[column.key] for r in runs if isinstance(r.get(column.key), int | float)], float)
            cells[column.key] = spread_cell(values)
            if with_paper:
                cells[column.key].paper = paper.TABLE_II[condition].get(column.key)
        rows.append(Row(condition, label, cells))
    table = Table("table2", "Table II — World-model conditioning: forecast quality on held-out episodes",
                  columns, rows, row_header="Condition")
    mark_best(table)
    table.notes.append("Cells: mean ± std over training seeds (no ± for one seed); skill = 1 − MSE / MSE of copying "
                       "the present latent (not in the paper); bold: best per column; –: no evaluation.")
    horizons = sorted({r.get("frames_ahead") for runs in evals.values() for r in runs} - {None})
    if horizons:
        table.notes.append("Frames ahead: " + ", ".join(map(str, horizons)) + ".")
    if with_paper:
        table.notes.append("(paper N): paper Table II (real-robot data, its own latent space and horizon).")
    return table


def _by_seed(runs: list[dict]) -> dict[int, dict]:
    return {int(r["train_seed"]): r for r in runs if isinstance(r.get("train_seed"), int)}


def _leads(run: dict) -> dict[tuple[str, int, int], float]:
    """(task, episode, transition) → the anticipation lead (ms) of one run's Fig. 5a record, measured ones only."""
    tasks = (run.get("fig5a") or {}).get("all_episodes", {})
    return {(task, e["episode"], k): lead for task, summary in tasks.items() for e in summary.get("leads_ms", [])
            for k, lead in enumerate(e["leads_ms"]) if lead is not None}


def _bootstrap_cell(values: np.ndarray, paired: bool = False) -> TableCell:
    """Mean with its bootstrap 95% interval; `paired` (values are differences): with the sign-flip p-value."""
    if values.size == 0:
        return TableCell()
    lo, hi = stats.bootstrap(values)
    return TableCell(float(values.mean()), lo, hi, int(values.size), "bootstrap",
                     p=stats.sign_flip_p(values) if paired else None, p_exact=stats.sign_flip_exact(values))


def table_two_paired(evals: dict[str, list[dict]]) -> Table | None:
    """Claims (a) and (b) on Table II's runs: each condition's anticipation lead (Fig. 5a over every held-out
    Locking and Wiping transition) and, against the wrench model of the same training seed, the difference in
    forecast MSE window by window and in lead transition by transition. None when no run records them."""
    wrench = _by_seed(evals.get("wrench", []))
    columns = [Column("lead", "Lead (ms)", unit="ms", scale=1.0, digits=0, better="", show_n=True),
               Column("d_lead", "Lead, wrench − this (ms)", unit="ms", scale=1.0, digits=0, better="",
                      signed=True, show_n=True),
               Column("d_mse", "MSE, wrench − this", unit="", scale=1.0, digits=4, better="", signed=True,
                      show_n=True)]
    rows = []
    for condition, label in WM_CONDITIONS.items():
        runs = _by_seed(evals.get(condition, []))
        leads = np.array([v for r in runs.values() for v in _leads(r).values()])
        cells = {"lead": _bootstrap_cell(leads), "d_lead": TableCell(), "d_mse": TableCell()}
        seeds = sorted(runs.keys() & wrench.keys()) if condition != "wrench" else []
        if seeds:
            ours = [_leads(wrench[s]) for s in seeds]
            theirs = [_leads(runs[s]) for s in seeds]
            lead_differences = [o[k] - t[k] for o, t in zip(ours, theirs, strict=True) for k in sorted(o.keys() & t.keys())]
            cells["d_lead"] = _bootstrap_cell(np.array(lead_differences), paired=True)
            windows = [(np.asarray(wrench[s].get("window_mse", [])), np.asarray(runs[s].get("window_mse", [])))
                       for s in seeds]
            if all(a.size and a.shape == b.shape for a, b in windows):
                cells["d_mse"] = _bootstrap_cell(np.mean([a - b for a, b in windows], axis=0), paired=True)
        rows.append(Row(condition, label, cells))
    if not any(c.mean is not None for r in rows for c in r.cells.values()):
        return None
    table = Table("table2_paired", "Table II, paired — anticipation lead and forecast error against the wrench "
                  "model of the same seed", columns, rows, row_header="Condition")
    offsets = sorted({r["fig5a"]["perfect_forecast_lead_ms"] for runs in evals.values() for r in runs
                      if r.get("fig5a")})
    table.notes.append("Lead: how much earlier the forecast's PC 1 crosses half its change at a contact-stage "
                       "transition than the current latent's does (Fig. 5a), over every measured transition of "
                       "every seed; a perfect forecast leads by "
                       + (", ".join(f"{v:.0f}" for v in offsets) if offsets else "Δ frames") + " ms.")
    table.notes.append("Differences pair each run with the wrench run of its training seed: the lead transition "
                       "by transition, the MSE on the same held-out windows (averaged over the matched seeds); "
                       "[bootstrap 95% interval], p: two-sided sign-flip test (p=: exact, p≈: Monte Carlo); n = transitions or windows. "
                       "A negative MSE difference: the wrench model forecasts better.")
    return table


def _latency_mean(trials: list[TrialRecord], field_name: str, key: str) -> float | None:
    """Mean of a per-trial latency statistic, weighted by episode frames when every trial has them."""
    pairs = [(stats_ms[key], t.episode_frames) for t in trials
             if (stats_ms := getattr(t, field_name) or {}).get(key) is not None]
    if not pairs:
        return None
    values = np.array([v for v, _ in pairs])
    weights = None if any(w is None for _, w in pairs) else np.array([w for _, w in pairs], float)
    return float(np.average(values, weights=weights))


def _hz(ms: float | None) -> float | None:
    return 1000.0 / ms if ms else None


def table_rates(trials: list[TrialRecord], with_paper: bool = False) -> Table | None:
    """Inference rates per method from the latency fields; None when no record has them."""
    grouped: dict[str, list[TrialRecord]] = defaultdict(list)
    for trial in trials:
        if trial.latency_ms or trial.replan_latency_ms:
            grouped[trial.method].append(trial)
    if not grouped:
        return None
    uses_mean = all((t.latency_ms or {}).get("mean") is not None for ts in grouped.values() for t in ts)
    step_key = "mean" if uses_mean else "p50"
    ms = {"unit": "ms", "scale": 1.0, "digits": 2, "better": ""}
    columns = [Column("step_ms", f"Step latency {step_key} (ms)", **ms),
               Column("control_hz", "Control rate (Hz)", unit="Hz", scale=1.0, digits=1, better=""),
               Column("replan_p50", "Re-plan p50 (ms)", **ms), Column("replan_p99", "Re-plan p99 (ms)", **ms),
               Column("replan_hz", "Re-plan rate (Hz)", unit="Hz", scale=1.0, digits=1, better="")]
    order = [m for m in RATE_ROWS if m in grouped] + sorted(set(grouped) - set(RATE_ROWS))
    rows = []
    for method in order:
        ts = grouped[method]
        step = _latency_mean(ts, "latency_ms", step_key)
        p50, p99 = (_latency_mean(ts, "replan_latency_ms", k) for k in ("p50", "p99"))
        values = {"step_ms": step, "control_hz": _hz(step), "replan_p50": p50, "replan_p99": p99,
                  "replan_hz": _hz(p50)}
        cells = {k: TableCell(v, n=len(ts)) if v is not None else TableCell() for k, v in values.items()}
        if with_paper:
            cells["replan_hz"].paper = paper.INFERENCE_HZ.get(method)
        rows.append(Row(method, TITLES.get(method, method), cells))
    table = Table("rates", "Inference rates per method (this machine)", columns, rows)
    table.notes.append(f"Control rate = 1000 / {step_key} per-step latency; re-plan rate = 1000 / re-plan p50; "
                       "latencies: per-trial statistics averaged over trials (weighted by episode frames).")
    if not uses_mean:
        table.notes.append("The records carry no mean step latency, so the step p50 stands in for it.")
    if with_paper:
        table.notes.append("(paper N): the paper's 20 Hz inference (Sec. I) on an RTX 4090D GPU.")
    return table


def table_paired(trials: list[TrialRecord], base: Table, metric: str = "score") -> Table:
    """Ours minus each other method of `base`, per setting, over trials matched by seed, with sign-flip p-values."""
    grouped = group_trials(trials)
    settings = [c for c in base.columns if c.key in SETTINGS]
    averages = {c.key: [s for s in (NOMINAL if c.key == "avg_nominal" else PERTURBED) if s in {x.key for x in settings}]
                for c in base.columns if c.key in ("avg_nominal", "avg_perturbation")}
    columns = [Column(c.key, c.label, unit="pp", group=c.group, better="", signed=True) for c in base.columns
               if c.key in SETTINGS or c.key in averages]
    recovery = any(c.key == "recovery" for c in base.columns)
    if recovery:
        columns.append(Column("recovery", "Recovery (s)", unit="s", scale=1.0, digits=2, better="", signed=True,
                              show_n=True))
    rows = []
    for row in base.rows:
        if is_ours(row.key):
            continue
        differences = {}
        for column in settings:
            ours = {_pair(t): t for t in grouped.get((OURS, column.key), [])}
            theirs = {_pair(t): t for t in grouped.get((row.key, column.key), [])}
            seeds = sorted(ours.keys() & theirs.keys())
            differences[column.key] = (_values([ours[s] for s in seeds], metric)
                                       - _values([theirs[s] for s in seeds], metric))
        cells = {key: _difference_cell(d) for key, d in differences.items()}
        for key, group in averages.items():     # every pair of the group's settings, when each setting has pairs
            filled = all(differences[s].size for s in group)
            cells[key] = _difference_cell(np.concatenate([differences[s] for s in group]) if filled else np.array([]))
        if recovery:                            # seconds, over the perturbed trials both recovered in
            cells["recovery"] = _difference_cell(_recovery_differences(grouped, row.key, settings), flag_few=False)
        rows.append(Row(row.key, row.label, cells, rule_above=row.rule_above, ranked=row.ranked))
    name = base.title.split(" — ")[0]
    table = Table(f"paired_{base.key}", f"{name}, paired — Ours minus each method (percentage points)", columns, rows)
    table.notes.append("Trials matched by training seed and bench seed; p: two-sided sign-flip permutation test of the mean difference "
                       f"(p=: exact, every sign pattern, up to {stats.EXACT_MAX} non-zero differences; p≈: Monte "
                       f"Carlo of {stats.MONTE_CARLO:,} random patterns above that, standard error at most "
                       f"{stats.MONTE_CARLO_ERROR:.4f}); no correction for the number of comparisons.")
    if averages:
        table.notes.append("Nominal, Perturbation: the pairs of all the group's settings together (– unless each "
                           "has pairs); with equal counts their mean is the difference of the two averages.")
    if recovery:
        table.notes.append("Recovery (s): Ours' recovery time minus the row's, over the perturbed trials of one seed "
                           "in which both recovered (n = such pairs); negative: Ours recovers sooner.")
    note_few(table)
    return table


def _difference_cell(d: np.ndarray, flag_few: bool = True) -> TableCell:
    """Mean of paired differences with the sign-flip p-value; empty without pairs."""
    if d.size == 0:
        return TableCell()
    return TableCell(float(d.mean()), n=int(d.size), p=stats.sign_flip_p(d), p_exact=stats.sign_flip_exact(d),
                     few=flag_few and d.size < PAPER_TRIALS)


def _recovery_differences(grouped: dict, method: str, settings: list[Column]) -> np.ndarray:
    """Ours' recovery time minus `method`'s (s) on the perturbed settings' seeds where both recovered."""
    differences = []
    for column in [c for c in settings if c.key in PERTURBED]:
        ours = {_pair(t): t.recovery_time for t in grouped.get((OURS, column.key), []) if t.recovery_time is not None}
        theirs = {_pair(t): t.recovery_time for t in grouped.get((method, column.key), [])
                  if t.recovery_time is not None}
        differences += [ours[seed] - theirs[seed] for seed in sorted(ours.keys() & theirs.keys())]
    return np.array(differences)


def unknown_names(trials: list[TrialRecord]) -> list[str]:
    """Warnings for records whose setting no table knows (a user policy's method is a Table I row)."""
    settings = sorted({t.setting for t in trials} - set(SETTINGS))
    return [f"settings no table shows: {', '.join(settings)}"] if settings else []


def table_failures(trials: list[TrialRecord]) -> Table:
    """How the trials ended: per method and setting (table order), the % of its trials in each failure class
    present (tfs_cli.trials.failure_class; `tfs report --failures`)."""
    from tfs_cli.trials import FAILURE_CLASSES

    grouped = group_trials(trials)
    present = [c for c in FAILURE_CLASSES if any(t.failure_class == c for t in trials)]
    columns = [Column(c, c.replace("_", " "), digits=0, better="") for c in present] + [
        Column("n", "trials", unit="", scale=1.0, digits=0, better="")]
    order = {name: i for i, name in enumerate(SETTINGS)}
    rows = []
    for (method, setting), ts in sorted(grouped.items(), key=lambda kv: (kv[0][0], order.get(kv[0][1], 99))):
        cells = {c: TableCell(sum(t.failure_class == c for t in ts) / len(ts), n=len(ts)) for c in present}
        cells["n"] = TableCell(float(len(ts)))
        rows.append(Row(f"{method}/{setting}", f"{TITLES.get(method, method)} · {SETTINGS.get(setting, setting)}",
                        cells))
    table = Table("failures", "How the trials ended (% of trials per failure class)", columns, rows,
                  row_header="Method · setting")
    table.notes.append("Classes: docs/benchmark.md#failure-classes. Records without a timeline are classed as far "
                       "as their fields allow (timeout: not classed further).")
    return table
