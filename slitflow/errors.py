"""The one error base of slitflow.

Every error slitflow raises on purpose derives from :class:`SlitflowError`. Such an error is one
a user can act on (a bad study file, a damaged case folder, a dump cut short, LIGGGHTS refusing a
deck): the command line prints its message as one line per problem and exits with code 2, never
with a traceback. Anything else escaping is a bug in slitflow.
"""


class SlitflowError(Exception):
    """Bad input, a damaged file or a refused operation; the message says what and where.

    Parameters
    ----------
    message : str
        One line per problem, each naming the file or field and what is allowed.

    Notes
    -----
    The command line prints :meth:`lines` as ``error: ...`` lines and exits with code 2,
    never a traceback; anything else escaping is a bug in slitflow.

    Examples
    --------
    >>> err = SlitflowError("study.toml: run.end_time = -1: must be > 0\\nsweep.slopes: empty")
    >>> err.lines()
    ['study.toml: run.end_time = -1: must be > 0', 'sweep.slopes: empty']
    """

    def lines(self) -> list[str]:
        return str(self).splitlines() or [type(self).__name__]
