"""Validation errors and issues: what is wrong, where (a JSON pointer), the value found and what
was expected, as the engine reports them to the command line."""

import re
from typing import List, Optional, Sequence, Tuple

__all__ = ["Issue", "ValidationError"]

# The engine's messages read "found VALUE, expected WHAT" or "missing, expected WHAT"
# (engine/src/config, engine/src/study); other messages are kept whole in .message.
_FOUND = re.compile(r"^found (?P<value>.*?)(?: \([a-z ]+\))?, expected (?P<expected>.*)$", re.S)
_MISSING = re.compile(r"^missing, expected (?P<expected>.*)$", re.S)


class Issue:
    """One problem of a configuration or study.

    Attributes: ``pointer`` (JSON pointer into the document, ``""`` for the whole document),
    ``message`` (the engine's text), ``value`` (the value found, as the engine printed it, or
    None), ``expected`` (what was expected, or None), ``severity`` (``"error"`` or
    ``"warning"``).
    """

    __slots__ = ("pointer", "message", "value", "expected", "severity")

    def __init__(self, pointer: str, message: str, severity: str = "error"):
        self.pointer = pointer
        self.message = message
        self.severity = severity
        self.value: Optional[str] = None
        self.expected: Optional[str] = None
        m = _FOUND.match(message)
        if m:
            self.value, self.expected = m.group("value"), m.group("expected")
        else:
            m = _MISSING.match(message)
            if m:
                self.expected = m.group("expected")

    def __repr__(self) -> str:
        return f"Issue({self.severity}: {self.pointer or '(root)'}: {self.message})"

    def __str__(self) -> str:
        return f"{self.pointer or '(root)'}: {self.message}"

    def __eq__(self, other) -> bool:
        return isinstance(other, Issue) and (self.pointer, self.message, self.severity) == (
            other.pointer, other.message, other.severity)

    def to_dict(self) -> dict:
        """The issue as a plain dict (pointer, message, value, expected, severity)."""
        return {k: getattr(self, k) for k in self.__slots__}


class ValidationError(ValueError):
    """A configuration or study the engine refuses, with every problem found.

    ``issues`` lists them all (Issue objects); ``pointer``, ``value`` and ``expected`` are the
    first one's, for the common case of a single problem.
    """

    def __init__(self, issues: Sequence[Tuple[str, str]]):
        self.issues: List[Issue] = [i if isinstance(i, Issue) else Issue(*i) for i in issues]
        first = self.issues[0] if self.issues else Issue("", "invalid")
        self.pointer = first.pointer
        self.value = first.value
        self.expected = first.expected
        super().__init__("\n".join(str(i) for i in self.issues))
