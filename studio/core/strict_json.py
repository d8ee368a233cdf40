"""Strict JSON: what the studio accepts from outside and what it stores.

Python's ``json`` takes ``NaN``, ``Infinity``, numbers that overflow to infinity, lone UTF-16
surrogates (``"\\ud800"``, which no UTF-8 answer can carry) and nesting as deep as the stack
allows. Any of them accepted once becomes a 500 later, when the value is rendered again, so
the API's body gate and the library's writes both refuse them here, naming where they are.
"""

from __future__ import annotations

import json
import math
from typing import Any

MAX_DEPTH = 64
"""Deepest nesting of lists and objects accepted (a room file with inline designs needs ~10)."""


class StrictJSONError(ValueError):
    """A document refused, with the JSON path of the first offending value."""


def _reject_constant(name: str) -> Any:
    raise StrictJSONError(f"{name} is not allowed (JSON has no NaN or Infinity)")


def _finite_float(text: str) -> float:
    v = float(text)
    if not math.isfinite(v):
        raise StrictJSONError(f"number {text[:40]} is out of range")
    return v


def loads(data: bytes | str, what: str = "body") -> Any:
    """``data`` parsed as strict JSON, else StrictJSONError naming the problem."""
    try:
        value = json.loads(data, parse_constant=_reject_constant, parse_float=_finite_float)
    except StrictJSONError as exc:
        raise StrictJSONError(f"{what}: {exc}") from None
    except json.JSONDecodeError as exc:
        raise StrictJSONError(
            f"{what}: not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
        ) from None
    except UnicodeDecodeError:
        raise StrictJSONError(f"{what}: not UTF-8 text") from None
    except RecursionError:
        raise StrictJSONError(f"{what}: nested deeper than {MAX_DEPTH} levels") from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise StrictJSONError(f"{what}: not acceptable JSON: {str(exc)[:120]}") from None
    check(value, what)
    return value


def _bad_text(s: str) -> bool:
    try:
        s.encode("utf-8")
    except UnicodeEncodeError:
        return True
    return False


def check(value: Any, what: str = "value") -> None:
    """StrictJSONError unless ``value`` is plain JSON data: dicts with string keys, lists,
    strings encodable as UTF-8, finite numbers, booleans and None, at most MAX_DEPTH deep."""
    stack: list[tuple[Any, str, int]] = [(value, what, 0)]
    while stack:
        v, path, depth = stack.pop()
        if isinstance(v, dict):
            if depth >= MAX_DEPTH:
                raise StrictJSONError(f"{what}: nested deeper than {MAX_DEPTH} levels")
            for k, x in v.items():
                if not isinstance(k, str):
                    raise StrictJSONError(f"{path}: key {safe_text(repr(k), 40)} is not a string")
                if _bad_text(k):
                    raise StrictJSONError(f"{path}: a key is not valid Unicode text")
                stack.append((x, f"{path}.{k[:40]}", depth + 1))
        elif isinstance(v, list | tuple):
            if depth >= MAX_DEPTH:
                raise StrictJSONError(f"{what}: nested deeper than {MAX_DEPTH} levels")
            stack.extend((x, f"{path}[{n}]", depth + 1) for n, x in enumerate(v))
        elif isinstance(v, str):
            if _bad_text(v):
                raise StrictJSONError(f"{path}: not valid Unicode text (a lone surrogate)")
        elif isinstance(v, float):
            if not math.isfinite(v):
                raise StrictJSONError(f"{path}: {v} is not allowed (JSON has no NaN or Infinity)")
        elif v is not None and not isinstance(v, bool | int):
            raise StrictJSONError(f"{path}: {type(v).__name__} is not a JSON value")


def printable(text: str, what: str) -> str:
    """``text`` if every character is printable (no control, format or surrogate characters:
    no terminal escapes, no right-to-left overrides), else StrictJSONError naming the first."""
    for n, ch in enumerate(text):
        if not ch.isprintable():
            raise StrictJSONError(
                f"{what} must be printable text: character {n} (U+{ord(ch):04X}) is not"
            )
    return text


def safe_text(text: str, limit: int = 300) -> str:
    """``text`` cut to ``limit`` characters, with anything UTF-8 cannot carry escaped: what an
    error message may echo of its input."""
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    return text.encode("utf-8", "backslashreplace").decode("utf-8")
