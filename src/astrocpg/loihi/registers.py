"""Loihi 1 register widths and the arithmetic helpers that depend on them.

Everything the emulator knows about bit widths lives here, so that a correction to
the chip's behaviour is made in one place. Values follow the public record
(NxSDK user code, nengo-loihi's emulator, Lava's bit-accurate models); see
docs/loihi.md for where each comes from.
"""

from __future__ import annotations

from dataclasses import dataclass

# The one project exception lives in a leaf module that imports nothing of astrocpg,
# so the chip still depends on no other layer.
from ..errors import AstrocpgError

#: Decays are the *effective* values: 0 keeps everything, 4096 forgets everything.
DECAY_MAX = 4096
#: Fixed-point scaling of thresholds and weights (``x << 6``).
MANT_SHIFT = 6
#: u and u + bias wrap in 23 bits plus sign (24-bit two's complement).
U_BITS = 23
#: The per-step synaptic input accumulator wraps in 21 bits plus sign (nengo-loihi's Q_BITS).
Q_BITS = 21
#: Default voltage limits.
V_LIMIT = 2**23 - 1


class NetworkError(AstrocpgError):
    """A network description that the chip could not hold; names the field and value."""


@dataclass(frozen=True)
class Range:
    """An inclusive integer range of one register field."""

    lo: int
    hi: int
    what: str = ""

    def check(self, owner: str, field: str, value: object) -> int:
        """Return ``value`` as int, or raise NetworkError naming owner, field and value."""
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            else:
                raise NetworkError(
                    f"{owner}: {field} = {value!r} must be an integer in {self.lo}..{self.hi}"
                )
        if not self.lo <= value <= self.hi:
            extra = f" ({self.what})" if self.what else ""
            raise NetworkError(
                f"{owner}: {field} = {value} is out of range {self.lo}..{self.hi}{extra}"
            )
        return value


DECAY = Range(0, DECAY_MAX, "effective decay, 0 = no leak, 4096 = no memory")
VTH_MANT = Range(0, 2**17 - 1, "17-bit threshold mantissa")
BIAS_MANT = Range(-(2**12), 2**12 - 1, "13-bit signed bias mantissa")
BIAS_EXP = Range(0, 7, "3-bit bias exponent")
REFRACTORY = Range(1, 63, "6-bit refractory delay, 1 = no hold")
VMIN = Range(-V_LIMIT, 0, "lower voltage limit")
VMAX = Range(0, V_LIMIT, "upper voltage limit")
WEIGHT_MANT = Range(-255, 255, "8-bit weight magnitude plus sign")
WEIGHT_EXP = Range(-8, 7, "weight exponent")
DELAY = Range(0, 62, "axonal delay in steps, on top of the one-step synaptic delay")


def scaled_weight(mant: int, exp: int) -> int:
    """The integer a spike adds to u: ``mant * 2**(6 + exp)``.

    Negative exponents lose bits the way the chip's two-part shift does (and as
    nengo-loihi models it): first ``mant >> -exp`` (flooring), then ``<< 6``.
    """
    if exp >= 0:
        return mant << (MANT_SHIFT + exp)
    return (mant >> -exp) << MANT_SHIFT


def threshold(vth_mant: int) -> int:
    """The voltage threshold register value, ``vth_mant << 6``."""
    return vth_mant << MANT_SHIFT


def bias(mant: int, exp: int) -> int:
    """The constant added every step, ``bias_mant * 2**bias_exp``."""
    return mant << exp if mant >= 0 else -((-mant) << exp)


def wrap(x: int, bits: int) -> int:
    """Two's-complement wrap of ``x`` into ``bits`` plus sign."""
    m = 1 << bits
    return ((x + m) & (2 * m - 1)) - m


def decay(x: int, d: int) -> int:
    """``sign(x) * ((|x| * (4096 - d)) >> 12)``: truncates toward zero."""
    r = (abs(x) * (DECAY_MAX - d)) >> 12
    return r if x >= 0 else -r
