"""Errors the toolkit raises for problems a user can fix; the CLI prints them without a traceback."""


class XferError(Exception):
    """A problem with the user's input or request, with a message that says what and where."""


class BadInputError(XferError):
    """Input data that cannot be ingested: names the file, episode, step or field and what was expected."""

    def __init__(self, where: str, problem: str):
        self.where = where
        self.problem = problem
        super().__init__(f"{where}: {problem}")
