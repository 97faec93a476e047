# SPDX-License-Identifier: GPL-3.0-or-later
"""A reader for the subset of OpenFOAM dictionary syntax the loop's own
dictionaries use: `key value;`, `key (a b c);`, `name { ... }`, comments.
No #include or $macros: those belong to the flow case, not to the loop."""
import re

_TOKEN = re.compile(r'"[^"]*"|[{}();]|[^\s{}();]+')


class DictError(ValueError):
    pass


def _strip_comments(text):
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"//[^\n]*", " ", text)


def parse(text, name="dictionary"):
    tokens = _TOKEN.findall(_strip_comments(text))
    pos = 0

    def value():
        nonlocal pos
        t = tokens[pos]
        if t == "(":
            pos += 1
            items = []
            while tokens[pos] != ")":
                items.append(value())
            pos += 1
            return items
        pos += 1
        return _number(t)

    def block(end):
        nonlocal pos
        out = {}
        while pos < len(tokens) and tokens[pos] != end:
            key = tokens[pos]
            pos += 1
            if pos >= len(tokens):
                raise DictError(f"{name}: '{key}' has no value")
            if tokens[pos] == "{":
                pos += 1
                out[key] = block("}")
                pos += 1
                continue
            items = []
            while pos < len(tokens) and tokens[pos] != ";":
                items.append(value())
            if pos >= len(tokens):
                raise DictError(f"{name}: entry '{key}' is not terminated by ';'")
            pos += 1
            out[key] = items[0] if len(items) == 1 else items
        return out

    try:
        return block(None)
    except IndexError:
        raise DictError(f"{name}: unbalanced brackets") from None


def _number(t):
    try:
        return int(t)
    except ValueError:
        pass
    try:
        return float(t)
    except ValueError:
        return t.strip('"')


def read(path):
    with open(path) as f:
        d = parse(f.read(), str(path))
    d.pop("FoamFile", None)
    return d


class Entries:
    """Typed access that names the dictionary and key in every error."""

    def __init__(self, d, name):
        self.d, self.name = d, name

    def _get(self, key):
        if key not in self.d:
            raise DictError(f"{self.name}: missing entry '{key}'")
        return self.d[key]

    def sub(self, key):
        v = self._get(key)
        if not isinstance(v, dict):
            raise DictError(f"{self.name}: entry '{key}' must be a sub-dictionary")
        return v

    def has(self, key):
        return key in self.d

    def number(self, key, positive=False, minimum=None):
        v = self._get(key)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or v != v or v in (float("inf"), -float("inf")):
            raise DictError(f"{self.name}: entry '{key}' = {v!r} is not a finite number")
        if positive and not v > 0:
            raise DictError(f"{self.name}: entry '{key}' = {v} must be positive")
        if minimum is not None and v < minimum:
            raise DictError(f"{self.name}: entry '{key}' = {v} must be at least {minimum}")
        return float(v)

    def integer(self, key, minimum=0):
        v = self._get(key)
        if not isinstance(v, int) or v < minimum:
            raise DictError(f"{self.name}: entry '{key}' = {v!r} must be an integer >= {minimum}")
        return v

    def word(self, key, choices=None):
        v = self._get(key)
        if not isinstance(v, str):
            raise DictError(f"{self.name}: entry '{key}' = {v!r} must be a word")
        if choices and v not in choices:
            raise DictError(f"{self.name}: entry '{key}' = {v} must be one of {', '.join(choices)}")
        return v

    def numbers(self, key, size=None):
        v = self._get(key)
        if not isinstance(v, list) or not all(isinstance(x, (int, float)) for x in v):
            raise DictError(f"{self.name}: entry '{key}' must be a list of numbers")
        if size is not None and len(v) != size:
            raise DictError(f"{self.name}: entry '{key}' must have {size} values, has {len(v)}")
        return [float(x) for x in v]

    def boolean(self, key):
        v = self._get(key)
        table = {"yes": True, "on": True, "true": True, "no": False, "off": False, "false": False}
        if not isinstance(v, str) or v not in table:
            raise DictError(f"{self.name}: entry '{key}' = {v!r} must be yes or no")
        return table[v]
