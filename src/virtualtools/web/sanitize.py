"""The study's own texts (consent, instructions, debrief) as safe HTML.

A lab writes them as HTML of a small set of tags (paragraphs, line breaks, emphasis, lists,
headings, links) or as plain text (blank lines separate paragraphs). Everything else is
escaped: other tags show as text, attributes other than a link's ``href`` (http, https or
mailto) are dropped, and scripts, styles and event handlers never reach the page. Links open in
a new tab (the study page must stay open).
"""

from __future__ import annotations

import html
import re
from html.parser import HTMLParser

TAGS = {"p", "br", "b", "strong", "i", "em", "u", "ul", "ol", "li", "h3", "h4", "a", "blockquote", "small"}
VOID = {"br"}
SCHEMES = ("http://", "https://", "mailto:")
DROP_CONTENT = {"script", "style"}  # their content is dropped, not shown


class _Sanitiser(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.out: list[str] = []
        self.open: list[str] = []
        self.skip = 0

    def handle_starttag(self, tag: str, attrs) -> None:
        if tag in DROP_CONTENT:
            self.skip += 1
            return
        if self.skip:
            return
        if tag not in TAGS:
            self.out.append(html.escape(self.get_starttag_text() or f"<{tag}>"))
            return
        if tag == "a":
            href = next((v for k, v in attrs if k == "href" and v), "")
            if href.strip().lower().startswith(SCHEMES):
                self.out.append(f'<a href="{html.escape(href.strip())}" target="_blank" rel="noopener noreferrer">')
            else:
                self.out.append("<a>")
        else:
            self.out.append(f"<{tag}>")
        if tag not in VOID:
            self.open.append(tag)

    def handle_startendtag(self, tag: str, attrs) -> None:
        self.handle_starttag(tag, attrs)
        if tag in TAGS and tag not in VOID and self.open and self.open[-1] == tag:
            self.handle_endtag(tag)

    def handle_endtag(self, tag: str) -> None:
        if tag in DROP_CONTENT:
            self.skip = max(0, self.skip - 1)
            return
        if self.skip:
            return
        if tag not in TAGS:
            self.out.append(html.escape(f"</{tag}>"))
            return
        if tag in self.open:  # close what is open down to it (unclosed inner tags too)
            while self.open:
                t = self.open.pop()
                self.out.append(f"</{t}>")
                if t == tag:
                    break

    def handle_data(self, data: str) -> None:
        if not self.skip:
            self.out.append(html.escape(data))

    def close(self) -> str:  # type: ignore[override]
        super().close()
        self.out += [f"</{t}>" for t in reversed(self.open)]
        return "".join(self.out)


def safe_html(text: str) -> str:
    """``text`` (HTML of the allowed tags, or plain text) as HTML safe to put in the page."""
    if not re.search(r"<\s*/?\s*[A-Za-z]", text):  # plain text: paragraphs at blank lines
        paras = [p.strip() for p in re.split(r"\n\s*\n", text) if p.strip()]
        return "".join("<p>" + html.escape(p).replace("\n", "<br>") + "</p>" for p in paras)
    s = _Sanitiser()
    s.feed(text)
    return s.close()
