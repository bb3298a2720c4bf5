"""Reading swarmhunt's TOML files (scenarios, studies): one loader for both.

:func:`read_text` reads a file (at most :data:`MAX_FILE_BYTES`) and decodes it as UTF-8;
:func:`parse_toml` parses the text (a file's or a built-in's). Every problem is one line
naming the file and what is wrong, raised as the caller's error class (``ScenarioError``,
``StudyError``); a TOML syntax error names the line and column (tomllib's message).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

#: The largest TOML file read (bytes): far beyond any scenario the limits on obstacles allow
#: to be useful, small enough that a wrong path (an image, a dump) fails at once.
MAX_FILE_BYTES = 64 * 2 ** 20


def read_text(path: Path, kind: str = "scenario", error: type = ValueError) -> str:
    """The file as UTF-8 text, or a one-line ``error`` naming the file and the problem
    (unreadable, larger than :data:`MAX_FILE_BYTES`, UTF-16, not UTF-8, NUL bytes). kind:
    what the file holds, as the messages name it ("scenario", "study")."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise error(f"{path}: {size:,} bytes, more than the {MAX_FILE_BYTES:,} a {kind} "
                        f"file may have: not a TOML {kind}")
        raw = path.read_bytes()
    except OSError as err:
        raise error(f"{path}: cannot read the file ({err.strerror or err})") from None
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise error(f"{path}: the file is UTF-16 text (byte-order mark); {kind} files must be "
                    "UTF-8: save it as UTF-8")
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]                                  # a UTF-8 byte-order mark is harmless
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise error(
            f"{path}: not UTF-8 text (byte 0x{raw[err.start]:02x} at offset {err.start} is "
            f"invalid); {kind} files must be UTF-8 TOML: save it as UTF-8") from None
    if "\x00" in text:
        raise error(f"{path}: contains NUL bytes at offset {text.index(chr(0))}: a binary "
                    f"file, not a TOML {kind}")
    return text


def parse_toml(text: str, source: str, error: type = ValueError) -> dict:
    """The TOML ``text`` as a dict; a syntax error is one ``error`` naming ``source`` and
    tomllib's line and column: ``SOURCE: not valid TOML: Expected ... (at line 2, column
    19)``."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise error(f"{source}: not valid TOML: {err}") from None

