"""The HTML report pages (datasheet, design reports): one page frame, style and figure markup."""

from __future__ import annotations

import html

STYLE = """body { font-family: sans-serif; max-width: 1150px; margin: 2em auto; color: #222; }
table { border-collapse: collapse; margin-bottom: 2em; }
td, th { border-bottom: 1px solid #ddd; padding: 0.3em 0.7em; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { display: inline-block; width: 48%; margin: 0.5%; vertical-align: top; }
figure img { width: 100%; }"""


def figures(items) -> str:
    """``<figure>`` markup of (image file, caption) pairs, two to a row."""
    return "\n".join(f"<figure><img src='{html.escape(src)}' alt='{html.escape(caption)}'>"
                     f"<figcaption>{html.escape(caption)}</figcaption></figure>"
                     for src, caption in items)


def page(title: str, body: str) -> str:
    """A self-contained HTML page: ``title`` (escaped here) around ``body`` (already HTML)."""
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{html.escape(title)}</title>\n<style>\n{STYLE}\n</style></head><body>\n"
            f"{body}\n</body></html>\n")
