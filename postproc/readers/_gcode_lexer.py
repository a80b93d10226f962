"""Tokenizer for one RS274NGC line: comments, spaces, case, words.

The lexer knows the syntax only (what a word looks like); what the words mean is decided by
``gcode.py``. It raises ``LexError`` with a message; the caller adds file and line.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

__all__ = ["Block", "LexError", "lex_line"]

# One comment at a time, leftmost first: a parenthesised comment (no nesting, as LinuxCNC)
# or a semicolon comment to the end of the line.
_COMMENT = re.compile(r"\([^()]*\)|;.*")
_SPACE = re.compile(r"\s+")
# A word: a letter and a real number as LinuxCNC writes them (1, +1., -.5, 0.25; no exponent).
_WORD = re.compile(r"([A-Z])([+-]?(?:\d+\.?\d*|\.\d+))")
_LETTERS_REPEATABLE = frozenset("GM")
# A line that is only an O word, a number or a <name> (after an N word), case folded and
# spaces dropped: no keyword, nothing to do.
_PROGRAM_NUMBER = re.compile(r"(?:N\d+(?:\.\d*)?)?O(?:\d+|<[^<>]*>)")


class LexError(ValueError):
    """A line that is not a sequence of words; the message names what was found."""


@dataclass(frozen=True)
class Block:
    """The words of one line.

    g_codes, m_codes : code numbers in tenths (G1 -> 10, G90.1 -> 901), in line order
    words : letter -> value for every other letter (at most one of each)
    """

    g_codes: tuple[int, ...]
    m_codes: tuple[int, ...]
    words: dict[str, float]

    @property
    def empty(self) -> bool:
        return not (self.g_codes or self.m_codes or self.words)


def _code_tenths(letter: str, text: str, value: float) -> int:
    tenths = round(value * 10.0)
    if value < 0.0 or abs(value * 10.0 - tenths) > 1e-6:
        raise LexError(f"malformed {letter} code {letter}{text} (expected a number like {letter}1 or {letter}90.1)")
    return tenths


def lex_line(raw: str) -> Block:
    """Split one line of a program into words (comments removed, case folded, spaces dropped).

    >>> lex_line("n10 g1 x 1 . 5 (feed) y-.5 f100").words
    {'N': 10.0, 'X': 1.5, 'Y': -0.5, 'F': 100.0}
    >>> lex_line("G2 G90.1").g_codes
    (20, 901)
    >>> lex_line("  ; only a comment").empty
    True
    """
    text = _COMMENT.sub(" ", raw)
    if "(" in text or ")" in text:
        raise LexError("unclosed, unopened or nested comment parentheses (LinuxCNC comments do not nest)")
    text = _SPACE.sub("", text).upper()
    if text.startswith("/"):
        # Block delete: rs274 runs with the block-delete switch off, so the block is executed.
        text = text[1:]
    if "#" in text or "[" in text or "]" in text:
        raise LexError("parameters and expressions (#, [ ]) are not supported")
    if _PROGRAM_NUMBER.fullmatch(text):
        # an O word alone on its line (Fanuc's and Haas's program number, O0001): a label
        # with no keyword, which LinuxCNC's interpreter passes over, as it does here
        return Block((), (), {})
    if text.startswith("O") or (text.startswith("N") and re.match(r"N[\d.]*O", text)):
        raise LexError("O-words (subroutines, loops, conditionals) are not supported")
    g_codes: list[int] = []
    m_codes: list[int] = []
    words: dict[str, float] = {}
    position = 0
    while position < len(text):
        match = _WORD.match(text, position)
        if match is None:
            rest = text[position : position + 12]
            if not rest[0].isalpha():
                raise LexError(f"malformed word: expected a letter at {rest!r}")
            raise LexError(f"malformed word {rest!r}: expected a letter followed by a number")
        letter, number = match.group(1), match.group(2)
        value = float(number)
        if not math.isfinite(value):
            raise LexError(f"number out of range in {letter}{number[:20]}")
        if letter == "G":
            g_codes.append(_code_tenths("G", number, value))
        elif letter == "M":
            m_codes.append(_code_tenths("M", number, value))
        else:
            if letter in words:
                raise LexError(f"multiple {letter} words on one line")
            if letter == "N" and position != 0:
                raise LexError("N word (line number) must come first on the line")
            words[letter] = value
        position = match.end()
    return Block(tuple(g_codes), tuple(m_codes), words)
