"""Every public function and class of dexlib.robust, dexlib.model, dexlib.synthesis,
dexlib.control, dexlib.sim, dexlib.figures, dexlib.io, dexlib.experiments and dexlib.report
documents its parameters (numpydoc).

In the manner of python-control's ``control/tests/docstrings_test.py``: for each name in the
packages' ``__all__`` the docstring must have a ``Parameters`` section (functions, and
classes whose ``__init__`` takes parameters) or an ``Attributes`` section (dataclasses) with an
entry ``name : type`` for every parameter of the signature or every field, and no entry for a
name that does not exist (a stale entry).  Entries may be combined (``a, b : float``); ``*args``
and ``**kwargs`` may be documented as ``*systems : ...``, but are not required.  Functions also
need a ``Returns`` section (a generator function may have ``Yields`` instead), unless annotated
``-> None``.
"""
import dataclasses
import inspect
import re

import pytest

import dexlib.control as control
import dexlib.experiments as experiments
import dexlib.figures as figures
import dexlib.io as dexio
import dexlib.model as model
import dexlib.report as report
import dexlib.robust as robust
import dexlib.sim as sim
import dexlib.synthesis as synthesis

# Names whose docstrings are being rewritten elsewhere: skipped until that work lands (remove a
# name from this set once its docstring follows the rules above).
PENDING: set = set()

#: The packages held to these rules; the others follow as their docstrings are brought in.
PACKAGES = {"robust": robust, "sim": sim, "control": control, "figures": figures, "model": model,
            "synthesis": synthesis, "io": dexio, "experiments": experiments, "report": report}
PUBLIC = [f"{p}.{n}" for p, mod in PACKAGES.items() for n in mod.__all__
          if inspect.isfunction(getattr(mod, n)) or inspect.isclass(getattr(mod, n))]


def _get(qualname):
    pkg, name = qualname.split(".", 1)
    return getattr(PACKAGES[pkg], name)

# a numpydoc entry: names (``a, b``, ``*systems``) at the section's indentation, then " : "
# and the type; ``*args`` / ``**kwargs`` may stand alone
_ENTRY = re.compile(r"^(?P<names>\*{0,2}\w+(?:, \*{0,2}\w+)*) :(?: |$)|^(?P<var>\*{1,2}\w+)$")


def sections(doc: str) -> dict:
    """The numpydoc sections of a (dedented) docstring: {title: lines of its body}."""
    lines = doc.splitlines()
    heads = [i for i in range(len(lines) - 1)
             if lines[i].strip() and re.fullmatch(r"-{3,}", lines[i + 1].strip())
             and len(lines[i + 1].strip()) == len(lines[i].strip())]
    return {lines[h].strip(): lines[h + 2:(heads[k + 1] if k + 1 < len(heads) else len(lines))]
            for k, h in enumerate(heads)}


def entries(body: list, where: str) -> list:
    """The names of a section's entries; a line at the entry indentation that is not an entry
    (``name: type`` without the space, say) fails."""
    names = []
    for line in body:
        if not line.strip() or line[0].isspace():
            continue
        m = _ENTRY.match(line)
        assert m, f"{where}: {line!r} is not a numpydoc entry 'name : type'"
        names += [n.lstrip("*") for n in (m["names"] or m["var"]).split(", ")]
    return names


def documented(obj):
    """(section title, required names, allowed names) for a public function or class."""
    if dataclasses.is_dataclass(obj):
        fields = [f.name for f in dataclasses.fields(obj)]
        props = [n for n, v in vars(obj).items() if isinstance(v, property) and not n.startswith("_")]
        return "Attributes", fields, set(fields) | set(props)
    target = obj.__init__ if inspect.isclass(obj) else obj
    if inspect.isclass(obj) and ("__init__" not in vars(obj) or getattr(obj, "_is_protocol", False)):
        return None, [], set()                  # an inherited constructor (an exception, say), or a protocol
    params = [p for n, p in inspect.signature(target).parameters.items() if n != "self"]
    var = (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)
    return ("Parameters" if params else None, [p.name for p in params if p.kind not in var],
            {p.name for p in params})


@pytest.mark.parametrize("name", PUBLIC)
def test_parameters_documented(name):
    if name in PENDING:
        pytest.skip("docstring pending (see PENDING)")
    obj = _get(name)
    doc = inspect.getdoc(obj)
    assert doc, f"{name} has no docstring"
    title, required, allowed = documented(obj)
    secs = sections(doc)
    if title is None:
        return
    assert title in secs, f"{name}: no {title} section"
    names = entries(secs[title], f"{name} {title}")
    missing = [n for n in required if n not in names]
    assert not missing, f"{name}: {title} does not document {missing}"
    stale = [n for n in names if n not in allowed]
    assert not stale, f"{name}: {title} documents {stale}, which {name} does not have"
    dup = sorted({n for n in names if names.count(n) > 1})
    assert not dup, f"{name}: {title} documents {dup} twice"
    if title == "Parameters" and "Attributes" in secs:     # a class's attributes exist too
        cls_stale = [n for n in entries(secs["Attributes"], f"{name} Attributes")
                     if n not in allowed and not hasattr(obj, n)]
        assert not cls_stale, f"{name}: Attributes documents {cls_stale}, which {name} does not have"


@pytest.mark.parametrize("name", [n for n in PUBLIC if inspect.isfunction(_get(n))])
def test_returns_documented(name):
    if name in PENDING:
        pytest.skip("docstring pending (see PENDING)")
    obj = _get(name)
    if inspect.signature(obj).return_annotation in (None, "None"):
        return                                  # returns nothing
    titles = ("Returns", "Yields") if inspect.isgeneratorfunction(obj) else ("Returns",)
    assert any(t in sections(inspect.getdoc(obj)) for t in titles), f"{name}: no {' or '.join(titles)} section"


def test_pending_names_exist():
    """A name that left ``__all__`` leaves PENDING too."""
    assert PENDING <= set(PUBLIC)


def test_the_checks_catch_mistakes():
    """The parsing finds missing, stale and malformed entries (a test of the test)."""
    def f(a, b, *rest, c=1, **kw):
        """Doc.

        Parameters
        ----------
        a, b : float
            Two.
        *rest : float
            More.
        d : int
            Stale.
        **kw
            Passed on.

        Returns
        -------
        None
        """
    title, required, allowed = documented(f)
    names = entries(sections(inspect.getdoc(f))["Parameters"], "f")
    assert (title, required) == ("Parameters", ["a", "b", "c"])
    assert [n for n in required if n not in names] == ["c"]
    assert names == ["a", "b", "rest", "d", "kw"]
    assert [n for n in names if n not in allowed] == ["d"]
    with pytest.raises(AssertionError, match="not a numpydoc entry"):
        entries(["x: int", "    Bad."], "g")
