"""argparse types for the commands' numeric options: each a range, a usage error naming it otherwise.

`integer(low, high, noun)` and `number(low, high, above=False)` return a parser of one option's text: an int in
[low, high], or a finite float in [low, high] (in (low, high] when `above`). A value outside gives
argparse's "argument --width: expected an integer from 1 to 32768; got '0'", which each command reports
in one line with exit status 2 before anything runs.
"""

import argparse
import math

# Worker processes a command starts, per core it may use: more only share the cores and the memory thinner.
MAX_PROCESSES_PER_CORE = 4


def integer(low, high, noun="an integer"):
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected {noun} from {low:,} to {high:,}; got {text!r}")
        return value
    return parse


def number(low, high, above=False):
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        inside = (low < value if above else low <= value) and value <= high  # NaN is outside
        if not inside:
            bounds = f"{'above' if above else 'from'} {low:g} {'and at most' if above else 'to'} {high:g}"
            raise argparse.ArgumentTypeError(f"expected a number {bounds}; got {text!r}")
        return value
    return parse
