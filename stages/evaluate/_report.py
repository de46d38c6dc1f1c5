"""The self-contained ``report.html``: every image embedded as a data URI, no external files."""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Sequence
from dataclasses import dataclass, field

from imitate.stages.evaluate._table import Metric

STYLE = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:2em auto;
max-width:1150px;color:#222;line-height:1.4}
h1{font-size:1.6em;margin-bottom:.2em} h2{border-bottom:1px solid #ddd;padding-bottom:.2em;
margin-top:1.6em} .sub{color:#666} img{max-width:100%;margin:.4em 0}
table{border-collapse:collapse;font-size:.9em;width:100%} th,td{padding:.25em .6em;
border-bottom:1px solid #eee;text-align:left} td.num{text-align:right;font-variant-numeric:
tabular-nums} .pass{color:#1a7f37;font-weight:600} .fail{color:#cf222e;font-weight:600}
.summary{display:flex;flex-wrap:wrap;gap:1em;margin:1em 0} .card{border:1px solid #ddd;
border-radius:6px;padding:.6em 1em} .card b{font-size:1.4em} .card.bad{border-color:#cf222e}
details{margin-top:.6em} details>summary{cursor:pointer;font-size:1.1em;font-weight:600;
padding:.2em 0;border-bottom:1px solid #eee} nav ul{columns:2;font-size:.9em}
figure{margin:.4em 0} figcaption{font-size:.85em;color:#555} p.log{font-size:.9em;color:#555}
details.section>summary{border:none;list-style-position:outside} details.section>summary h2{
display:inline-block;margin:1.2em 0 .3em;border:none} details.section{border-bottom:1px solid
#ddd;padding-bottom:.4em}
.frames{display:flex;flex-wrap:wrap;gap:.6em} .frames figure{margin:0;max-width:24%}
"""


@dataclass
class Section:
    """A titled part of the report: text, a table, then images (PNG, GIF or JPEG bytes).

    ``table`` is (header, rows) of plain values, escaped when rendered. An image is
    ``(mime, bytes)`` or ``(mime, bytes, caption)``: a caption is shown under it and is its alt
    text (without one the alt text is the section's title and the image's number, so no two
    images share one); ``frames`` are captioned images shown side by side (keyframes). A
    ``collapsed`` section is a closed ``<details>`` element under its title (the detail plots of
    many similar items); ``contents=False`` keeps it out of the table of contents. ``item``:
    the evaluated item it is about (its log is linked under the title when the report knows
    it).
    """

    title: str
    text: str = ""
    images: list[tuple] = field(default_factory=list)  # (mime, bytes[, caption])
    table: tuple[list[str], list[list[str]]] | None = None
    collapsed: bool = False
    contents: bool = True
    frames: list[tuple[str, bytes, str]] = field(default_factory=list)
    item: str = ""  # the item the section is about: a link to its log under the title


def data_uri(mime: str, data: bytes) -> str:
    """``data:<mime>;base64,...``."""
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def gif_from_jpegs(frames: Sequence[bytes], fps: float = 10.0) -> bytes:
    """An animated GIF of JPEG frames (Pillow)."""
    from PIL import Image

    images = [Image.open(io.BytesIO(f)).convert("P", palette=Image.Palette.ADAPTIVE)
              for f in frames]
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:],
                   duration=int(1000 / fps), loop=0)
    return buf.getvalue()


def _fmt(value: float) -> str:
    if value != value:  # NaN
        return "n/a"
    if value == 0 or 1e-3 <= abs(value) < 1e5:
        return f"{value:.4g}"
    return f"{value:.3e}"


def metrics_table(metrics: Sequence[Metric]) -> str:
    """Every metric with its threshold and pass/fail."""
    rows = []
    for m in metrics:
        verdict = m.passed
        cls, word = ("", "") if verdict is None else (("pass", "pass") if verdict
                                                        else ("fail", "FAIL"))
        rows.append(
            f"<tr><td>{html.escape(m.item)}</td><td>{html.escape(m.name)}</td>"
            f"<td class='num'>{_fmt(m.value)}</td><td>{html.escape(m.unit)}</td>"
            f"<td>{html.escape(m.threshold_text())}</td><td class='{cls}'>{word}</td></tr>"
        )
    return ("<table><tr><th>item</th><th>metric</th><th>value</th><th>unit</th>"
            "<th>threshold</th><th>result</th></tr>" + "".join(rows) + "</table>")


def table_html(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A plain table; a cell ``pass``/``FAIL`` is coloured."""
    def cell(v: str) -> str:
        cls = {"pass": " class='pass'", "FAIL": " class='fail'"}.get(v, "")
        return f"<td{cls}>{html.escape(v)}</td>"

    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(cell(v) for v in row) + "</tr>" for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def _anchors(sections: Sequence[Section]) -> list[str]:
    """A unique id per section (``s1``, ``s2``, ...: stable, no characters to escape)."""
    return [f"s{i + 1}" for i in range(len(sections))]


def _log_line(href: str, layout: str) -> str:
    return (f"<p class='log'>log: <a href='{html.escape(href, quote=True)}'>"
            f"{html.escape(href)}</a> (Foxglove: import the layout {html.escape(layout)})</p>")


def _section(sec: Section, anchor: str, logs: dict[str, tuple[str, str]] | None = None) -> str:
    """A section as a ``<details>`` element under its title: open, or closed (``collapsed``)."""
    title = html.escape(sec.title)
    body = []
    if logs and sec.item in logs:
        body.append(_log_line(*logs[sec.item]))
    if sec.text:
        body.append(f"<p>{html.escape(sec.text)}</p>")
    if sec.table is not None:
        body.append(table_html(*sec.table))
    for i, image in enumerate(sec.images):
        mime, data, caption = (*image, "")[:3]
        alt = html.escape(caption or f"{sec.title}: figure {i + 1}", quote=True)
        img = f"<img alt='{alt}' src='{data_uri(mime, data)}'>"
        body.append(f"<figure>{img}<figcaption>{html.escape(caption)}</figcaption></figure>"
                    if caption else img)
    if sec.frames:
        body.append("<div class='frames'>" + "".join(
            f"<figure><img alt='{html.escape(c, quote=True)}' src='{data_uri(m, d)}'>"
            f"<figcaption>{html.escape(c)}</figcaption></figure>" for m, d, c in sec.frames)
            + "</div>")
    state = "" if sec.collapsed else " open"
    return (f"<details class='section' id='{anchor}'{state}><summary><h2>{title}</h2></summary>"
            + "".join(body) + "</details>")


#: how to open a log in Foxglove (the report's Logs section)
FOXGLOVE = ("Each log is an MCAP file (ROS 2 profile): open it in Foxglove or Lichtblick, then "
            "Layouts -> Import from file -> the layout named here, from the project's data/ "
            "folder (imitate inspect LOG --foxglove names it; python -m imitate.pipeline.foxglove "
            "DIR writes them). The links are relative to this report.")


def _logs(logs: Sequence[tuple[str, str, str]]) -> str:
    rows = "".join(
        f"<tr><td>{html.escape(item)}</td><td><a href='{html.escape(href, quote=True)}'>"
        f"{html.escape(href)}</a></td><td>{html.escape(layout)}</td></tr>"
        for item, href, layout in logs)
    return ("<details class='section' id='logs' open><summary><h2>Logs</h2></summary>"
            f"<p>{html.escape(FOXGLOVE)}</p><table><tr><th>item</th><th>log</th>"
            f"<th>Foxglove layout</th></tr>{rows}</table></details>")


def grouped_metrics(metrics: Sequence[Metric]) -> str:
    """Every metric, one folded group per item (in the order of the items), a group with a
    failed check open."""
    groups: dict[str, list[Metric]] = {}
    for m in metrics:
        groups.setdefault(m.item, []).append(m)
    out = []
    for item, rows in groups.items():
        judged = [m for m in rows if m.passed is not None]
        failed = [m for m in judged if not m.passed]
        checks = f"; {len(judged) - len(failed)}/{len(judged)} checks passed" if judged else ""
        state = " open" if failed else ""
        cls = " class='fail'" if failed else ""
        out.append(f"<details{state}><summary><span{cls}>{html.escape(item)}</span>: "
                   f"{len(rows)} metrics{checks}</summary>{metrics_table(rows)}</details>")
    return "".join(out)


def render_html(title: str, subtitle: str, sections: Sequence[Section],
                metrics: Sequence[Metric], cards: Sequence[tuple[str, str]] = (),
                logs: Sequence[tuple[str, str, str]] = ()) -> str:
    """The whole report as one HTML string.

    At the top: the checks passed, ``cards`` (headline value, what it is), the failed checks
    (if any) and the table of contents; then the sections (each foldable); then the logs
    (``logs``: item, relative link, Foxglove layout) and how to open them; last, every metric,
    grouped by item.
    """
    judged = [m for m in metrics if m.passed is not None]
    failed = [m for m in judged if not m.passed]
    bad = " bad" if failed else ""
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{html.escape(title)}</title><style>{STYLE}</style></head><body>",
        f"<h1>{html.escape(title)}</h1><div class='sub'>{html.escape(subtitle)}</div>",
        "<div class='summary'>",
        f"<div class='card{bad}'><b>{len(judged) - len(failed)}/{len(judged)}</b><br>"
        "checks passed</div>",
        *(f"<div class='card'><b>{html.escape(v)}</b><br>{html.escape(k)}</div>"
          for v, k in cards),
        f"<div class='card'><b>{len(metrics)}</b><br>metrics</div></div>",
    ]
    if logs:
        parts.append(f"<p class='sub'>{len(logs)} logs, each linked in <a href='#logs'>Logs"
                     "</a>: open one in Foxglove or Lichtblick with the layout "
                     "<code>imitate inspect LOG --foxglove</code> names.</p>")
    if failed:
        parts.append("<h2>Failed checks</h2>")
        parts.append(metrics_table(failed))
    anchors = _anchors(sections)
    listed = [(a, s.title) for a, s in zip(anchors, sections, strict=True) if s.contents]
    listed += [("logs", "Logs")] if logs else []
    if listed:
        parts.append("<nav><ul>" + "".join(f"<li><a href='#{a}'>{html.escape(t)}</a></li>"
                                           for a, t in listed)
                     + "<li><a href='#metrics'>All metrics</a></li></ul></nav>")
    by_item = {item: (href, layout) for item, href, layout in logs}
    parts += [_section(s, a, by_item) for s, a in zip(sections, anchors, strict=True)]
    if logs:
        parts.append(_logs(logs))
    parts.append("<details class='section' id='metrics' open><summary><h2>All metrics</h2>"
                 "</summary>")
    parts.append(grouped_metrics(metrics))
    parts.append("</details></body></html>\n")
    return "".join(parts)
