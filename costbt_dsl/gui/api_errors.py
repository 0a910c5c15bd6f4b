"""Every way the server refuses a request: a short code, the HTTP status and what it means.

A refused request gets ``{"error": CODE, "message": …}`` with the status below, and a warning line
in the ``costbt.gui`` log naming the method, path, client, status and code (aggregated: the first
of each client and code per minute, then a count; see :mod:`costbt_dsl.gui.refusal_log`).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CODES", "STATUS", "ApiError"]

#: Code → what it means.
CODES: dict[str, str] = {
    "token-missing": "a client that is not on loopback sent no token (401)",
    "token-wrong": "the token does not match the one printed at start (403)",
    "cross-origin": "a state-changing request came from another origin (403)",
    "unsupported-media-type": "the body is not declared as application/json (415)",
    "body-too-large": "the body is larger than the server accepts (413)",
    "bad-json": "the body is not valid UTF-8 JSON (400)",
    "bad-body": "the JSON body is not an object with the expected fields and types (422)",
    "unknown-worker": "the worker id is not one of the session's workers (404)",
    "unknown-task": "the task id is not one of the document's tasks (404)",
    "task-done": "the task is already done (409)",
    "already-claimed": "the task is already claimed by a worker, or a claim of it is pending (409)",
    "robot-holds": "the robot carries the task's object (409)",
    "run-over": "the run has ended; nothing can be claimed, given back or switched (409)",
    "not-present": "the worker is not in the cell: a claim needs them in it (409)",
    "not-holder": "the worker does not hold the task they try to give back (409)",
    "release-unsupported": "the backend cannot give a claim back from the page (409)",
    "presence-read-only": "the backend reads presence from the robot's sensors; the page cannot switch it (409)",
    "rate-limited": "too many claims, presence changes or refused requests from this client; retry after"
    " the Retry-After seconds (429)",
    "no-diagram": "the tree could not be drawn (graphviz's dot is missing or failed) (503)",
}

#: Code → HTTP status.
STATUS: dict[str, int] = {
    "token-missing": 401,
    "token-wrong": 403,
    "cross-origin": 403,
    "unsupported-media-type": 415,
    "body-too-large": 413,
    "bad-json": 400,
    "bad-body": 422,
    "unknown-worker": 404,
    "unknown-task": 404,
    "task-done": 409,
    "already-claimed": 409,
    "robot-holds": 409,
    "run-over": 409,
    "not-present": 409,
    "not-holder": 409,
    "release-unsupported": 409,
    "presence-read-only": 409,
    "rate-limited": 429,
    "no-diagram": 503,
}


@dataclass
class ApiError(Exception):
    """A refusal: ``code`` (a key of :data:`CODES`), a sentence for the user, optional headers."""

    code: str
    message: str
    headers: dict[str, str] | None = None

    @property
    def status(self) -> int:
        """The HTTP status of the code."""
        return STATUS[self.code]
