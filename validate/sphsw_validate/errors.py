"""The error type of the validation layer.

Anything wrong with the input (missing file, variable, grid mismatch,
unmatched time, ...) raises ValidationError with a one-line message that
names the file and the problem; the CLI prints it on stderr and exits 2.
A run that reads fine but is bad (NaN, blow-up, unfinished) is not an
input error: it is scored, and its verdict is FAIL.
"""


class ValidationError(Exception):
    """Bad input to the validation layer; str() is one line for the user."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))
