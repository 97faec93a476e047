# SPDX-License-Identifier: GPL-3.0-or-later
"""A reader for the subset of OpenFOAM dictionary syntax the loop's own
dictionaries use: `key value;`, `key (a b c);`, `name { ... }`, comments.
No #include or $macros: those belong to the flow case, not to the loop; a
directive is a named error. `#eval{ ... }` values (system/flowConditions)
are kept as opaque words, so that a plain number next to them can be read.

Every error is a DictError naming the file and, where there is one, the key.
(docs/reliability.md, "foamlib", says why this stays a small parser.)"""
import re

_TOKEN = re.compile(r'"[^"]*"|[{}();]|[^\s{}();]+')
_EVAL = re.compile(r"#eval\s*\{")


class DictError(ValueError):
    pass


def _strip_comments(text):
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"//[^\n]*", " ", text)


def _opaque_evals(text, name):
    """#eval{ ... } (balanced braces) -> the word "#eval"."""
    out, pos = [], 0
    for m in _EVAL.finditer(text):
        if m.start() < pos:
            continue
        depth, i = 1, m.end()
        while i < len(text) and depth:
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        if depth:
            raise DictError(f"{name}: unterminated #eval{{ ... }}")
        out.append(text[pos:m.start()] + " #eval ")
        pos = i
    out.append(text[pos:])
    return "".join(out)


def parse(text, name="dictionary"):
    tokens = _TOKEN.findall(_opaque_evals(_strip_comments(text), name))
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
        if t in ("{", "}", ")"):
            raise DictError(f"{name}: unexpected '{t}'")
        pos += 1
        return _number(t)

    def block(end):
        nonlocal pos
        out = {}
        last = None
        while pos < len(tokens) and tokens[pos] != end:
            key = tokens[pos]
            pos += 1
            if key in ("(", ")", "{", "}", ";"):
                after = f" after entry '{last}'" if last else ""
                raise DictError(f"{name}: unexpected '{key}'{after} where an entry name was expected")
            last = key
            if key.startswith("#") and key != "#eval":
                raise DictError(f"{name}: directive '{key}' is not supported in this dictionary "
                                "(write the values out)")
            if key.startswith("$"):
                raise DictError(f"{name}: macro '{key}' is not supported in this dictionary "
                                "(write the values out)")
            if pos >= len(tokens):
                raise DictError(f"{name}: '{key}' has no value")
            if key in out:
                raise DictError(f"{name}: entry '{key}' is given twice")
            if tokens[pos] == "{":
                pos += 1
                out[key] = block("}")
                if pos >= len(tokens):
                    raise DictError(f"{name}: sub-dictionary '{key}' is not closed by '}}'")
                pos += 1
                continue
            items = []
            while pos < len(tokens) and tokens[pos] != ";":
                items.append(value())
            if pos >= len(tokens):
                raise DictError(f"{name}: entry '{key}' is not terminated by ';'")
            pos += 1
            out[key] = items[0] if len(items) == 1 else items
        if end is None and pos < len(tokens):
            raise DictError(f"{name}: unexpected '{tokens[pos]}'")
        return out

    try:
        return block(None)
    except IndexError:
        raise DictError(f"{name}: unbalanced brackets") from None
    except RecursionError:
        raise DictError(f"{name}: brackets nested too deeply") from None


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
    """The dictionary in file `path` (FoamFile header dropped); DictError
    naming the file when it cannot be read or parsed."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except FileNotFoundError:
        raise DictError(f"missing {path}") from None
    except IsADirectoryError:
        raise DictError(f"{path} is a directory, not a dictionary file") from None
    except UnicodeDecodeError as e:
        raise DictError(f"{path}: not a text dictionary ({e.reason} at byte {e.start})") from None
    except OSError as e:
        raise DictError(f"cannot read {path}: {e.strerror}") from None
    d = parse(text, str(path))
    d.pop("FoamFile", None)
    return d


def _finite(v):
    return not isinstance(v, bool) and isinstance(v, (int, float)) and v == v and abs(v) != float("inf")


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

    def number(self, key, positive=False, minimum=None, maximum=None):
        v = self._get(key)
        if not _finite(v):
            raise DictError(f"{self.name}: entry '{key}' = {v!r} is not a finite number")
        if positive and not v > 0:
            raise DictError(f"{self.name}: entry '{key}' = {v} must be positive")
        if minimum is not None and v < minimum:
            raise DictError(f"{self.name}: entry '{key}' = {v} must be at least {minimum}")
        if maximum is not None and v > maximum:
            raise DictError(f"{self.name}: entry '{key}' = {v} must be at most {maximum}")
        return float(v)

    def integer(self, key, minimum=0, maximum=None):
        v = self._get(key)
        if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
            raise DictError(f"{self.name}: entry '{key}' = {v!r} must be an integer >= {minimum}")
        if maximum is not None and v > maximum:
            raise DictError(f"{self.name}: entry '{key}' = {v} must be at most {maximum}")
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
        if not isinstance(v, list) or not all(_finite(x) for x in v):
            raise DictError(f"{self.name}: entry '{key}' must be a list of finite numbers")
        if size is not None and len(v) != size:
            raise DictError(f"{self.name}: entry '{key}' must have {size} values, has {len(v)}")
        return [float(x) for x in v]

    def boolean(self, key):
        v = self._get(key)
        table = {"yes": True, "on": True, "true": True, "no": False, "off": False, "false": False}
        if not isinstance(v, str) or v not in table:
            raise DictError(f"{self.name}: entry '{key}' = {v!r} must be yes or no")
        return table[v]
