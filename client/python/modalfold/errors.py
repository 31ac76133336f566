"""Errors of the modalfold client: one exception type carrying the gRPC status code and, when
the server's message names one, the field path of the request that was wrong."""

import re

import grpc

# The server starts a validation message with the path of the offending field,
# "material.isotropic.poisson_ratio: must satisfy ..." or "modes[1].mode: ..." (scene/field_error.h).
_FIELD_PATH = re.compile(r"^([a-z_][a-z0-9_]*(?:\[\d+\])*(?:\.[a-z_][a-z0-9_]*(?:\[\d+\])*)*): ")

# Codes whose messages name a request field; others ("numerical failure: ...") never do.
_FIELD_CODES = (grpc.StatusCode.INVALID_ARGUMENT, grpc.StatusCode.NOT_FOUND,
                grpc.StatusCode.FAILED_PRECONDITION, grpc.StatusCode.RESOURCE_EXHAUSTED)


def field_path_of(code, message):
    """The field path a server message starts with, or None."""
    if code not in _FIELD_CODES:
        return None
    match = _FIELD_PATH.match(message)
    return match.group(1) if match else None


class ModalfoldError(Exception):
    """A call failed. `code` is a grpc.StatusCode, `field` the request field the server named
    (e.g. "material.isotropic.poisson_ratio", "schedule.steps") or None, `message` the text."""

    def __init__(self, code, message, field=None):
        super().__init__(f"{code.name}: {message}")
        self.code = code
        self.message = message
        self.field = field

    @classmethod
    def from_rpc_error(cls, error, target):
        """From a grpc.RpcError; transport failures name the server they could not reach."""
        code = error.code()
        message = error.details() or ""
        if code == grpc.StatusCode.UNAVAILABLE:
            message = f"server {target} unavailable: {message}"
        return cls(code, message, field_path_of(code, message))

    @classmethod
    def invalid(cls, field, what):
        """A request this client refuses before sending it, worded as the server would."""
        message = f"{field}: {what}" if field else what
        return cls(grpc.StatusCode.INVALID_ARGUMENT, message, field)
