"""The errors every layer raises for bad input (the command line exits 2 on them).

Numerical failure is not an input error: results carry their own status and message.
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad input: the message names the field or option, the value and what is allowed."""


class SpecError(InputError):
    """Bad spec files: one message per problem, each naming the file and the field."""

    def __init__(self, problems: list[str]):
        self.problems = problems
        super().__init__("\n".join(problems))


class QuantityError(InputError):
    """A value that is not a number of the expected dimension."""


class SwashNote(UserWarning):
    """A note on suspicious input (a speed outside the spec's [operating] speeds, a crankcase pressure
    outside [Ps, Pd]): the result is computed all the same, and carries the note in ``notes``."""
