"""Left/right in marker and joint names: which side a name is on, and its mirror-image name.

A reflection across the sagittal plane turns the left shoulder's marker into a marker on the
right shoulder, so after reflecting, ``LSHO1`` must be called ``RSHO1`` (and ``LeftHand``
``RightHand``, ``Back left`` ``Back right``). Names are matched without a Vicon subject prefix
(``ADL001:LSHO1`` -> ``LSHO1``) and the prefix is kept. Three spellings are recognised:

1. the words ``left``/``right`` in any case, not preceded by a lower-case letter
   (``LeftShoulder``, ``Back left``, ``back_right``);
2. a leading ``L``/``R`` before an upper-case letter (``LSHO1``, ``RHAN2``, ``LThumb``);
3. a trailing ``l``/``r`` after an upper-case letter or ``_`` (``ASISr``, ``STERl``).

Spellings 2 and 3 are ambiguous (``LATH``, ``LASTC`` are hand markers, ``EPICl`` is *lateral*,
``STYLr`` *radial*), so they count as a side only when the counterpart name is also present or
the stem is one of the Vicon/Plug-in-Gait stems in :data:`KNOWN_SIDE_STEMS`.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

#: stems (upper case, digits stripped) that carry an L/R prefix by convention
KNOWN_SIDE_STEMS = frozenset(
    {
        "SHO", "UAR", "LAR", "HAN", "FTP", "FB", "THUM", "GTH", "LEP", "MEP", "SPR", "SPU",
        "ELB", "WRA", "WRB", "FIN", "FRM", "UPA", "ASI", "PSI", "ASIS", "PSIS", "HIPJOINT",
        "THUMB", "FINGERS", "FINGERBASE",
    }
)  # fmt: skip

_WORD = re.compile(r"(?<![a-z])(left|right)", re.IGNORECASE)
_PREFIX = re.compile(r"^([LR])(?=[A-Z])")
_SUFFIX = re.compile(r"(?<=[A-Z_])([lr])$")


def _split_subject(name: str) -> tuple[str, str]:
    head, sep, base = name.rpartition(":")
    return (head + sep, base)


def _swap_word(word: str) -> str:
    other = "right" if word.lower() == "left" else "left"
    if word.isupper():
        return other.upper()
    if word[0].isupper():
        return other.capitalize()
    return other


def _stem(base: str) -> str:
    return re.sub(r"[\d_\s]+$", "", base).upper()


def side_and_mirror(name: str, present: Iterable[str] = ()) -> tuple[str | None, str]:
    """The side of ``name`` and its mirror-image name.

    Parameters
    ----------
    name : str
        A marker or joint name, possibly with a ``Subject:`` prefix.
    present : iterable of str
        The other names in the recording (to resolve the ambiguous L/R prefixes and suffixes).

    Returns
    -------
    side : {"left", "right"} or None
        None for a midline or unsided name.
    mirrored : str
        The name after reflection (``name`` itself when it has no side).
    """
    prefix, base = _split_subject(name)
    m = _WORD.search(base)
    if m:
        side = m.group(1).lower()
        return side, prefix + base[: m.start()] + _swap_word(m.group(1)) + base[m.end() :]
    names = set(present)
    m = _PREFIX.match(base)
    if m:
        other = ("R" if m.group(1) == "L" else "L") + base[1:]
        if prefix + other in names or _stem(base[1:]) in KNOWN_SIDE_STEMS:
            return ("left" if m.group(1) == "L" else "right"), prefix + other
    m = _SUFFIX.search(base)
    if m:
        other = base[:-1] + ("r" if m.group(1) == "l" else "l")
        if prefix + other in names:
            return ("left" if m.group(1) == "l" else "right"), prefix + other
    return None, name


def mirror_names(names: Iterable[str]) -> dict[str, str]:
    """Map every name to its mirror-image name (identity for names without a side).

    Raises
    ------
    ValueError
        If two names would map to the same name (the mapping must be a permutation).
    """
    names = list(names)
    mapping = {n: side_and_mirror(n, names)[1] for n in names}
    if len(set(mapping.values())) != len(mapping):
        raise ValueError("marker names do not mirror one to one: " + ", ".join(sorted(names)))
    return mapping


def stem_of(name: str, present: Iterable[str] = ()) -> str:
    """The name without subject prefix, side token and trailing digits, upper case.

    ``ADL001:LSHO3`` -> ``SHO``, ``LeftShoulder`` -> ``SHOULDER``, ``Back left`` -> ``BACK``,
    ``Back top`` -> ``BACKTOP``, ``Spine1`` -> ``SPINE``, ``T10`` -> ``T10`` (trailing digits are
    kept when less than two letters would remain).
    """
    side, _ = side_and_mirror(name, present)
    _, base = _split_subject(name)
    if side is not None:
        m = _WORD.search(base)
        if m:
            base = base[: m.start()] + base[m.end() :]
        elif _PREFIX.match(base):
            base = base[1:]
        else:
            base = base[:-1]
    base = re.sub(r"[_\s]+", "", base).upper()
    stripped = base.rstrip("0123456789")
    return stripped if len(stripped) >= 2 else base
