"""Griffe extension for the API reference: reads the package's docstring habits as intended.

Habits of the package's numpy-style docstrings that would otherwise render wrongly (the source stays as
it is):

* units in brackets next to other brackets, ``[t_start, t_end] [s]``, which Markdown reads as a reference
  link ``[s]`` (the strict build then fails on an unknown cross-reference). A bracket that follows a closing
  bracket is escaped, outside code spans.
* a one-line description in the type slot, ``decimate : keep every n-th time step [-]``. When the text after
  the colon is prose rather than a type (``float [Hz], optional``, ``ndarray``, ``'pinion' or 'gear'``,
  ``HarmonicBalance`` stay types), it is moved into the description.
* a paragraph after the items of a Parameters section (after a blank line) is read as Notes.
* Sphinx roles (``:class:`~gearbox_mbs.post.results.Results```), which Markdown shows as they are, become
  cross-references: a link where the target has a page, plain code otherwise (a type keeps the bare name).

Loaded by mkdocstrings (``mkdocs.yml``: ``extensions: [docs/griffe_docstrings.py:UnitDocstrings]``, a path
relative to the folder ``mkdocs`` runs in: the checkout).
"""

from __future__ import annotations

import re

import griffe

#: numpy-style sections whose items are ``name : type`` lines
ITEM_SECTIONS = {"parameters", "other parameters", "attributes", "returns", "yields", "receives",
                 "keyword arguments", "other arguments", "methods"}
#: sections that hold only ``name : type`` items (free text after a blank line there becomes Notes)
PARAM_SECTIONS = {"parameters", "other parameters", "attributes", "keyword arguments", "other arguments"}
#: words a type description is made of (besides class names, quoted literals and unit brackets)
TYPE_WORDS = {"float", "int", "str", "bool", "bytes", "complex", "dict", "list", "tuple", "set", "frozenset",
              "array", "arrays", "array_like", "ndarray", "numpy", "np", "sequence", "mapping", "iterable",
              "callable", "optional", "or", "of", "and", "None", "none", "Path", "path", "shape", "object",
              "any", "default", "class", "func", "mod", "scipy", "sparse", "matrix", "pathlib", "os",
              "PathLike", "numpy.ndarray", "np.ndarray", "float64", "int64", "bool_", "dtype", "type",
              "function", "generator", "iterator", "DataFrame", "csr_matrix", "keyword", "only"}
#: a Sphinx cross-reference role, ``:class:`~pkg.mod.Name```
ROLE = re.compile(r":(?:py:)?(class|func|meth|mod|data|attr|obj|exc|const):`(~?)([\w.]+)(?:\(\))?`")
ITEM_LINE = re.compile(r"^(\s*)(\*{0,2}[A-Za-z_][\w.]*(?:\s*,\s*\*{0,2}[A-Za-z_][\w.]*)*)\s+:\s+(.+?)\s*$")


def is_type(text: str) -> bool:
    """Whether ``text`` (after ``name :``) reads as a type, not as a description."""
    t = re.sub(r"(['\"]).*?\1", " ", text)          # quoted literals
    t = re.sub(r"\[[^\]]*\]", " ", t)               # unit brackets and subscripts
    t = re.sub(r"\{[^}]*\}", " ", t)                # literal sets {'a', 'b'}
    t = t.replace("`", " ").replace(":class:", " ").replace(":func:", " ").replace("~", " ")
    words = re.findall(r"[A-Za-z_][\w.]*", t)
    if not words:
        return True
    for w in words:
        base = w.split(".")[-1]
        if w in TYPE_WORDS or base in TYPE_WORDS:
            continue
        if base[:1].isupper() and base not in {"The", "A", "An", "If", "One", "Each", "All"}:
            continue                                # a class name or a shape letter (N, S)
        return False
    return True


def split_prose_types(doc: str) -> str:
    """Move one-line descriptions out of the type slot of numpy-style item sections."""
    lines = doc.split("\n")
    out: list[str] = []
    section = None
    base = 0
    i = 0
    while i < len(lines):
        line = lines[i]
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if line.strip() and re.fullmatch(r"\s*-{3,}\s*", nxt):
            section = line.strip().lower()
            base = len(line) - len(line.lstrip())
            out += [line, nxt]
            i += 2
            continue
        if (section in PARAM_SECTIONS and i > 0 and not lines[i - 1].strip() and line.strip()
                and len(line) - len(line.lstrip()) == base and not ITEM_LINE.match(line) and " " in line.strip()):
            out += [" " * base + "Notes", " " * base + "-----"]   # free text after the items
            section = "notes"
        m = ITEM_LINE.match(line) if section in ITEM_SECTIONS else None
        if m and len(m.group(1)) == base and not is_type(m.group(3)):
            # indentation of an existing continuation block, else base + 4
            cont = next((ln for ln in lines[i + 1:] if ln.strip()), "")
            ci = len(cont) - len(cont.lstrip())
            indent = ci if ci > base else base + 4
            out += [m.group(1) + m.group(2), " " * indent + m.group(3)]
        elif m:
            # a type stays a type: a Sphinx role there becomes the plain name (types are shown as code)
            typ = ROLE.sub(lambda r: r.group(3).split(".")[-1] if r.group(2) else r.group(3), m.group(3))
            out.append(f"{m.group(1)}{m.group(2)} : {typ}")
        else:
            out.append(line)
        i += 1
    return "\n".join(out)


def escape_adjacent_brackets(doc: str) -> str:
    """``] [x]`` → ``] \\[x]`` outside code spans, so that ``[x]`` stays text (a unit), not a link."""
    parts = re.split(r"(``.*?``|`[^`]*`)", doc)
    for k in range(0, len(parts), 2):               # even parts: outside code spans
        parts[k] = re.sub(r"\]([ \t]?)\[", r"]\1\\[", parts[k])
    return "".join(parts)


def sphinx_roles_to_links(doc: str, module: str) -> str:
    """``:class:`~gearbox_mbs.post.results.Results``` → an optional cross-reference (a link when the target is
    documented on some page, plain code otherwise); names without the package prefix are taken relative to
    ``module``."""

    def link(m: re.Match) -> str:
        short, target = m.group(2), m.group(3)
        ident = target if target.startswith(("gearbox_mbs.", "models.")) or target == "gearbox_mbs" \
            else f"{module}.{target}"
        shown = target.split(".")[-1] if short else target
        return f'<autoref identifier="{ident}" optional><code>{shown}</code></autoref>'

    return ROLE.sub(link, doc)


class UnitDocstrings(griffe.Extension):
    """Apply :func:`split_prose_types`, :func:`escape_adjacent_brackets` and :func:`sphinx_roles_to_links`
    to every docstring."""

    def on_instance(self, *, obj: griffe.Object, **kwargs) -> None:
        if obj.docstring is not None:
            doc = escape_adjacent_brackets(split_prose_types(obj.docstring.value))
            obj.docstring.value = sphinx_roles_to_links(doc, obj.module.path)
