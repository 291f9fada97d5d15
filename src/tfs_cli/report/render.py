"""Render tables as markdown, LaTeX (booktabs), CSV or one self-contained HTML file."""

from __future__ import annotations

import base64
import csv
import html
import io
from dataclasses import dataclass

from tfs_cli.report.cells import Column, Table, TableCell

FORMATS = ("markdown", "latex", "csv", "html")
NO_DATA = "–"
CSV_FIELDS = ("table", "method", "setting", "mean", "lo", "hi", "n", "interval", "unit", "paper", "p_value", "seeds",
              "seed_sd")


@dataclass(frozen=True)
class CellText:
    """The pieces of a cell as plain text; each renderer adds its own markup."""

    mean: str
    spread: str = ""        # "[lo, hi]" or "± std"
    count: str = ""         # "n=12" for columns that show counts
    p: str = ""             # "p=0.031"
    paper: str = ""         # "85"
    few: bool = False
    bold: bool = False


def _number(value: float, digits: int, signed: bool = False) -> str:
    return f"{value:+.{digits}f}" if signed else f"{value:.{digits}f}"


def _paper(value: float, column: Column) -> str:
    return f"{round(value * column.scale, 4):g}"


def _p(p: float, exact: bool = True) -> str:
    """p=0.031 (exact), p≈0.031 (Monte Carlo), p<0.001."""
    return "p<0.001" if p < 0.001 else f"p{'=' if exact else '≈'}{p:.3f}"


def cell_text(cell: TableCell, column: Column) -> CellText:
    """Format one cell in the column's units (percent cells: mean to 0.1, interval bounds to 1)."""
    paper = "" if cell.paper is None else _paper(cell.paper, column)
    if cell.mean is None:
        return CellText(NO_DATA, paper=paper)
    bound = max(column.digits - 1, 0) if column.unit == "%" else column.digits
    spread = ""
    if cell.interval == "std":
        spread = f"± {(cell.hi - cell.mean) * column.scale:.{column.digits}f}"
    elif cell.interval:
        spread = f"[{cell.lo * column.scale:.{bound}f}, {cell.hi * column.scale:.{bound}f}]"
    if cell.seed_sd is not None:
        spread += f" ±{cell.seed_sd * column.scale:.{column.digits}f} ({cell.seeds} seeds)"
    return CellText(mean=_number(cell.mean * column.scale, column.digits, column.signed), spread=spread,
                    count=f"n={cell.n}" if column.show_n else "", p="" if cell.p is None else _p(cell.p, cell.p_exact),
                    paper=paper, few=cell.few, bold=cell.bold)


def _plain(text: CellText) -> str:
    mean = f"**{text.mean}**" if text.bold else text.mean
    parts = [mean + ("†" if text.few else ""), text.spread, text.count and f"({text.count})", text.p,
             text.paper and f"(paper {text.paper})"]
    return " ".join(p for p in parts if p)


def markdown(tables: list[Table], preamble: list[str]) -> str:
    out = ["\n\n".join(["# TacForeSight report", *preamble])]
    for table in tables:
        lines = [f"### {table.title}", "",
                 "| " + " | ".join([table.row_header] + [c.label for c in table.columns]) + " |",
                 "|:--|" + "--:|" * len(table.columns)]
        for row in table.rows:
            label = row.label if row.ranked else f"*{row.label}*"
            cells = [_plain(cell_text(row.cells.get(c.key, TableCell()), c)) for c in table.columns]
            lines.append("| " + " | ".join([label] + cells) + " |")
        lines += [""] + [f"- {note}" for note in table.notes]
        out.append("\n".join(lines))
    return "\n\n".join(out) + "\n"


TEX_SPECIAL = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_", "{": r"\{",
               "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}", "—": "---", "–": "--",
               "−": "$-$", "±": r"$\pm$", "†": r"$^\dagger$", "↓": r"$\downarrow$", "↑": r"$\uparrow$",
               "<": r"$<$", ">": r"$>$", "≈": r"$\approx$"}


def tex(text: str) -> str:
    """Escape text for LaTeX (and spell the few non-ASCII symbols the report uses)."""
    return "".join(TEX_SPECIAL.get(ch, ch) for ch in text)


def _tex_cell(text: CellText) -> str:
    mean = tex(text.mean)
    mean = (rf"\textbf{{{mean}}}" if text.bold else mean) + (r"$^\dagger$" if text.few else "")
    small = " ".join(p for p in (text.spread, text.count and f"({text.count})", text.p,
                                 text.paper and f"(paper {text.paper})") if p)
    return mean + (rf" {{\scriptsize {tex(small)}}}" if small else "")


def _tex_groups(columns: list[Column]) -> list[str]:
    """The spanning group header and its \\cmidrule lines, when the columns are grouped."""
    if not any(c.group for c in columns):
        return []
    spans: list[tuple[str, int]] = []
    for column in columns:
        if spans and spans[-1][0] == column.group:
            spans[-1] = (column.group, spans[-1][1] + 1)
        else:
            spans.append((column.group, 1))
    heads, rules, start = [""], [], 2
    for group, width in spans:
        heads.append(rf"\multicolumn{{{width}}}{{c}}{{\textbf{{{tex(group)}}}}}" if group else "")
        if group:
            rules.append(rf"\cmidrule(lr){{{start}-{start + width - 1}}}")
        start += width
    return [" & ".join(heads) + r" \\", " ".join(rules)]


def latex(tables: list[Table], preamble: list[str]) -> str:
    out = [r"% TacForeSight report (tfs report); needs \usepackage{booktabs}"]
    out += [f"% {line}" for line in preamble]
    for table in tables:
        env = "table*" if len(table.columns) > 6 else "table"
        lines = [rf"\begin{{{env}}}[t]", r"\centering", rf"\caption{{{tex(table.title)}}}",
                 rf"\label{{tab:tfs_{table.key}}}", r"\small", rf"\begin{{tabular}}{{l{'c' * len(table.columns)}}}",
                 r"\toprule", *_tex_groups(table.columns),
                 " & ".join([rf"\textbf{{{tex(table.row_header)}}}"]
                            + [rf"\textbf{{{tex(c.label)}}}" for c in table.columns]) + r" \\", r"\midrule"]
        for row in table.rows:
            if row.rule_above:
                lines.append(r"\midrule")
            label = tex(row.label) if row.ranked else rf"\textit{{{tex(row.label)}}}"
            lines.append(" & ".join([label] + [_tex_cell(cell_text(row.cells.get(c.key, TableCell()), c))
                                               for c in table.columns]) + r" \\")
        lines += [r"\bottomrule", r"\end{tabular}"]
        if table.notes:
            lines += [r"\par\smallskip", r"\begin{minipage}{0.95\linewidth}\footnotesize",
                      r"\par ".join(tex(n) for n in table.notes), r"\end{minipage}"]
        lines.append(rf"\end{{{env}}}")
        out.append("\n".join(lines))
    return "\n\n".join(out) + "\n"


def _csv_value(value: float | None, scale: float = 1.0) -> str:
    return "" if value is None else f"{value * scale:.6g}"


def csv_text(tables: list[Table]) -> str:
    """One row per (table, method, setting): the numbers in the table's units, unrounded to 6 digits."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_FIELDS)
    for table in tables:
        for row in table.rows:
            for c in table.columns:
                cell = row.cells.get(c.key, TableCell())
                writer.writerow([table.key, row.key, c.key, _csv_value(cell.mean, c.scale), _csv_value(cell.lo, c.scale),
                                 _csv_value(cell.hi, c.scale), cell.n, cell.interval, c.unit,
                                 _csv_value(cell.paper, c.scale), _csv_value(cell.p), cell.seeds,
                                 _csv_value(cell.seed_sd, c.scale)])
    return buffer.getvalue()


STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 80em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { padding: 0.3em 0.6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
thead { border-top: 2px solid #222; border-bottom: 1px solid #222; }
tbody { border-bottom: 2px solid #222; }
tr.rule { border-top: 1px solid #222; }
.ci, .paper, .p { color: #666; font-size: 0.85em; }
.note { color: #555; font-size: 0.85em; margin: 0.2em 0; }
img { max-width: 100%; }
"""


def _html_cell(text: CellText) -> str:
    mean = html.escape(text.mean)
    mean = (f"<b>{mean}</b>" if text.bold else mean) + ("†" if text.few else "")
    extra = [f'<span class="ci">{html.escape(part)}</span>' for part in (text.spread, text.count and f"({text.count})")
             if part]
    extra += [f'<span class="p">{html.escape(text.p)}</span>'] if text.p else []
    extra += [f'<span class="paper">(paper {html.escape(text.paper)})</span>'] if text.paper else []
    return " ".join([mean, *extra])


def _html_head(table: Table) -> str:
    labels = "".join(f"<th>{html.escape(c.label)}</th>" for c in table.columns)
    if not any(c.group for c in table.columns):
        return f"<tr><th>{html.escape(table.row_header)}</th>{labels}</tr>"
    groups, spans = [], []
    for c in table.columns:
        if spans and groups[-1] == c.group:
            spans[-1] += 1
        else:
            groups.append(c.group)
            spans.append(1)
    top = "".join(f'<th colspan="{w}">{html.escape(g)}</th>' for g, w in zip(groups, spans, strict=True))
    return f'<tr><th rowspan="2">{html.escape(table.row_header)}</th>{top}</tr><tr>{labels}</tr>'


def html_page(tables: list[Table], preamble: list[str], figures: dict[str, bytes]) -> str:
    """One HTML file with inline CSS; figures (PNG bytes by caption) embedded as base64."""
    body = ["<h1>TacForeSight report</h1>"] + [f'<p class="note">{html.escape(line)}</p>' for line in preamble]
    for table in tables:
        rows = []
        for row in table.rows:
            cells = "".join(f"<td>{_html_cell(cell_text(row.cells.get(c.key, TableCell()), c))}</td>"
                            for c in table.columns)
            label = html.escape(row.label) if row.ranked else f"<i>{html.escape(row.label)}</i>"
            opening = '<tr class="rule">' if row.rule_above else "<tr>"
            rows.append(f"{opening}<td>{label}</td>{cells}</tr>")
        body += [f"<h2>{html.escape(table.title)}</h2>",
                 f"<table><thead>{_html_head(table)}</thead><tbody>{''.join(rows)}</tbody></table>",
                 *(f'<p class="note">{html.escape(n)}</p>' for n in table.notes)]
    for caption, png in figures.items():
        data = base64.b64encode(png).decode("ascii")
        body.append(f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}">'
                    f"<figcaption>{html.escape(caption)}</figcaption></figure>")
    return ('<!doctype html>\n<html lang="en"><head><meta charset="utf-8"><title>TacForeSight report</title>'
            f"<style>{STYLE}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")


def render(tables: list[Table], fmt: str, preamble: list[str] | None = None,
           figures: dict[str, bytes] | None = None) -> str:
    """The whole report in one format (one of FORMATS)."""
    preamble = preamble or []
    if fmt == "markdown":
        return markdown(tables, preamble)
    if fmt == "latex":
        return latex(tables, preamble)
    if fmt == "csv":
        return csv_text(tables)
    if fmt == "html":
        return html_page(tables, preamble, figures or {})
    raise ValueError(f"unknown format {fmt!r}")
