"""Colour strings as the file formats write them, parsed once into RGBA bytes."""

from __future__ import annotations

import re

_HEX = re.compile(r"^#([0-9a-fA-F]{3}|[0-9a-fA-F]{6}|[0-9a-fA-F]{8})$")

_NAMED = {
    "black": (0, 0, 0, 255),
    "white": (255, 255, 255, 255),
    "red": (255, 0, 0, 255),
    "green": (0, 128, 0, 255),
    "blue": (0, 0, 255, 255),
    "gray": (128, 128, 128, 255),
    "grey": (128, 128, 128, 255),
    "transparent": (0, 0, 0, 0),
    "none": (0, 0, 0, 0),
}


def parse_color(text: str) -> tuple[int, int, int, int]:
    """Parse ``#rgb``, ``#rrggbb``, ``#rrggbbaa`` (CSS order, alpha last) or a basic name.

    Qt reads eight hex digits as ``#aarrggbb``, so stroke colours are never handed to
    ``QColor`` as strings: this parser keeps the CSS / SVG meaning of the file formats.

    Parameters
    ----------
    text : str
        The colour as written in a project, an SVG or on the command line.

    Returns
    -------
    tuple of int
        ``(r, g, b, a)``, each 0-255.

    Raises
    ------
    ValueError
        When ``text`` is not a colour this parser knows.
    """
    s = text.strip()
    named = _NAMED.get(s.lower())
    if named is not None:
        return named
    m = _HEX.match(s)
    if not m:
        raise ValueError(
            f"{text!r} is not a colour: use #rrggbb, #rrggbbaa, #rgb, a basic name "
            "(black, white, red, green, blue, gray) or 'transparent'"
        )
    digits = m.group(1)
    if len(digits) == 3:
        digits = "".join(c * 2 for c in digits)
    if len(digits) == 6:
        digits += "ff"
    r, g, b, a = (int(digits[i : i + 2], 16) for i in range(0, 8, 2))
    return r, g, b, a
