"""The errors of the service, each with the HTTP status it answers."""

from __future__ import annotations

from multihier.errors import MultihierError


class ServiceError(MultihierError):
    """A request the service refuses; ``status`` is the HTTP status of the answer."""

    status = 400


class NotFoundError(ServiceError):
    """No such resource, or one the person may not see (another's is not found either)."""

    status = 404


class ForbiddenError(ServiceError):
    """The person is known but may not do this (only admins change worlds and people)."""

    status = 403


class UnauthorizedError(ServiceError):
    """No token, or a token of nobody."""

    status = 401


class ConflictError(ServiceError):
    """The resource exists already, or changed under the request."""

    status = 409


class TooLargeError(ServiceError):
    """The request body is larger than the service accepts there."""

    status = 413


class InvalidError(ServiceError):
    """A request whose content is wrong; ``problems`` lists every problem, one line each."""

    status = 422

    def __init__(self, message: str, problems: tuple[str, ...] = ()) -> None:
        self.problems = problems
        super().__init__(message)
