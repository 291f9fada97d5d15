"""`tfs report`: statistics, table layout, formats, paper numbers and bad input, on synthetic trial records."""

from __future__ import annotations

import csv
import io
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tests.helpers import run
from tfs_cli.report import paper, stats
from tfs_cli.report.records import load_records
from tfs_cli.report.render import CSV_FIELDS
from tfs_cli.report.tables import table_one, table_paired

TEX = Path(__file__).parent / "paper_tables.tex"   # the paper's tables, cut verbatim
TABLE_I_ORDER = ["DP", "DP+Tactile+Force", "KineDex", "FoAR", "RDP", "Ours", "*Expert (scripted ceiling)*"]
TABLE_I_COLUMNS = ["Policy", "Wiping", "Swiping", "Adjustment", "Locking", "Insertion", "Wiping-P", "Swiping-P",
                   "Adjustment-P", "Nominal", "Perturbation"]


def record(method: str, setting: str, trial: int, score: float, **extra) -> dict:
    return {"method": method, "setting": setting, "task": setting.removesuffix("_p"), "trial": trial,
            "seed": 100000 + trial, "score": score, "success": score == 1.0, "stage": 1, "perturbation_time": None,
            "recovery_time": None, "episode_frames": 450, "sim_seconds": 15.0, "wall_seconds": 3.0,
            "latency_ms": {"p50": 2.0, "p90": 3.0, "p99": 4.0, "max": 5.0},
            "replan_latency_ms": {"p50": 40.0, "p99": 50.0}, "failure": "", "checkpoint": None,
            "tfs_version": "0.1.0", **extra}


def paper_records() -> list[dict]:
    """Binary outcomes reproducing paper Table I (k = % / 5 successes of 20), KineDex Wiping with 10 trials,
    no FoAR Insertion, and an expert that always succeeds."""
    records = []
    for method, cells in {**paper.TABLE_I, "expert": dict.fromkeys(paper.TABLE_I["dp"], 100)}.items():
        for setting, percent in cells.items():
            if (method, setting) == ("foar", "insertion"):
                continue
            n = 10 if (method, setting) == ("kinedex", "wiping") else 20
            k = round(percent / 100 * n)
            records += [record(method, setting, i, 1.0 if i < k else 0.0) for i in range(n)]
    return records


def write_results(folder: Path, records: list[dict], tail: str = "") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "trials.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records) + tail)
    return folder


def markdown_table(text: str, title_start: str) -> list[list[str]]:
    """The rows (header first) of the markdown table under the heading starting with `title_start`."""
    block = text.split(f"### {title_start}", 1)[1].split("\n\n", 2)[1]
    rows = [line.strip("|").split(" | ") for line in block.splitlines() if line.startswith("| ")]
    return [[cell.strip() for cell in row] for row in rows]


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> Path:
    return write_results(tmp_path_factory.mktemp("results") / "run", paper_records())


def test_wilson_known_values():
    assert stats.wilson(15, 20) == pytest.approx((0.5313, 0.8881), abs=5e-4)
    assert stats.wilson(0, 10)[0] == 0.0 and stats.wilson(10, 10)[1] == 1.0
    assert stats.wilson(20, 20) == pytest.approx((0.8389, 1.0), abs=5e-4)


def test_bootstrap_contains_the_mean_and_shrinks_with_n():
    rng = np.random.default_rng(0)
    small, large = rng.uniform(0, 1, 10), rng.uniform(0, 1, 400)
    (lo_s, hi_s), (lo_l, hi_l) = stats.bootstrap(small), stats.bootstrap(large)
    assert lo_s < small.mean() < hi_s and lo_l < large.mean() < hi_l
    assert hi_l - lo_l < 0.5 * (hi_s - lo_s)
    assert stats.bootstrap(small) == (lo_s, hi_s)            # fixed seed: reproducible


def test_sign_flip_test():
    rng = np.random.default_rng(1)
    assert stats.sign_flip_p(np.zeros(20)) == 1.0                       # identical methods
    assert stats.sign_flip_p(0.3 + 0.05 * rng.standard_normal(20)) == pytest.approx(2 / 2 ** 20)   # exact
    assert stats.sign_flip_p(np.ones(10)) == pytest.approx(2 / 2 ** 10)    # exact enumeration
    assert stats.sign_flip_p(rng.standard_normal(30)) > 0.05
    assert stats.sign_flip_p(0.3 + 0.05 * rng.standard_normal(30)) < 0.001   # Monte Carlo: its floor is 1/20001


def test_the_exact_sign_flip_counts_every_pattern_and_ignores_zero_pairs():
    """Up to 25 non-zero pairs the p-value is the exact share of sign patterns (here checked against all 2^14
    enumerated directly, on scores in steps of 0.025, so many patterns tie the observed sum); zero differences
    (a trial both methods scored the same) change nothing; above 25 the Monte Carlo estimate lies within a few of
    its standard errors of the exact value."""
    rng = np.random.default_rng(3)
    d = rng.integers(-8, 12, 14) * 0.025
    d[d == 0] = 0.05
    sums = (1.0 - 2.0 * ((np.arange(2 ** 14)[:, None] >> np.arange(14)) & 1)) @ d
    brute = np.mean(np.abs(sums) >= abs(d.sum()) - 1e-9)
    assert stats.sign_flip_p(d) == pytest.approx(brute, abs=1e-12)
    assert stats.sign_flip_p(np.r_[d, np.zeros(6)]) == stats.sign_flip_p(d)
    wide = rng.integers(-6, 9, 26) * 0.025
    wide[wide == 0] = 0.025
    exact = stats._exact_tail(wide, abs(wide.sum()) - 1e-9)
    assert abs(stats.sign_flip_p(wide) - exact) < 4 * stats.MONTE_CARLO_ERROR


def test_sign_test_is_the_exact_binomial_tail_ignoring_ties():
    assert stats.sign_test_p(np.zeros(20)) == 1.0                        # all ties: no evidence
    assert stats.sign_test_p(np.r_[np.ones(9), -1.0, np.zeros(5)]) == pytest.approx(2 * 11 / 2 ** 10)
    assert stats.sign_test_p(-np.ones(6)) == pytest.approx(2 / 2 ** 6)   # two-sided: the sign does not matter
    assert stats.sign_test_p([0.5, -0.1]) == 1.0                         # magnitudes do not count


def test_paper_numbers_match_the_tex_and_the_quoted_averages():
    ours = paper.TABLE_I["tacforesight"]
    nominal = np.mean([ours[s] for s in ("wiping", "swiping", "adjustment", "locking", "insertion")])
    perturbed = np.mean([ours[s] for s in ("wiping_p", "swiping_p", "adjustment_p")])
    assert (round(nominal, 1), round(perturbed, 1)) == tuple(paper.TABLE_I_AVERAGES["tacforesight"].values())
    tex = TEX.read_text()

    def body(label: str) -> list[list[float]]:
        table = tex.split(rf"\label{{{label}}}", 1)[1].split(r"\bottomrule", 1)[0].split(r"\midrule", 1)[1]
        lines = [line for line in re.split(r"\\\\", table) if not line.strip().startswith("%")]
        return [[float(x) for x in re.findall(r"(\d+(?:\.\d+)?)(?:\\%|(?=\}? *(?:&|$)))", line)]
                for line in lines if line.strip()]

    assert body("tab:task_performance") == [list(map(float, paper.TABLE_I[m].values())) for m in paper.TABLE_I]
    assert body("tab:policy_ablation") == [list(map(float, paper.TABLE_III[m].values())) for m in paper.TABLE_III]
    assert body("tab:condition_ablation") == [list(paper.TABLE_II[c].values()) for c in paper.TABLE_II]
    assert "from 2.56~s to 4.06~s" in tex and "20~Hz" in tex


def test_table_one_layout_bold_and_averages(capsys, results):
    code, out, err = run(capsys, "report", str(results))
    assert code == 0, err
    rows = markdown_table(out, "Table I")
    assert rows[0] == TABLE_I_COLUMNS
    assert [r[0] for r in rows[1:]] == TABLE_I_ORDER
    ours, dp, kinedex, foar, expert = rows[6], rows[1], rows[3], rows[4], rows[7]
    assert ours[1].startswith("**100.0** [84, 100]")                   # Wilson 20/20
    assert all(cell.startswith("**") for cell in ours[1:])              # Ours best everywhere (as in the paper)
    assert not any("**" in cell for row in rows[1:6] for cell in row)
    assert not any("**" in cell for cell in expert)                      # the ceiling row is not ranked
    assert (ours[9], ours[10]) == ("**79.0** [70, 86]", "**86.7** [76, 93]")   # Wilson on 79/100, 52/60
    assert dp[9].startswith("32.0 [") and dp[10].startswith("0.0 [")
    assert foar[5] == "–" and foar[9] == "–" and foar[10].startswith("18.3 [")
    assert kinedex[1].startswith("30.0† [")
    assert "† fewer than 20 trials — n=10: KineDex Wiping." in out
    assert "Expert: the scripted demonstrators" in out


def test_the_perturbation_columns_give_the_success_and_the_completion_score(capsys, tmp_path):
    """Table I prints the success rate in a perturbation column (the paper's figure); the table after it gives the
    completion score beside it, so a policy that recovers and runs out of time (60% done) is told from one that
    never recovers (0%) though both succeed as often; Table III has its companion too."""
    records = [record("tacforesight", "wiping_p", i, 1.0 if i < 5 else 0.6) for i in range(20)]
    records += [record("dp", "wiping_p", i, 1.0 if i < 5 else 0.0) for i in range(20)]
    records += [record("parallel_fusion", "wiping_p", i, 0.3) for i in range(20)]
    code, out, err = run(capsys, "report", str(write_results(tmp_path / "r", records)))
    assert code == 0, err

    def rows(title: str) -> dict[str, list[str]]:
        table = markdown_table(out, title)
        return {row[0]: [cell.replace("**", "") for cell in row] for row in [table[0], *table[1:]]}

    main = rows("Table I —")
    assert main["Ours"][6].startswith("25.0 [") and main["DP"][6].startswith("25.0 [")
    both = rows("Table I, perturbation settings")
    assert both["Policy"][1:3] == ["Wiping-P success", "Wiping-P completion"]
    assert both["Ours"][1].startswith("25.0 [") and both["Ours"][2].startswith("70.0 [")   # 5 × 1 + 15 × 0.6
    assert both["DP"][1].startswith("25.0 [") and both["DP"][2].startswith("25.0 [")
    ablation = rows("Table III, perturbation settings")
    assert ablation["Parallel fusion"][1].startswith("0.0 [") and ablation["Parallel fusion"][2].startswith("30.0 [")


def test_paper_flag_puts_the_published_numbers_beside_ours(capsys, results):
    code, out, _ = run(capsys, "report", str(results), "--paper")
    assert code == 0
    rows = markdown_table(out, "Table I")
    assert rows[5][6] == "35.0 [18, 57] (paper 35)"                    # RDP Wiping-P: 7/20 and the paper's 35%
    assert rows[6][9].endswith("(paper 79)") and rows[6][10].endswith("(paper 86.7)")
    assert "paper Table I" in out


def test_merging_replaces_instead_of_double_counting(tmp_path):
    first = write_results(tmp_path / "a", [record("dp", "wiping", i, 0.0) for i in range(20)])
    second = write_results(tmp_path / "b", [record("dp", "wiping", i, 1.0) for i in range(20)])
    merged = load_records([first, second])
    assert len(merged.trials) == 20 and all(t.score == 1.0 for t in merged.trials)
    assert any("20 records replaced" in w for w in merged.warnings)


def test_paired_table_on_identical_and_better_methods(tmp_path):
    rng = np.random.default_rng(2)
    scores = rng.uniform(0.2, 0.6, 20)
    records = [record("tacforesight", "wiping", i, float(s) + 0.3) for i, s in enumerate(scores)]
    records += [record("dp", "wiping", i, float(s)) for i, s in enumerate(scores)]
    records += [record("rdp", "wiping", i, float(s) + 0.3) for i, s in enumerate(scores)]
    trials = load_records([write_results(tmp_path / "r", records)]).trials
    paired = table_paired(trials, table_one(trials))
    cells = {row.key: row.cells["wiping"] for row in paired.rows}
    assert cells["rdp"].p == pytest.approx(1.0) and cells["rdp"].mean == pytest.approx(0.0)
    assert cells["dp"].p < 0.001 and cells["dp"].mean == pytest.approx(0.3) and cells["dp"].n == 20
    assert cells["foar"].mean is None


def test_a_cell_of_several_training_seeds_is_their_mean_with_its_spread_and_pairs_within_a_seed(tmp_path, capsys):
    rng = np.random.default_rng(3)
    base = rng.uniform(0.2, 0.6, 20)
    records = []
    for seed, shift in enumerate((0.0, 0.2, 0.4)):      # Ours' seeds differ; dp's seed k is Ours' seed k less 0.1
        records += [record("tacforesight", "wiping", i, float(b) + shift, train_seed=seed) for i, b in enumerate(base)]
        records += [record("dp", "wiping", i, float(b) + shift - 0.1, train_seed=seed) for i, b in enumerate(base)]
    records += [record("rdp", "wiping", i, float(b)) for i, b in enumerate(base)]              # one seed, no field
    trials = load_records([write_results(tmp_path / "r", records)]).trials
    assert len(trials) == 140                            # seeds are not merged away as replacements
    table = table_one(trials)
    ours = next(r for r in table.rows if r.key == "tacforesight").cells["wiping"]
    assert ours.mean == pytest.approx(base.mean() + 0.2) and ours.seeds == 3 and ours.seed_sd == pytest.approx(0.2)
    assert ours.lo < ours.mean < ours.hi and ours.hi - ours.lo < 0.2      # trial noise only: the seeds are strata
    rdp = next(r for r in table.rows if r.key == "rdp").cells["wiping"]
    assert rdp.seeds == 1 and rdp.seed_sd is None
    paired = {row.key: row.cells["wiping"] for row in table_paired(trials, table).rows}
    assert paired["dp"].n == 60 and paired["dp"].mean == pytest.approx(0.1) and paired["dp"].p < 0.001
    assert paired["rdp"].n == 20 and paired["rdp"].mean == pytest.approx(0.0)        # seed 0 with seed 0 only
    code, out, _ = run(capsys, "report", str(tmp_path / "r"))
    assert code == 0 and "±20.0 (3 seeds)" in out and "the training-seed spread" in out


def test_tables_two_and_three(capsys, tmp_path):
    runs = {c: [{"condition": c, "mse": m, "cosine": 0.99, "kl_sym": 0.01, "skill": 0.1, "frames_ahead": 8}
                for m in (0.01 * (i + 1), 0.01 * (i + 1) + 0.002)] for i, c in enumerate(("none", "rgb", "state"))}
    (tmp_path / "results.json").write_text(json.dumps({"rows": runs}))
    (tmp_path / "wrench.json").write_text(json.dumps({"condition": "wrench", "mse": 0.005, "cosine": 0.995,
                                                      "kl_sym": 0.004}))
    records = [record("tacforesight", "wiping_p", i, 1.0, recovery_time=2.0 + 0.1 * (i % 2)) for i in range(20)]
    records += [record("no_adaptive_gate", "swiping_p", i, 0.5, recovery_time=4.0) for i in range(5)]
    folder = write_results(tmp_path / "r", records)
    code, out, err = run(capsys, "report", str(folder), "--wm-eval", str(tmp_path / "results.json"),
                         "--wm-eval", str(tmp_path / "wrench.json"), "--paper")
    assert code == 0, err
    two = markdown_table(out, "Table II")
    assert [r[0] for r in two] == ["Condition", "w/o Condition", "RGB Image", "Robot State", "Wrist Wrench"]
    assert two[1][1] == "0.0110 ± 0.0014 (paper 0.027)"
    assert two[4][1] == "**0.0050** (paper 0.017)" and two[4][4] == "–"
    three = markdown_table(out, "Table III")
    assert [r[0] for r in three[1:]] == ["Parallel fusion", "w/o force condition", "w/o predicted tactile",
                                         "w/o cross-attention", "w/o adaptive gate", "Ours"]
    assert three[6][4].startswith("**2.05** [2.0") and three[6][4].endswith("(n=20) (paper 2.56)")
    assert three[5][4].startswith("4.00 [4.00, 4.00] (n=5) (paper 4.06)")
    assert three[5][3].startswith("**0.0**†")        # a perturbation trial counts only when it succeeds
    assert "Table I —" in out                                           # Ours' records also fill Table I
    rates = markdown_table(out, "Inference rates")
    assert rates[1][:3] == ["Ours", "2.00", "500.0"] and rates[1][-1] == "25.0 (paper 20)"


def test_latex_uses_booktabs_and_compiles(capsys, results, tmp_path):
    code, out, _ = run(capsys, "report", str(results), "--format", "latex", "--paired")
    assert code == 0
    for rule in (r"\toprule", r"\midrule", r"\bottomrule", r"\cmidrule(lr){2-6}"):
        assert rule in out
    assert out.count("{") == out.count("}") and r"\textbf{100.0}" in out
    if shutil.which("pdflatex") is None:
        pytest.skip("pdflatex is not installed")
    doc = tmp_path / "report.tex"
    doc.write_text("\\documentclass{article}\\usepackage{booktabs}\\usepackage[margin=1cm,landscape]{geometry}"
                   f"\\begin{{document}}\n{out}\n\\end{{document}}\n")
    done = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", doc.name], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stdout[-2000:]


def test_html_is_one_self_contained_file_with_the_chart(capsys, results, tmp_path):
    page, figures = tmp_path / "report.html", tmp_path / "figures"
    code, _, err = run(capsys, "report", str(results), "--out", str(page), "--figures", str(figures))
    assert code == 0, err
    text = page.read_text()
    assert text.startswith("<!doctype html>") and "<style>" in text
    assert "data:image/png;base64," in text
    assert not re.search(r"https?://|<link|<script|src=\"(?!data:)", text)
    assert (figures / "table1.png").read_bytes()[:4] == b"\x89PNG"
    assert (figures / "table1.pdf").read_bytes()[:4] == b"%PDF"


def test_csv_columns(capsys, results):
    code, out, _ = run(capsys, "report", str(results), "--format", "csv")
    assert code == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    assert tuple(rows[0]) == CSV_FIELDS
    cells = {(r["table"], r["method"], r["setting"]): r for r in rows}
    ours = cells["table1", "tacforesight", "wiping"]
    assert (float(ours["mean"]), ours["n"], ours["interval"], ours["unit"]) == (100.0, "20", "wilson", "%")
    assert float(ours["lo"]) == pytest.approx(83.89, abs=0.01) and float(ours["hi"]) == 100.0
    assert cells["table1", "foar", "insertion"]["mean"] == "" and cells["table1", "foar", "insertion"]["n"] == "0"
    assert float(cells["table1", "tacforesight", "avg_nominal"]["mean"]) == pytest.approx(79.0)


def test_torn_last_line_is_skipped_with_a_warning(capsys, tmp_path):
    folder = write_results(tmp_path / "r", [record("dp", "wiping", i, 0.5) for i in range(3)],
                           tail='{"method": "dp", "setting": "wip')
    code, out, err = run(capsys, "report", str(folder))
    assert code == 0
    assert "torn last line" in err and "line 4" in err
    assert markdown_table(out, "Table I")[1][1] == "**50.0**† [50, 50]"


@pytest.mark.parametrize(("make", "needle"), [
    (lambda p: p / "missing", "does not exist"),
    (lambda p: p.mkdir() or p, "holds no trials.jsonl"),
    (lambda p: write_results(p, [record("dp", "wiping", 0, 0.5)], tail="oops\n" + json.dumps(record("dp", "wiping",
                                                                                                 1, 0.5)) + "\n"),
     "trials.jsonl line 2: not JSON"),
    (lambda p: write_results(p, [record("dp", "wiping", 0, 1.5)]), "'score' must lie in [0, 1]"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, make, needle):
    path = make(tmp_path / "r")
    code, out, err = run(capsys, "report", str(path))
    assert code == 2
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("error:") and needle in err and str(path) in err
    assert "Traceback" not in err + out


@pytest.mark.parametrize(("argv", "needle"), [
    ([], "results/latest does not exist"),
    (["r", "--format", "pdf"], "--format pdf is not one of markdown, latex, csv, html"),
    (["eval.json"], "pass world-model evaluations with --wm-eval eval.json"),
])
def test_default_folder_and_bad_options(capsys, tmp_path, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)
    write_results(tmp_path / "r", [record("dp", "wiping", 0, 0.5)])
    (tmp_path / "eval.json").write_text("{}")
    code, _, err = run(capsys, "report", *argv)
    assert code == 2 and len(err.strip().splitlines()) == 1 and needle in err


def _wm_run(root, name, condition, seed, window_mse, leads):
    """A run folder as the pipeline's evaluation leaves it: eval.json and Fig. 5a's record beside it."""
    folder = root / "runs" / "wm" / name
    (folder / "figures").mkdir(parents=True)
    (folder / "eval.json").write_text(json.dumps({
        "condition": condition, "train_seed": seed, "split": "valid", "mse": float(np.mean(window_mse)),
        "cosine": 0.9, "kl_sym": 0.01, "skill": 0.2, "frames_ahead": 8, "window_mse": list(window_mse)}))
    (folder / "figures" / "fig5a.json").write_text(json.dumps({
        "perfect_forecast_lead_ms": 266.7,
        "all_episodes": {"locking": {"leads_ms": [{"episode": e, "leads_ms": list(ls)} for e, ls in leads.items()]}}}))
    return folder / "eval.json"


def test_table_two_paired_tests_the_wrench_model_against_each_condition_of_its_seed(tmp_path, capsys, monkeypatch):
    """Claims (a) and (b): the lead per condition and, seed by seed, wrench minus each other condition."""
    monkeypatch.chdir(tmp_path)
    rng = np.random.default_rng(0)
    base = rng.uniform(0.01, 0.03, 256)
    evals = []
    for seed in (0, 1):
        evals.append(_wm_run(tmp_path, f"w{seed}", "wrench", seed, base - 0.002 + rng.normal(0, 1e-4, 256),
                             {3: [200.0, 100.0], 7: [None, 150.0]}))
        evals.append(_wm_run(tmp_path, f"n{seed}", "none", seed, base + rng.normal(0, 1e-4, 256),
                             {3: [100.0, 100.0], 7: [50.0, None]}))
    evals.append(_wm_run(tmp_path, "r0", "rgb", 0, base - 0.002, {3: [200.0, 100.0], 7: [None, 150.0]}))
    args = [arg for path in evals for arg in ("--wm-eval", str(path))]
    code, out, err = run(capsys, "report", *args, "--paired")
    assert code == 0, err
    paired = out[out.index("Table II, paired"):]
    rows = {line.split("|")[1].strip(): [c.strip() for c in line.split("|")[2:-1]]
            for line in paired.splitlines() if line.startswith("| ") and not line.startswith("| Condition")}
    lead, d_lead, d_mse = rows["w/o Condition"]
    assert lead.startswith("83") and "n=6" in lead                     # (100+100+50) × 2 seeds / 6 measured
    assert d_lead.startswith("+50") and "n=4" in d_lead                # paired where both measured: +100, 0, per seed
    assert d_mse.startswith("-0.0020") and "p<0.001" in d_mse and "n=256" in d_mse
    assert rows["RGB Image"][2].startswith("+0.0000") or rows["RGB Image"][2].startswith("-0.0000")   # seed 0 only
    assert rows["Wrist Wrench"][1] == rows["Wrist Wrench"][2] == "–" and "n=6" in rows["Wrist Wrench"][0]
    assert "Table II, paired" not in run(capsys, "report", *args)[1]   # only with --paired


def test_the_paired_table_pools_the_nominal_and_the_perturbed_settings(tmp_path):
    """Claim (c): Ours against a baseline over all nominal (all perturbed) pairs, once every setting has them."""
    from tfs_cli.vocabulary import NOMINAL

    records = [record(m, s, i, 1.0 if m == "tacforesight" else 0.5) for s in NOMINAL for i in range(20)
               for m in ("tacforesight", "dp")]
    records += [record(m, "wiping_p", i, 1.0 if m == "tacforesight" else 0.0) for i in range(20)
                for m in ("tacforesight", "dp")]
    trials = load_records([write_results(tmp_path / "r", records)]).trials
    dp = {row.key: row for row in table_paired(trials, table_one(trials)).rows}["dp"].cells
    assert dp["avg_nominal"].mean == pytest.approx(0.5) and dp["avg_nominal"].n == 20 * len(NOMINAL)
    assert dp["avg_nominal"].p < 0.001 and dp["wiping_p"].mean == pytest.approx(1.0)
    assert dp["avg_perturbation"].mean is None                  # Swiping-P and Adjustment-P lack pairs


def test_the_paired_table_three_compares_recovery_times_where_both_recovered(tmp_path):
    """Claim (c)'s recovery times: Ours against w/o adaptive gate on the seeds both recovered in."""
    from tfs_cli.report.tables import table_three

    records = [record("tacforesight", "wiping_p", i, 1.0, recovery_time=2.5) for i in range(20)]
    records += [record("no_adaptive_gate", "wiping_p", i, 1.0 if i < 12 else 0.0,
                       recovery_time=4.0 if i < 12 else None) for i in range(20)]
    trials = load_records([write_results(tmp_path / "r", records)]).trials
    gate = {row.key: row for row in table_paired(trials, table_three(trials)).rows}["no_adaptive_gate"].cells
    assert gate["recovery"].mean == pytest.approx(-1.5) and gate["recovery"].n == 12 and gate["recovery"].p < 0.001
    assert gate["wiping_p"].mean == pytest.approx(0.4)


def test_the_failure_and_progress_figures_come_from_the_records_alone(capsys, tmp_path):
    """Records with timelines give both figures; records written before timelines existed still give
    the failure classes their fields allow (a perturbation that never fired), and a warning for the plot."""
    from tfs_cli.report.behaviour import failure_counts, mean_progress

    def timed(method, setting, trial, progress):
        timeline = {"hz": 5, "every_frames": 6, "progress": progress, "stage": [0] * len(progress),
                    "contact": [1] * len(progress), "speed_mm_s": [10] * len(progress)}
        return record(method, setting, trial, progress[-1], failure="" if progress[-1] == 1.0 else "timeout",
                      timeline=timeline)

    rising = [min(1.0, k / 20) for k in range(1, 21)]
    records = [timed("expert", "wiping", k, rising) for k in range(3)]
    records += [timed("dp", "wiping", k, [0.1] * 50) for k in range(3)]
    folder = write_results(tmp_path / "timed", records)
    figures = tmp_path / "figures"
    code, _, err = run(capsys, "report", str(folder), "--figures", str(figures))
    assert code == 0, err
    for stem in ("failure_modes", "progress"):
        assert (figures / f"{stem}.png").read_bytes()[:4] == b"\x89PNG"
    code, out, _ = run(capsys, "report", str(folder), "--failures")
    table = markdown_table(out, "How the trials ended")
    assert table[0] == ["Method · setting", "success", "stalled", "trials"]
    assert ["DP · Wiping", "0", "100", "3"] in table and ["Expert (scripted ceiling) · Wiping", "100", "0", "3"] in [
        [c.strip("*") for c in row] for row in table]
    trials = load_records([folder]).trials
    assert failure_counts(trials)["dp", "wiping"] == {"stalled": 3}
    times, mean = mean_progress([t for t in trials if t.method == "expert"], 10.0)
    assert len(times) == 50 and mean[19] == 1.0 and mean[-1] == 1.0          # a finished trial holds its score

    old = [record("dp", "wiping_p", k, 0.3, failure="timeout") for k in range(2)]
    old[1]["perturbation_time"] = 4.0
    code, _, err = run(capsys, "report", str(write_results(tmp_path / "old", old)), "--figures", str(tmp_path / "f2"))
    assert code == 0 and "no record holds a timeline" in err
    assert failure_counts(load_records([tmp_path / "old"]).trials)["dp", "wiping_p"] == {"stalled_before_trigger": 1, "timeout": 1}
    assert (tmp_path / "f2/failure_modes.png").exists() and not (tmp_path / "f2/progress.png").exists()
