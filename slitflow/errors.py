"""The one error base of slitflow.

Every error slitflow raises on purpose derives from :class:`SlitflowError`. Such an error is one
a user can act on (a bad study file, a damaged case folder, a dump cut short, LIGGGHTS refusing a
deck): the command line prints its message as one line per problem and exits with code 2, never
with a traceback. Anything else escaping is a bug in slitflow.
"""


class SlitflowError(Exception):
    """Bad input, a damaged file or a refused operation; the message says what and where.

    ``lines()`` gives the message as the CLI prints it: one line per problem.
    """

    def lines(self) -> list[str]:
        return str(self).splitlines() or [type(self).__name__]
