"""Every .tir key the model's code reads is one tire_properties knows.

Coefficients are read by name (``p.PKY1``, ``values["PKY1"]``); a misspelt name in a branch
no test runs would only fail when a user's tyre takes that branch. This reads the model's
code (comments and docstrings aside) for such names.
"""
import io
import pathlib
import re
import tokenize

PKG = pathlib.Path(__file__).resolve().parents[1] / "tire_model"
KEYLIKE = re.compile(r"^[A-Z][A-Z0-9]*(?:_[A-Z0-9]+)*$")


def _tokens(path):
    return list(tokenize.generate_tokens(io.StringIO(path.read_text()).readline))


def known_keys() -> set[str]:
    """Every key-like string literal and constant of the schema module: the names it reads,
    requires or defaults."""
    known = set()
    for tok in _tokens(PKG / "tire_properties.py"):
        if tok.type == tokenize.STRING:
            known |= {w for w in re.findall(r"[A-Z][A-Z0-9_]+", tok.string) if KEYLIKE.match(w)}
    return known


def used_keys():
    """(name, file:line) of attribute reads ``.NAME`` and subscripts ``["NAME"]`` that look
    like .tir keys, in the model's modules."""
    for path in sorted(PKG.glob("*.py")):
        toks = [t for t in _tokens(path) if t.type not in (tokenize.COMMENT, tokenize.NL,
                                                           tokenize.NEWLINE)]
        for prev, tok in zip(toks, toks[1:]):
            if prev.string == "." and tok.type == tokenize.NAME and KEYLIKE.match(tok.string):
                yield tok.string, f"{path.name}:{tok.start[0]}"
            if prev.string == "[" and tok.type == tokenize.NAME and KEYLIKE.match(tok.string):
                yield tok.string, f"{path.name}:{tok.start[0]}"   # c[PKY1]: a named slot
            if prev.string == "[" and tok.type == tokenize.STRING:
                name = tok.string.strip("\"'")
                if KEYLIKE.match(name):
                    yield name, f"{path.name}:{tok.start[0]}"


def defined_names() -> set[str]:
    """Module constants, derived coefficients (``self.CX = ...``) and the key lists that the
    model modules define for themselves (e.g. TURN_SLIP_KEYS)."""
    names = set()
    for path in PKG.glob("*.py"):
        text = path.read_text()
        names |= set(re.findall(r"^\s*([A-Z][A-Z0-9_]*)\s*[:=]", text, re.M))
        for lhs in re.findall(r"^\(?((?:[A-Z][A-Z0-9_]*\s*,\s*)+[A-Z][A-Z0-9_]*)\)?\s*=", text,
                              re.M):        # slot constants: (S_U, S_V_ALPHA, ...) = range(15)
            names |= set(re.findall(r"[A-Z][A-Z0-9_]*", lhs))
        for lhs in re.findall(r"^\s*((?:self\.[A-Z]\w*\s*,\s*)*self\.[A-Z]\w*)\s*=", text, re.M):
            names |= set(re.findall(r"self\.([A-Z]\w*)", lhs))
        for m in re.finditer(r"^([A-Z_]*KEYS)\s*=\s*\((.*?)\)", text, re.M | re.S):
            names |= set(re.findall(r"[A-Z][A-Z0-9_]+", m.group(2)))
    return names


def test_every_key_the_model_reads_is_known_to_the_schema():
    known = known_keys() | defined_names()
    unknown = {name: where for name, where in used_keys() if name not in known}
    assert unknown == {}, f"names read like .tir keys but unknown to tire_properties: {unknown}"


def test_the_check_sees_the_names_it_should():
    names = {n for n, _ in used_keys()}
    assert {"PKY1", "UNLOADED_RADIUS", "FNOMIN"} <= names
