"""Prompt templates: one package-data Markdown file per stage, read with importlib.resources.

A file is split into named sections by lines such as `<!-- system -->`; a section's text
may hold placeholders `{{name}}`, filled from the stage's values. Filling is strict: a
placeholder with no value is an error, so a renamed field cannot silently send a prompt
with a hole in it. Adding a stage means adding one file here and one small value builder.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources

from nesycr.errors import ReasonerError

PACKAGE = "nesycr.reasoning"
FOLDER = "prompts"
SECTION = re.compile(r"^<!--\s*(?P<name>[a-z][a-z ]*?)\s*-->[ \t]*$", re.MULTILINE)
PLACEHOLDER = re.compile(r"\{\{\s*(?P<name>[a-z_]+)\s*\}\}")
COMMON = "answer_forms"


@dataclass(frozen=True)
class PromptTemplate:
    name: str
    sections: Mapping[str, str]

    def section(self, name: str) -> str:
        try:
            return self.sections[name]
        except KeyError:
            raise ReasonerError(
                f"prompt file {self.name}.md has no '<!-- {name} -->' section (it has: {', '.join(self.sections)})"
            ) from None

    def render(self, section: str, values: Mapping[str, str]) -> str:
        text = self.section(section)
        missing = sorted({m.group("name") for m in PLACEHOLDER.finditer(text)} - set(values))
        if missing:
            raise ReasonerError(f"prompt {self.name}.md, section {section!r}: no value for {', '.join(missing)}")
        return PLACEHOLDER.sub(lambda m: values[m.group("name")], text).strip()


def parse_template(name: str, text: str) -> PromptTemplate:
    matches = list(SECTION.finditer(text))
    if not matches:
        raise ReasonerError(f"prompt file {name}.md has no sections: start each with a line like <!-- system -->")
    sections: dict[str, str] = {}
    for i, match in enumerate(matches):
        end = matches[i + 1].start() if i + 1 < len(matches) else len(text)
        key = match.group("name")
        if key in sections:
            raise ReasonerError(f"prompt file {name}.md defines section {key!r} twice")
        sections[key] = text[match.end() : end].strip("\n")
    return PromptTemplate(name, sections)


def available_prompts() -> tuple[str, ...]:
    folder = resources.files(PACKAGE).joinpath(FOLDER)
    return tuple(sorted(p.name[:-3] for p in folder.iterdir() if p.name.endswith(".md")))


def load_prompt(name: str) -> PromptTemplate:
    """The template of one stage (or the shared answer forms), from the installed package."""
    path = resources.files(PACKAGE).joinpath(FOLDER, f"{name}.md")
    if not path.is_file():
        raise ReasonerError(
            f"no prompt file {name}.md in {PACKAGE}/{FOLDER} (there are: {', '.join(available_prompts())})"
        )
    return parse_template(name, path.read_text(encoding="utf-8"))


class PromptBook:
    """The templates one reasoner uses, each loaded once."""

    def __init__(self) -> None:
        self._loaded: dict[str, PromptTemplate] = {}

    def __getitem__(self, name: str) -> PromptTemplate:
        if name not in self._loaded:
            self._loaded[name] = load_prompt(name)
        return self._loaded[name]
